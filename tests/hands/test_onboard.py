"""``cedex hands onboard``: a spec derived from the model alone agrees with the hand-written ones."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from cedex.cli import main
from cedex.errors import SpecError
from cedex.hands.export import export_tree_urdf
from cedex.hands.onboard import onboard
from cedex.hands.onboard_spec import init_range, write_spec
from cedex.hands.registry import load_spec

from .hand_cases import TEST_SPECS

MODELS = Path(__file__).resolve().parent / "onboard_models"
ROBOT_BUILTINS = ["allegro", "barrett", "human", "leap", "robotiq3f", "shadow"]  # every built-in hand

# Closing directions where the onboarding differs from the hand-written spec, on purpose:
# the thumb joint that at the neutral pose rolls the thumb about its own axis (it moves the
# fingertip by 0-3 % of the thumb's fastest joint) is held; the hand-written specs close it.
HELD_THUMB_ROLL = {"allegro": {"joint_13.0"}, "leap": {"13"}}


def link_to_human(parts, shaped: set[str]) -> dict[str, tuple[str, ...]]:
    """Each link with collision shapes -> the sorted human parts of its robot part."""
    return {n: tuple(sorted(p.human)) for p in parts for n in p.links if n in shaped}


def shaped_links(tree) -> set[str]:
    return {n for n, link in tree.links.items() if link.collision}


def closing_of(spec, joints) -> dict[str, int]:
    return {n: spec.closing_direction.get(n, 1) for n in joints}


@pytest.mark.parametrize("hand", ROBOT_BUILTINS)
def test_builtin_hands_onboard_to_their_hand_written_mapping(hand, tmp_path):
    spec = load_spec(hand)
    tree = spec.build_tree()
    urdf = export_tree_urdf(tree, tmp_path, hand)
    ob = onboard(urdf)
    shaped = shaped_links(tree)
    assert link_to_human(ob.parts, shaped) == link_to_human(spec.parts, shaped)
    assert np.allclose(ob.approach, spec.palm_approach, atol=1e-9)
    mine = {n: s for n, (s, _) in ob.closing.items()}
    ref = closing_of(spec, mine)
    differ = {n for n in mine if mine[n] != ref[n]}
    assert differ == HELD_THUMB_ROLL.get(hand, set())
    assert all(mine[n] == 0 and ref[n] == 1 for n in differ)


REAL = {  # test spec, model under ../shared/assets/hands/urdf, built-in hand with its closing directions
    "allegro_urdf": ("allegro_hand_description/allegro_hand_description_right.urdf", "allegro"),
    "barrett_urdf": ("barrett_adagrasp/model.urdf", "barrett"),
    "robotiq3f_urdf": ("robotiq_3finger/urdf/robotiq_3finger_description.urdf", "robotiq3f"),
    "shadow_urdf": ("sr_grasp_description/urdf/shadowhand.urdf", "shadow"),
}
# Justified differences on the real URDFs (see the report of issue 16):
# - shadow: the URDF's palm collision is a 50 x 20 x 70 mm box that ends at x = -20 mm, so the
#   little finger's metacarpal (x = -33 mm) is not inside the palm and stays on the little finger;
# - shadow: its thumb distal collision mesh is turned 90 degrees (the built-in spec's header), so
#   the fingertip point the closing test follows is off the finger's axis: THJ5 (which rolls the
#   thumb about its axis) moves it and closes (+1), and THJ2/THJ1 come out -1.
REAL_MAPPING_DIFF = {"shadow_urdf": {"lfmetacarpal": ("little_proximal",)}}
REAL_CLOSING_DIFF = {"allegro_urdf": {"joint_13.0": 0}, "shadow_urdf": {"THJ5": 1, "THJ2": -1, "THJ1": -1}}


@pytest.mark.parametrize("name", sorted(REAL))
def test_real_urdfs_onboard_to_the_hand_written_mapping(name, hand_urdf_dir):
    rel, builtin = REAL[name]
    ob = onboard(hand_urdf_dir / rel)
    spec = load_spec(TEST_SPECS / f"{name}.yaml")
    shaped = shaped_links(ob.tree)
    want = link_to_human(spec.parts, shaped)
    want.update(REAL_MAPPING_DIFF.get(name, {}))
    assert link_to_human(ob.parts, shaped) == want
    assert np.allclose(ob.approach, spec.palm_approach, atol=1e-9)
    mine = {n: s for n, (s, _) in ob.closing.items()}
    want_c = closing_of(load_spec(builtin), mine)
    want_c.update(REAL_CLOSING_DIFF.get(name, {}))
    assert mine == want_c


def test_parallel_gripper_one_finger_opposes_the_thumb():
    ob = onboard(MODELS / "parallel_gripper.urdf")
    parts = {p.name: (p.links, p.human) for p in ob.parts}
    assert parts["palm"] == (("hand", "camera_mount"), ("palm",))  # the fixed camera mount folds in
    assert parts["thumb"] == (("left_finger", "left_pad"), ("thumb_proximal", "thumb_intermediate", "thumb_distal"))
    links, human = parts["index"]
    assert links == ("right_finger", "right_pad") and len(human) == 12  # all four fingers merge into it
    assert "as good a thumb" in ob.notes["thumb"]  # the tie is said, and --thumb decides it
    assert {n: s for n, (s, _) in ob.closing.items()} == {"left_slide": 1}  # right_slide is its <mimic>
    # the palm's box holds the camera mount (y down to -35 mm): its top face's centre is at y = -7.5 mm
    assert np.allclose(ob.approach, [0, 0, 1]) and np.allclose(ob.centre, [0, -0.0075, 0.03])
    swapped = onboard(MODELS / "parallel_gripper.urdf", thumb="right_pad")
    assert {p.name: p.links for p in swapped.parts}["thumb"] == ("right_finger", "right_pad")


def test_three_finger_turret_bases_join_the_palm_and_a_reversed_axis_closes_down():
    ob = onboard(MODELS / "three_finger_turret.urdf")
    got = {p.name: (p.links, p.human) for p in ob.parts}
    assert got == {
        "palm": (("palm", "a_base", "b_base", "c_base"), ("palm",)),
        "thumb_proximal": (("a_prox",), ("thumb_proximal",)),
        "thumb_intermediate": (("a_mid",), ("thumb_intermediate",)),
        "thumb_distal": (("a_dist",), ("thumb_distal",)),
        "index_proximal": (("b_prox",), ("index_proximal", "middle_proximal")),
        "index_intermediate": (("b_mid",), ("index_intermediate", "middle_intermediate")),
        "index_distal": (("b_dist",), ("index_distal", "middle_distal")),
        "ring_proximal": (("c_prox",), ("ring_proximal", "little_proximal")),
        "ring_intermediate": (("c_mid",), ("ring_intermediate", "little_intermediate")),
        "ring_distal": (("c_dist",), ("ring_distal", "little_distal")),
    }
    assert {n: s for n, (s, _) in ob.closing.items()} == {
        "a_j1": 1, "a_j2": 1, "a_j3": 1, "b_turn": 0, "b_j1": 1, "b_j2": 1, "b_j3": 1, "c_j1": 1, "c_j2": 1, "c_j3": -1,
    }
    assert np.allclose(ob.approach, [0, 0, 1])


def test_five_finger_hand_with_a_coupled_little_finger():
    ob = onboard(MODELS / "five_finger_mimic.urdf")
    got = {p.name: p.links for p in ob.parts}
    for f in ("index", "middle", "ring", "little"):
        assert got[f"{f}_proximal"] == (f"{f}_prox",) and got[f"{f}_distal"] == (f"{f}_dist", f"{f}_tip")
    assert got["thumb_proximal"] == ("thumb_meta",) and got["thumb_distal"] == ("thumb_dist",)
    assert all(len(p.human) == 1 for p in ob.parts)  # five digits: no merging
    closing = {n: s for n, (s, _) in ob.closing.items()}
    assert not any(n.startswith("little") for n in closing)  # mimic joints are not actuated
    assert set(closing.values()) == {1}
    assert np.allclose(ob.approach, [1, 0, 0])


def test_written_spec_passes_check_and_writes_every_default(tmp_path, capsys):
    out = tmp_path / "spec" / "five.yaml"
    assert main(["hands", "onboard", str(MODELS / "five_finger_mimic.urdf"), "--out", str(out), "--name", "five"]) == 0
    assert main(["hands", "check", str(out)]) == 0
    assert "OK (five: 12 DOF" in capsys.readouterr().out
    data = yaml.safe_load(out.read_text())
    assert (out.parent / data["model"]["urdf"]).resolve() == (MODELS / "five_finger_mimic.urdf").resolve()  # relative path
    actuated = [k for k in data["joint_limits"]]
    assert len(actuated) == 12
    assert set(data["controller"]["closing_direction"]) == set(actuated)
    assert set(data["init"]["joint_range"]) == set(actuated)
    assert {"spacing", "min_points_per_link", "mesh_sdf_resolution"} <= set(data["surface"])
    assert {"open", "close", "closing_direction"} <= set(data["controller"])
    assert [c["joint"] for c in data["coupling"]] == ["little_mcp", "little_pip", "little_dip"]
    text = out.read_text()
    assert "# Thumb: thumb_cmc..thumb_dist" in text and "index is the finger nearest the thumb" in text
    report = (out.parent / "five.report.md").read_text()
    assert "Agrees." in report and "| index_proximal | index_prox | index_proximal |" in report
    png = out.parent / "five.parts.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_spec_is_deterministic_and_finds_the_construction_overlaps(tmp_path):
    """Shadow's exported URDF: the pairs that overlap at every pose are the four the hand-written
    spec ignores (proximal phalanges in the palm's knuckle pockets)."""
    spec = load_spec("shadow")
    urdf = export_tree_urdf(spec.build_tree(), tmp_path, "shadow")
    ob = onboard(urdf)
    a = write_spec(ob, tmp_path / "a.yaml")
    b = write_spec(onboard(urdf), tmp_path / "b.yaml")
    assert a.read_bytes() == b.read_bytes()
    pairs = {frozenset(p) for p in yaml.safe_load(a.read_text())["self_collision"]["ignore_pairs"]}
    assert pairs == {frozenset(p) for p in spec.ignore_pairs}


def test_init_range_starts_at_neutral_toward_closing():
    assert init_range(-0.2, 1.8, 0.0, 1) == (0.0, 0.5)
    assert init_range(0.0, 1.2, 0.0, -1) == (0.0, 0.3)  # neutral is the closing limit: start slightly open
    assert init_range(-1.0, 1.0, 0.0, -1) == (-0.5, 0.0)
    assert init_range(-0.5, 0.5, 0.0, 0) == (-0.1, 0.1)


# ---------------------------------------------------------------------- bad models


def _urdf(tmp_path: Path, body: str, name: str = "bad.urdf") -> Path:
    p = tmp_path / name
    p.write_text(f'<robot name="bad">{body}</robot>')
    return p


BOX = '<collision><geometry><box size="0.02 0.02 0.02"/></geometry></collision>'


def test_a_model_without_movable_joints_is_refused(tmp_path):
    p = _urdf(tmp_path, f'<link name="a">{BOX}</link><link name="b">{BOX}</link>'
                        '<joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>')
    with pytest.raises(SpecError, match="movable joint") as e:
        onboard(p)
    assert str(p) in str(e.value)


def test_a_missing_mesh_file_is_named(tmp_path):
    p = _urdf(tmp_path, '<link name="a"><collision><geometry><mesh filename="meshes/palm.stl"/></geometry></collision></link>')
    with pytest.raises(SpecError, match="existing mesh file") as e:
        onboard(p)
    assert str(tmp_path / "meshes" / "palm.stl") in str(e.value)


def test_a_hand_without_an_opposable_chain_asks_for_the_thumb(tmp_path):
    with pytest.raises(SpecError, match=r"--thumb CHAIN") as e:
        onboard(MODELS / "four_parallel.urdf")
    assert "four_parallel.urdf" in str(e.value) and "no opposable chain" in str(e.value)
    ob = onboard(MODELS / "four_parallel.urdf", thumb="f1_dist")
    assert {p.name: p.links for p in ob.parts}["thumb_proximal"] == ("f1_prox",)
    with pytest.raises(SpecError, match="--thumb"):
        onboard(MODELS / "four_parallel.urdf", thumb="nosuchlink")


def test_unsupported_joint_types_are_refused(tmp_path):
    p = _urdf(tmp_path, f'<link name="a">{BOX}</link><link name="b">{BOX}</link>'
                        '<joint name="float" type="floating"><parent link="a"/><child link="b"/></joint>')
    with pytest.raises(SpecError, match="joint 'float' type") as e:
        onboard(p)
    assert str(p) in str(e.value)
    q = tmp_path / "hand.obj"
    q.write_text("")
    with pytest.raises(SpecError, match=r"\.urdf, \.xml or \.mjcf"):
        onboard(q)


def test_the_cli_reports_a_bad_model_and_exits_1(tmp_path, capsys):
    assert main(["hands", "onboard", str(MODELS / "four_parallel.urdf"), "--out", str(tmp_path / "s.yaml")]) == 1
    err = capsys.readouterr().err
    assert "cannot onboard" in err and "--thumb" in err
    assert not (tmp_path / "s.yaml").exists()


MJCF = """<mujoco model="pinch">
  <compiler angle="radian"/>
  <worldbody>
    <body name="palm">
      <geom type="box" size="0.04 0.02 0.01"/>
      <body name="left" pos="-0.03 0 0.01">
        <joint name="left_hinge" type="hinge" axis="0 1 0" range="-0.3 1.0" pos="0 0 0.005"/>
        <geom type="capsule" fromto="0 0 0 0 0 0.05" size="0.008"/>
      </body>
      <body name="right" pos="0.03 0 0.01">
        <joint name="right_hinge" type="hinge" axis="0 -1 0" range="-0.3 1.0"/>
        <geom type="capsule" fromto="0 0 0 0 0 0.05" size="0.008"/>
      </body>
    </body>
  </worldbody>
</mujoco>"""


def test_an_mjcf_hand_onboards(tmp_path):
    """MJCF: a hinge off its body's origin becomes a shapeless pivot link, folded into the finger."""
    p = tmp_path / "pinch.xml"
    p.write_text(MJCF)
    ob = onboard(p)
    got = {p.name: p.links for p in ob.parts}
    assert got["thumb"] == ("left__left_hinge", "left")
    assert got["index"] == ("right",)
    assert {n: s for n, (s, _) in ob.closing.items()} == {"left_hinge": 1, "right_hinge": 1}
    assert np.allclose(ob.approach, [0, 0, 1])


@pytest.mark.parametrize("hand, joint, lo, hi", [("allegro", "joint_12.0", 0.8, 1.396), ("shadow", "THJ4", 0.6, 1.31)])
def test_the_thumb_starts_opposed(hand, joint, lo, hi, tmp_path):
    """The thumb's base joint starts half to fully opposed, like the hand-written init ranges
    (allegro joint_12.0 [1.0, 1.396], shadow THJ4 [0.8, 1.2]), not at its neutral value."""
    urdf = export_tree_urdf(load_spec(hand).build_tree(), tmp_path, hand)
    ob = onboard(urdf)
    assert ob.opposition[0] == joint
    out = write_spec(ob, tmp_path / f"{hand}.yaml")
    got = yaml.safe_load(out.read_text())["init"]["joint_range"][joint]
    assert lo <= got[0] < got[1] <= hi + 1e-9


def test_a_thumb_that_only_flexes_gets_no_opposition_start():
    assert onboard(MODELS / "three_finger_turret.urdf").opposition is None  # finger A's axes are parallel


def test_primitives_replace_the_meshes_and_keep_the_kinematics_and_parts(hand_urdf_dir, tmp_path):
    """--primitives: OUT has only fitted boxes and capsules inline (no model file), the same joints, limits,
    parts and controller as the mesh spec kept beside it, and the same forward kinematics."""
    import torch

    from cedex.hands.model import HandModel

    urdf = hand_urdf_dir / "barrett_adagrasp" / "model.urdf"
    out = tmp_path / "bh.yaml"
    assert main(["hands", "onboard", str(urdf), "--out", str(out), "--primitives", "--no-report"]) == 0
    mesh = tmp_path / "bh.mesh.yaml"
    prim, full = load_spec(out), load_spec(mesh)
    raw = yaml.safe_load(out.read_text())
    assert "urdf" not in raw["model"] and full.model_path is not None
    kinds = {g.kind for link in prim.build_tree().links.values() for g in link.collision}
    assert kinds <= {"box", "capsule"} and "mesh" in {g.kind for link in full.build_tree().links.values()
                                                       for g in link.collision}
    assert prim.name == full.name == "bh"
    assert [(p.name, p.links, p.human) for p in prim.parts] == [(p.name, p.links, p.human) for p in full.parts]
    assert prim.closing_direction == full.closing_direction
    a, b = HandModel(prim), HandModel(full)
    assert a.joint_names == b.joint_names
    assert torch.equal(a.lower, b.lower) and torch.equal(a.upper, b.upper)
    g = torch.Generator().manual_seed(0)
    q = a.lower + (a.upper - a.lower) * torch.rand(5, a.dof, generator=g)
    pos, rot = torch.zeros(5, 3), torch.eye(3).expand(5, 3, 3)
    assert a.link_names == b.link_names
    assert torch.allclose(a.forward(pos, rot, q).links, b.forward(pos, rot, q).links, atol=1e-6)
