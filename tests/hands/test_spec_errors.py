"""A wrong spec or model gets an error that names the file, the field and what was expected."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from cedex.errors import SpecError
from cedex.hands.model import HandModel
from cedex.hands.spec import HandSpec

from .hand_cases import TEST_SPECS

GRIPPER = TEST_SPECS / "gripper2.yaml"


def _write(tmp_path: Path, data: dict, name: str = "hand.yaml") -> Path:
    p = tmp_path / name
    p.write_text(yaml.safe_dump(data, sort_keys=False))
    return p


def _gripper() -> dict:
    return yaml.safe_load(GRIPPER.read_text())


def _build(path: Path):
    return HandModel(HandSpec.from_yaml(path))


def test_misspelt_link_in_a_part(tmp_path):
    data = _gripper()
    data["parts"][1]["links"][1] = "left_distl"
    path = _write(tmp_path, data)
    with pytest.raises(SpecError) as e:
        _build(path)
    msg = str(e.value)
    assert str(path) in msg and "parts[1].links[1]" in msg and "a link of the model" in msg and "left_distl" in msg


def test_misspelt_wrist_link(tmp_path):
    data = _gripper()
    data["wrist_link"] = "plam"
    with pytest.raises(SpecError, match=r"field 'wrist_link': expected a link of the model .*got plam"):
        _build(_write(tmp_path, data))


def test_unknown_key_names_the_key(tmp_path):
    data = _gripper()
    data["parts"][0]["lnks"] = ["palm"]
    with pytest.raises(SpecError, match=r"field 'parts\[0\]\.lnks': expected one of the keys human, links, name"):
        HandSpec.from_yaml(_write(tmp_path, data))


def test_wrong_type_and_missing_field(tmp_path):
    data = _gripper()
    data["surface"]["spacing"] = "fine"
    with pytest.raises(SpecError, match=r"field 'surface\.spacing': expected a value of type number, got fine"):
        HandSpec.from_yaml(_write(tmp_path, data))
    data = _gripper()
    del data["palm"]
    with pytest.raises(SpecError, match=r"expected a 'palm' entry"):
        HandSpec.from_yaml(_write(tmp_path, data, "b.yaml"))


def test_unknown_human_part(tmp_path):
    data = _gripper()
    data["parts"][1]["human"] = ["pinky_distal"]
    with pytest.raises(SpecError, match=r"parts\[1\]\.human\[0\]': expected one of \[.*palm.*\], got pinky_distal"):
        HandSpec.from_yaml(_write(tmp_path, data))


def test_two_model_sources(tmp_path):
    data = _gripper()
    data["model"]["urdf"] = "x.urdf"
    with pytest.raises(SpecError, match=r"field 'model': expected exactly one of urdf, mjcf, builtin"):
        HandSpec.from_yaml(_write(tmp_path, data))


def test_coupling_to_unknown_joint(tmp_path):
    data = _gripper()
    data["coupling"][0]["leader"] = "left_bse"
    with pytest.raises(SpecError, match=r"coupling\[0\]\.leader': expected a joint of the model .*got left_bse"):
        _build(_write(tmp_path, data))


def test_link_with_collision_in_no_part(tmp_path):
    data = _gripper()
    data["parts"] = [p for p in data["parts"] if p["name"] != "right_distal"]
    with pytest.raises(SpecError, match=r"link 'right_distal' is in none"):
        _build(_write(tmp_path, data))


def test_builtin_joint_with_unknown_parent(tmp_path):
    data = _gripper()
    data["model"]["builtin"]["joints"][0]["parent"] = "palmm"
    with pytest.raises(SpecError, match=r"model\.builtin\.joints\[0\]\.parent': expected a link listed under model\.builtin\.links, got palmm"):
        _build(_write(tmp_path, data))


URDF = """<?xml version="1.0"?>
<robot name="r">
  <link name="base"><collision><geometry><mesh filename="meshes/base.stl"/></geometry></collision></link>
  <link name="f1"><collision><geometry><box size="0.01 0.01 0.04"/></geometry></collision></link>
  <joint name="j1" type="{jtype}"><parent link="base"/><child link="f1"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="1" effort="1" velocity="1"/></joint>
</robot>
"""


def _urdf_spec(tmp_path: Path, jtype: str = "revolute", with_mesh: bool = True) -> Path:
    (tmp_path / "meshes").mkdir(exist_ok=True)
    if with_mesh:
        import trimesh

        trimesh.creation.box((0.05, 0.05, 0.02)).export(tmp_path / "meshes" / "base.stl")
    (tmp_path / "r.urdf").write_text(URDF.format(jtype=jtype))
    spec = {
        "name": "r", "model": {"urdf": "r.urdf"}, "wrist_link": "base",
        "palm": {"center": [0, 0, 0.01], "approach": [0, 0, 1]},
        "parts": [{"name": "palm", "links": ["base"], "human": ["palm"]},
                  {"name": "finger", "links": ["f1"], "human": ["index_distal"]}],
    }
    return _write(tmp_path, spec)


def test_urdf_model_builds(tmp_path):
    model = _build(_urdf_spec(tmp_path))
    assert model.joint_names == ["j1"] and model.link_names == ["base", "f1"]


def test_urdf_with_missing_mesh(tmp_path):
    path = _urdf_spec(tmp_path, with_mesh=False)
    with pytest.raises(SpecError) as e:
        _build(path)
    msg = str(e.value)
    assert "r.urdf" in msg and "link 'base' collision[0] mesh" in msg and "an existing mesh file" in msg
    assert "meshes/base.stl" in msg


def test_urdf_with_unsupported_joint_type(tmp_path):
    with pytest.raises(SpecError, match=r"r\.urdf: field 'joint 'j1' type': expected revolute, continuous, prismatic or fixed .*got floating"):
        _build(_urdf_spec(tmp_path, jtype="floating"))


def test_ignored_link_may_have_a_missing_mesh(tmp_path):
    """Links left out with ignore_links are not loaded, so their meshes need not exist."""
    path = _urdf_spec(tmp_path, with_mesh=False)
    data = yaml.safe_load(path.read_text())
    # re-root at the finger: the base (with the missing mesh) is outside the model
    data["wrist_link"] = "f1"
    data["parts"] = [{"name": "finger", "links": ["f1"], "human": ["index_distal"]}]
    model = _build(_write(tmp_path, data))
    assert model.link_names == ["f1"] and model.dof == 0


def test_package_uri_resolution(tmp_path):
    """package://PKG/... resolves to an ancestor folder named PKG, or to package_dirs."""
    from cedex.hands.urdf import resolve_mesh_uri

    pkg = tmp_path / "my_hand_description"
    (pkg / "urdf").mkdir(parents=True)
    urdf = pkg / "urdf" / "hand.urdf"
    assert resolve_mesh_uri("package://my_hand_description/meshes/a.stl", urdf) == (pkg / "meshes" / "a.stl").resolve()
    other = tmp_path / "elsewhere"
    assert resolve_mesh_uri("package://foo/m/b.obj", urdf, {"foo": other}) == (other / "m" / "b.obj").resolve()
    assert resolve_mesh_uri("../meshes/c.stl", urdf) == (pkg / "meshes" / "c.stl").resolve()
    assert resolve_mesh_uri("file:///abs/d.stl", urdf) == Path("/abs/d.stl")


def test_locked_joint_becomes_fixed(tmp_path):
    data = _gripper()
    data["locked_joints"] = {"right_mid": 0.7}
    model = _build(_write(tmp_path, data))
    free = HandModel(HandSpec.from_yaml(GRIPPER))
    assert "right_mid" not in model.joint_names and model.dof == free.dof - 1
    import torch

    q_locked = torch.zeros(1, model.dof, dtype=torch.float32)
    q_free = torch.zeros(1, free.dof)
    q_free[0, free.joint_names.index("right_mid")] = 0.7
    pos, rot = torch.zeros(1, 3), torch.eye(3)[None]
    a = model.forward(pos, rot, q_locked).links
    b = free.forward(pos, rot, q_free).links
    assert torch.allclose(a, b, atol=1e-6)


def test_locking_a_leader_of_a_coupled_joint_is_an_error(tmp_path):
    data = _gripper()
    data["locked_joints"] = {"left_base": 0.2}
    with pytest.raises(SpecError, match=r"locked_joints\.left_base"):
        _build(_write(tmp_path, data))
