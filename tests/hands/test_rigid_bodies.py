"""Links joined by fixed joints are one rigid body: never paired for self-collision."""

from __future__ import annotations

from pathlib import Path

from cedex.hands.model import HandModel
from cedex.hands.tree import rigid_body_groups
from cedex.hands.spec import HandSpec


def _box(size, xyz):
    return {"box": {"size": size}, "origin": {"xyz": xyz}}


SPEC = {
    "name": "helpers",
    "model": {"builtin": {
        "links": [
            {"name": "palm", "collision": [_box([0.08, 0.02, 0.06], [0, 0, -0.03])]},
            # two collision helpers fixed to the palm, overlapping each other (like LEAP's *_collision_link_N)
            {"name": "helper_a", "collision": [_box([0.03, 0.02, 0.03], [0, 0, 0])]},
            {"name": "helper_b", "collision": [_box([0.03, 0.02, 0.03], [0.01, 0, 0])]},
            {"name": "finger", "collision": [{"capsule": {"radius": 0.008, "length": 0.04}, "origin": {"xyz": [0, 0, 0.02]}}]},
            {"name": "tip", "collision": [{"sphere": {"radius": 0.009}}]},
        ],
        "joints": [
            {"name": "fix_a", "type": "fixed", "parent": "palm", "child": "helper_a", "origin": {"xyz": [-0.02, 0, -0.02]}},
            {"name": "fix_b", "type": "fixed", "parent": "palm", "child": "helper_b", "origin": {"xyz": [-0.02, 0, -0.03]}},
            {"name": "flex", "type": "revolute", "parent": "palm", "child": "finger", "origin": {"xyz": [0.03, 0, 0]},
             "axis": [0, 1, 0], "limit": [-2.5, 2.5]},
            {"name": "fix_tip", "type": "fixed", "parent": "finger", "child": "tip", "origin": {"xyz": [0, 0, 0.045]}},
        ],
    }},
    "wrist_link": "palm",
    "palm": {"center": [0, 0.01, -0.03], "approach": [0, 1, 0]},
    "parts": [{"name": "palm", "links": ["palm", "helper_a", "helper_b"], "human": ["palm"]},
              {"name": "finger", "links": ["finger", "tip"], "human": ["index_distal"]}],
}


def _link_pairs(model):
    kp = model.keypoint_pairs.numpy()
    names = model.link_names
    return {frozenset((names[model.keypoint_link[i]], names[model.keypoint_link[j]])) for i, j in kp}


def test_rigid_bodies_group_fixed_children():
    model = HandModel(HandSpec.from_dict(SPEC, Path("helpers.yaml").resolve()))
    assert rigid_body_groups(model.tree) == {"palm": ["palm", "helper_a", "helper_b"], "finger": ["finger", "tip"]}


def test_fixed_siblings_are_not_paired_but_bodies_are():
    model = HandModel(HandSpec.from_dict(SPEC, Path("helpers.yaml").resolve()))
    pairs = _link_pairs(model)
    assert frozenset(("helper_a", "helper_b")) not in pairs  # one body: they always overlap
    # the fingertip swings down to the helpers (a real collision): it stays paired with them
    assert frozenset(("tip", "helper_a")) in pairs and frozenset(("tip", "helper_b")) in pairs


def test_a_part_takes_the_fixed_children_of_its_links():
    """The palm part names only `palm`: the helpers fixed to it are palm too, surface points included."""
    spec = dict(SPEC, parts=[{"name": "palm", "links": ["palm"], "human": ["palm"]},
                             {"name": "finger", "links": ["finger"], "human": ["index_distal"]}])
    short = HandModel(HandSpec.from_dict(spec, Path("short.yaml").resolve()))
    full = HandModel(HandSpec.from_dict(SPEC, Path("full.yaml").resolve()))
    assert short.link_part.tolist() == full.link_part.tolist()
    assert short.surface_part.tolist() == full.surface_part.tolist()


def test_a_shaped_link_in_no_part_is_still_an_error():
    import pytest

    from cedex.errors import SpecError

    spec = dict(SPEC, parts=[{"name": "palm", "links": ["palm"], "human": ["palm"]}])
    with pytest.raises(SpecError, match="link 'finger' is in none"):
        HandSpec.from_dict(spec, Path("bad.yaml").resolve()).build_tree()


class _Plane:
    """SDF of the half-space z < z0 (an object whose surface is the plane z = z0)."""

    def __init__(self, z0: float):
        self.z0 = z0

    def query(self, p):
        return p[..., 2] - self.z0


def test_quality_counts_a_rigid_body_once():
    """A plane through the palm and both helpers touches three links but one rigid body."""
    import torch

    from cedex.optimize.quality import grasp_quality

    model = HandModel(HandSpec.from_dict(SPEC, Path("helpers.yaml").resolve()))
    pose = model.forward(torch.zeros(1, 3, dtype=torch.float64).to(model.tensor_args.dtype),
                         torch.eye(3)[None].to(model.tensor_args.dtype), torch.zeros(1, model.dof).to(model.tensor_args.dtype))
    plane = _Plane(-0.03)
    pts = model.surface_positions(pose)[0]  # (P, 3)
    touch = (plane.query(pts).abs() < 0.003).numpy()
    links = {model.link_names[i] for i in model.surface_link.numpy()[touch]}
    assert links == {"palm", "helper_a", "helper_b"}  # the brute-force count by link: three
    q = grasp_quality(model, plane, pose, contact_distance=0.003)
    assert int(q.links_in_contact[0]) == 1
    assert model.body_names == ["palm", "finger"] and model.link_body.tolist() == [
        model.body_names.index("palm" if n in ("palm", "helper_a", "helper_b") else "finger") for n in model.link_names]
