"""Forward kinematics agrees with pybullet on the exported URDF; batched equals one-at-a-time."""

from __future__ import annotations

import pytest
import torch

from cedex.hands.export import export_tree_urdf
from cedex.hands.fk_check import fk_against_pybullet, random_q, random_wrist
from cedex.hands.model import HandModel
from cedex.tensor_args import TensorArgs

from .hand_cases import all_hand_params

F64 = TensorArgs(dtype=torch.float64)


@pytest.mark.parametrize("hand", all_hand_params())
def test_fk_matches_pybullet(hand, tmp_path):
    model = HandModel.load(hand, F64)
    urdf = export_tree_urdf(model.tree, tmp_path, model.name)
    agree = fk_against_pybullet(model, n=20, urdf=urdf)
    assert agree.links == len(model.link_names) and agree.configs == 20
    assert agree.max_rotation < 1e-5
    assert agree.base_position < 1e-9
    assert agree.max_position < 1e-5, f"largest link position difference {agree.max_position:.3g} m"


def test_fk_check_detects_a_wrong_joint_origin(tmp_path):
    """The check is not vacuous: an exported URDF with one joint moved by 1 mm fails it."""
    model = HandModel.load("allegro", F64)
    urdf = export_tree_urdf(model.tree, tmp_path, model.name)
    text = urdf.read_text()
    i = text.index('<joint name="joint_2.0"')
    j = text.index("<origin xyz=\"", i) + len("<origin xyz=\"")
    k = text.index(" ", j)
    urdf.write_text(text[:j] + repr(float(text[j:k]) + 0.001) + text[k:])
    agree = fk_against_pybullet(model, n=5, urdf=urdf)
    assert 0.0009 < agree.max_position < 0.0011


@pytest.mark.parametrize("hand", all_hand_params())
def test_batched_equals_one_at_a_time(hand):
    model = HandModel.load(hand, F64)
    pos, rot = random_wrist(6, seed=3)
    q = random_q(model, 6, seed=4)
    batched = model.forward(pos, rot, q)
    pts = torch.randn(6, 50, 3, dtype=torch.float64) * 0.06
    sdf_b = model.part_sdf(batched, pts)
    surf_b, nrm_b = model.surface_points(batched)
    for i in range(6):
        single = model.forward(pos[i:i + 1], rot[i:i + 1], q[i:i + 1])
        assert torch.allclose(single.links[0], batched.links[i], atol=1e-12)
        assert torch.allclose(model.part_sdf(single, pts[i:i + 1])[0], sdf_b[i], atol=1e-12)
        s, n = model.surface_points(single)
        assert torch.allclose(s[0], surf_b[i], atol=1e-12) and torch.allclose(n[0], nrm_b[i], atol=1e-12)
    # chunked evaluation is the same computation
    assert torch.allclose(model.part_sdf(batched, pts, chunk=4), sdf_b, atol=1e-12)


@pytest.mark.parametrize("hand", all_hand_params())
def test_pair_sdf_equals_part_sdf(hand):
    """The one-part-per-point evaluation (contact loss) equals the full part SDF, values and gradients."""
    model = HandModel.load(hand, F64)
    pos, rot = random_wrist(3, seed=5)
    pos = pos * 0.1
    q = random_q(model, 3, seed=6)
    g = torch.Generator().manual_seed(9)
    pts = torch.randn(200, 3, generator=g, dtype=torch.float64) * 0.08
    part = torch.randint(0, len(model.part_names), (200,), generator=g)
    pose = model.forward(pos, rot, q)
    full = model.part_sdf(pose, pts).gather(2, part[None, :, None].expand(3, -1, 1))[..., 0]
    pairs = model.part_sdf_pairs(pose, pts, part)
    assert torch.allclose(full, pairs, atol=1e-9)
    qq = q.clone().requires_grad_(True)
    model.part_sdf_pairs(model.forward(pos, rot, qq), pts, part).clamp(max=1).sum().backward()
    qf = q.clone().requires_grad_(True)
    d = model.part_sdf(model.forward(pos, rot, qf), pts).gather(2, part[None, :, None].expand(3, -1, 1))
    d.clamp(max=1).sum().backward()
    assert torch.allclose(qq.grad, qf.grad, atol=1e-7)


@pytest.mark.parametrize("hand", all_hand_params())
def test_entry_sdf_equals_pair_sdf_grasp_by_grasp(hand):
    """The contact loss's flat evaluation (every grasp's own pairs in one list) equals
    ``pair_sdf`` of each grasp alone, values and gradients."""
    model = HandModel.load(hand, F64)
    B = 3
    pos, rot = random_wrist(B, seed=15)
    q = random_q(model, B, seed=16)
    g = torch.Generator().manual_seed(17)
    counts = [40, 0, 65]  # a grasp without pairs too
    grasp = torch.cat([torch.full((n,), b) for b, n in enumerate(counts)])
    pts = torch.randn(len(grasp), 3, generator=g, dtype=torch.float64) * 0.08
    part = torch.randint(0, len(model.part_names), (len(grasp),), generator=g)
    qq = q.clone().requires_grad_(True)
    flat = model.shapes.entry_sdf(model.forward(pos * 0.1, rot, qq).links, pts, model.shapes.entry_table(grasp, part))
    (flat.clamp(max=1) * torch.linspace(0.5, 1.5, len(grasp), dtype=torch.float64)).sum().backward()
    qs = q.clone().requires_grad_(True)
    links = model.forward(pos * 0.1, rot, qs).links
    want = torch.cat([model.shapes.pair_sdf(links[b:b + 1], pts[grasp == b], part[grasp == b])[0] for b in range(B)])
    (want.clamp(max=1) * torch.linspace(0.5, 1.5, len(grasp), dtype=torch.float64)).sum().backward()
    assert torch.allclose(flat, want, atol=1e-12)
    assert torch.allclose(qq.grad, qs.grad, atol=1e-10)
    with torch.no_grad():  # the nearest shapes evaluated again with autograd: the same bits as the min alone
        plain = model.shapes.entry_sdf(model.forward(pos * 0.1, rot, q).links, pts, model.shapes.entry_table(grasp, part))
    assert torch.equal(plain, flat.detach())
