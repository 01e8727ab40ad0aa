"""The batched transforms of link-frame points and shape frames against one-point-at-a-time formulas."""

from __future__ import annotations

import pytest
import torch

from cedex.hands.model import HandModel
from cedex.rotations import rot6d_to_matrix
from cedex.tensor_args import TensorArgs
from tests.hands.hand_cases import all_hand_params

F64 = TensorArgs(dtype=torch.float64)


def _random_pose_params(model: HandModel, B: int, seed: int):
    gen = torch.Generator().manual_seed(seed)
    pos = 0.05 * torch.randn(B, 3, generator=gen, dtype=torch.float64)
    rot6 = torch.randn(B, 6, generator=gen, dtype=torch.float64)
    q = model.lower + (model.upper - model.lower) * torch.rand(B, model.dof, generator=gen, dtype=torch.float64)
    return pos, rot6, q


@pytest.mark.parametrize("hand", all_hand_params())
def test_points_and_normals_equal_each_links_transform(hand):
    """surface_points / keypoints (one padded product over links) equal R_l p + t_l point by point,
    and their gradients equal those of that formula."""
    model = HandModel.load(hand, F64)
    pos, rot6, q = _random_pose_params(model, 5, seed=3)
    sub = model.surface_subset(300)
    for points in (model.surface, sub):
        leaves = [t.clone().requires_grad_(True) for t in (pos, rot6, q)]
        pose = model.forward(leaves[0], rot6d_to_matrix(leaves[1]), leaves[2])
        x, n = model.surface_points(pose, points)
        T = pose.links[:, points.link]  # (B, P, 4, 4): each point's own link frame
        ref_x = (T[..., :3, :3] @ points.local[..., None]).squeeze(-1) + T[..., :3, 3]
        ref_n = (T[..., :3, :3] @ points.normals[..., None]).squeeze(-1)
        assert x.shape == ref_x.shape == (5, points.count, 3)
        assert torch.allclose(x, ref_x, atol=1e-12) and torch.allclose(n, ref_n, atol=1e-12)
        w = torch.randn(x.shape, generator=torch.Generator().manual_seed(1), dtype=torch.float64)
        g = torch.autograd.grad((w * x).sum() + (w * n).sum(), leaves, retain_graph=True)
        g_ref = torch.autograd.grad((w * ref_x).sum() + (w * ref_n).sum(), leaves)
        for a, b in zip(g, g_ref):
            assert torch.allclose(a, b, atol=1e-10)
    pose = model.forward(pos, rot6d_to_matrix(rot6), q)
    T = pose.links[:, model.keypoint_link]
    ref_k = (T[..., :3, :3] @ model.keypoints_local[..., None]).squeeze(-1) + T[..., :3, 3]
    assert torch.allclose(model.keypoints(pose), ref_k, atol=1e-12)


@pytest.mark.parametrize("hand", all_hand_params())
def test_shape_to_local_inverts_each_shape_frame(hand):
    """[x, 1] @ to_local equals the inverse of each shape's frame (link frame @ shape origin) applied to x."""
    model = HandModel.load(hand, F64)
    pos, rot6, q = _random_pose_params(model, 3, seed=5)
    pose = model.forward(pos, rot6d_to_matrix(rot6), q)
    shapes = model.shapes
    M = shapes.to_local(pose.links)  # (B, G, 4, 3)
    frames = pose.links[:, shapes.shape_link] @ shapes.shape_origin  # (B, G, 4, 4)
    x = 0.1 * torch.randn(7, 3, generator=torch.Generator().manual_seed(2), dtype=torch.float64)
    xh = torch.cat([x, torch.ones(7, 1, dtype=torch.float64)], -1)
    ref = (torch.linalg.inv(frames)[:, :, None] @ xh[None, None, :, :, None]).squeeze(-1)[..., :3]  # (B, G, 7, 3)
    assert torch.allclose(xh @ M, ref, atol=1e-12)
