"""SRF's keypoint pairs: the link-level broad phase keeps exactly the pairs that measuring every pair keeps."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from cedex.hands.model import HandModel, HandPose


def _every_pair_measured(model: HandModel, i: np.ndarray, j: np.ndarray, margin: float = 0.003):
    """The closest approach of every candidate pair over the same configurations (no broad phase)."""
    with torch.no_grad():
        pose = HandPose(model.link_poses_local(model.range_configurations(512)))
        kp = model._apply(pose, model.keypoints_local, model._segments(model.keypoint_link))
        r = model.keypoint_radius
        closest = torch.cat([(kp[:, a] - kp[:, b]).norm(dim=-1).amin(0) - r[a] - r[b]
                             for a, b in zip(torch.as_tensor(i).split(16384), torch.as_tensor(j).split(16384))])
    keep = (closest < margin).numpy()
    return i[keep], j[keep], closest.numpy()


@pytest.mark.parametrize("hand", ["barrett", "allegro", "shadow", "robotiq3f"])
def test_broad_phase_keeps_the_pairs_of_measuring_every_pair(hand):
    model = HandModel.load(hand)
    n = model.keypoint_link.numel()
    i, j = np.triu_indices(n, k=1)
    links = model.keypoint_link.numpy()
    i, j = i[links[i] != links[j]], j[links[i] != links[j]]
    fast_i, fast_j = model._reachable_pairs(i, j)
    slow_i, slow_j, closest = _every_pair_measured(model, i, j)
    assert np.array_equal(fast_i, slow_i) and np.array_equal(fast_j, slow_j)
    # the broad phase had work to do: most pairs of different links never come near
    assert (closest > 0.01).mean() > 0.5
