"""Audit recordings: the CLI writes .rrd files that `rerun rrd verify` accepts, with the expected entities."""

from __future__ import annotations

import re

import pytest

from cedex.audit.verify import rerun_command, rrd_entities, verify_rrd
from cedex.errors import InputError
from tests.dataset.fake_results import HANDS, K, OBJECTS, TOP_K, hand_spec, run_cli

G = K * TOP_K


@pytest.fixture(scope="session")
def recordings(fake_tree):
    out = {}
    for hand in HANDS:
        for oid in OBJECTS:
            rc = run_cli(["audit", "--hand", hand_spec(hand), "--object", oid, "--results",
                          str(fake_tree / "results"), "--verify", "--no-progress"])
            assert rc == 0
            out[hand, oid] = fake_tree / "results" / "audit" / hand / f"{oid}.rrd"
    return out


def test_every_recording_verifies(recordings):
    for path in recordings.values():
        assert path.is_file()
    report = verify_rrd(*recordings.values())
    assert f"{len(recordings)} files verified without error" in report


def test_expected_entities(recordings):
    from cedex.hands.model import HandModel

    for (hand, oid), path in recordings.items():
        ents = rrd_entities(path)
        model = HandModel.load(hand_spec(hand))
        want = {"/README", "/world/object/mesh", "/world/object/points", "/world/grasp/outcome",
                "/world/physics/displacement", "/physics/displacement_mm", "/maps/human_contact",
                "/maps/human_part", "/maps/robot_contact", "/maps/robot_part", "/optimization/current_map",
                "/grasp/metrics/success", "/grasp/metrics/energy", "/grasp/summary", "/log"}
        want |= {f"/optimization/energy_mean/map_{k}" for k in range(K)}
        want |= {f"/world/hand/{n}/geom_0" for n in model.link_names
                 if model.tree.links[n].visual or model.tree.links[n].collision}
        assert want <= set(ents), want - set(ents)
        assert "Mesh3D:vertex_positions" in ents["/world/object/mesh"]
        assert ("/world/physics/trajectory" in ents) == (hand == "gripper2")  # only gripper2's files record one
        assert ("/grasp/metrics/success_mujoco" in ents) == (hand == "gripper2")  # and MuJoCo's flags
        assert any(e.startswith("/view/") for e in ents) and "/viewport" in ents  # the blueprint


def test_one_hand_pose_per_grasp(recordings):
    import subprocess

    from cedex.hands.model import HandModel

    root = HandModel.load("leap").link_names[0]  # the wrist link
    path = recordings["leap", "cube_s"]
    out = subprocess.run(rerun_command() + ["rrd", "print", str(path)], capture_output=True, text=True).stdout
    rows = [int(m.group(1)) for m in re.finditer(
        rf"with (\d+) rows .* - /world/hand/{re.escape(root)} - data columns: \[Transform3D", out)]
    assert sum(rows) == G
    succ = [int(m.group(1)) for m in re.finditer(r"with (\d+) rows .* - /grasp/metrics/success - data columns: \[Scalars",
                                                 out)]
    assert sum(succ) == G


def test_verify_rejects_what_is_not_a_recording(tmp_path):
    bad = tmp_path / "bad.rrd"
    bad.write_bytes(b"not a recording")
    with pytest.raises(InputError, match="bad.rrd"):
        verify_rrd(bad)  # `rerun rrd verify` itself exits 0 here ("0 files verified")


def test_missing_inputs_are_named(fake_tree, tmp_path):
    import shutil

    from cedex.audit.recording import record_audit

    with pytest.raises(InputError, match=r"objects/nothing\.h5"):
        record_audit("leap", "nothing", fake_tree / "results", tmp_path / "x.rrd", progress=False)
    results = tmp_path / "results"
    shutil.copytree(fake_tree / "results", results)
    (results / "filtered" / "leap" / "cube_s.h5").unlink()
    with pytest.raises(InputError, match=r"filtered/leap/cube_s\.h5"):
        record_audit("leap", "cube_s", results, tmp_path / "x.rrd", progress=False)
    assert not (tmp_path / "x.rrd").exists()


def test_the_summary_sets_mujocos_verdict_beside_pybullets(fake_tree):
    """Each grasp's summary says whether the engines agree, and which one holds where they do not."""
    from cedex.audit.recording import _mujoco_rows
    from cedex.io.filtered import read_filtered

    f = read_filtered(fake_tree / "results" / "filtered" / "gripper2" / "cube_s.h5")
    pb, mj = f.success, f.extras["mujoco/success"]
    seen = set()
    for i in range(f.count):
        rows = "\n".join(_mujoco_rows(i, f, f.directions))
        assert f"| success in MuJoCo | {bool(mj[i])} (" in rows
        assert f"{f.extras['mujoco/failure_reason'][i]} / {f.extras['mujoco/strict_failure_reason'][i]}" in rows
        want = ("agree" if pb[i] == mj[i] else f"disagree: held in {'pybullet' if pb[i] else 'MuJoCo'} only")
        assert f"the engines {want}" in rows
        seen.add(bool(pb[i] == mj[i]))
    assert seen == {True, False}  # the fake file has both cases
    leap = read_filtered(fake_tree / "results" / "filtered" / "leap" / "cube_s.h5")
    assert _mujoco_rows(0, leap, leap.directions) == []
