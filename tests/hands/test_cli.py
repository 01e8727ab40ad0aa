"""The ``cedex hands`` commands."""

from __future__ import annotations

import json

import pytest

from cedex.cli import main
from cedex.hands.registry import builtin_names

from .hand_cases import TEST_SPECS


def test_list_prints_one_builtin_per_line(capsys):
    assert main(["hands", "list"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines == builtin_names() and lines == sorted(lines)


def test_show_json_describes_joints_parts_and_mapping(capsys):
    assert main(["hands", "show", str(TEST_SPECS / "gripper2.yaml"), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["dof"] == 3 == len(info["joints"])
    assert [j["name"] for j in info["joints"]] == ["left_base", "right_base", "right_mid"]
    assert info["coupled_joints"] == [{"joint": "left_mid", "leader": "left_base", "multiplier": 0.8, "offset": pytest.approx(0.1)}]
    assert info["human_to_robot"]["thumb_distal"] == "left" and info["human_to_robot"]["ring_distal"] is None
    assert len(info["human_to_robot"]) == 16


def test_check_accepts_a_good_spec_and_rejects_a_bad_one(tmp_path, capsys):
    assert main(["hands", "check", str(TEST_SPECS / "gripper2.yaml")]) == 0
    assert "OK" in capsys.readouterr().out
    bad = tmp_path / "bad.yaml"
    bad.write_text((TEST_SPECS / "gripper2.yaml").read_text().replace("links: [left_proximal, left_distal]", "links: [left_proximal, left_distl]"))
    assert main(["hands", "check", str(bad)]) == 1
    err = capsys.readouterr().err
    assert "INVALID" in err and "parts[1].links[1]" in err and "left_distl" in err


def test_unknown_builtin_name_is_a_clear_error(capsys):
    assert main(["hands", "show", "alegro"]) == 1
    assert "expected a built-in hand" in capsys.readouterr().err


def test_export_urdf_writes_a_loadable_model(tmp_path, capsys):
    import pybullet as p

    assert main(["hands", "export-urdf", str(TEST_SPECS / "gripper2.yaml"), str(tmp_path)]) == 0
    urdf = tmp_path / "gripper2.urdf"
    assert capsys.readouterr().out.strip() == str(urdf)
    cid = p.connect(p.DIRECT)
    try:
        body = p.loadURDF(str(urdf), physicsClientId=cid)
        assert p.getNumJoints(body, physicsClientId=cid) == 5
        masses = [p.getDynamicsInfo(body, i, physicsClientId=cid)[0] for i in range(-1, 5)]
        assert all(m > 0 for m in masses)
    finally:
        p.disconnect(cid)


def test_export_of_a_mesh_hand_writes_hull_collision_meshes(tmp_path):
    """Mesh links are exported as the hulls the optimiser uses; visuals keep the full mesh."""
    import trimesh
    import yaml

    from cedex.hands.export import export_urdf

    (tmp_path / "m").mkdir()
    mesh = trimesh.creation.annulus(r_min=0.01, r_max=0.03, height=0.01)
    mesh.export(tmp_path / "m" / "ring.stl")
    (tmp_path / "r.urdf").write_text(
        '<robot name="r"><link name="base"><visual><geometry><mesh filename="m/ring.stl" scale="2 2 2"/></geometry></visual>'
        '<collision><geometry><mesh filename="m/ring.stl" scale="2 2 2"/></geometry></collision></link></robot>'
    )
    spec = {"name": "ringhand", "model": {"urdf": "r.urdf"}, "wrist_link": "base",
            "palm": {"center": [0, 0, 0], "approach": [0, 0, 1]},
            "parts": [{"name": "palm", "links": ["base"], "human": ["palm"]}]}
    (tmp_path / "r.yaml").write_text(yaml.safe_dump(spec))
    out = export_urdf(tmp_path / "r.yaml", tmp_path / "out")
    col = trimesh.load(out.parent / "ringhand_meshes" / "base_collision0.obj", force="mesh")
    vis = trimesh.load(out.parent / "ringhand_meshes" / "base_visual0.obj", force="mesh")
    assert col.is_convex and abs(col.bounds[1][0] - 0.06) < 1e-3  # scale applied
    assert not vis.is_convex and abs(vis.volume - 8 * mesh.volume) / (8 * mesh.volume) < 1e-6
