"""The human synthesis energy over a batch of mixed grasp types equals each grasp's energy alone,
its touch term a brute-force minimum, and its gradients match too."""

from __future__ import annotations

import pytest
import torch

from cedex.hands.model import HandModel
from cedex.human.energy import HumanEnergy, HumanEnergyWeights
from cedex.human.taxonomy import BY_NAME
from cedex.optimize.init import initial_poses
from cedex.rotations import matrix_to_rot6d
from cedex.tensor_args import TensorArgs
from tests.optimize.test_optimize import Cube

TYPES = ("precision_pinch", "power_sphere", "tripod")


@pytest.fixture(scope="module")
def batch():
    model = HandModel.load("human", TensorArgs(dtype=torch.float64))
    gen = torch.Generator().manual_seed(3)
    pos, rot, _ = initial_poses(model, Cube.surface(512), len(TYPES), gen)
    lo, hi = model.lower, model.upper
    q = lo + torch.rand(len(TYPES), model.dof, generator=gen, dtype=torch.float64) * (hi - lo) * 0.5
    active = torch.stack([HumanEnergy.active_mask(model, list(BY_NAME[t].active)) for t in TYPES])
    posture = torch.stack([BY_NAME[t].posture(model.joint_names, lo, hi, model.closing_direction) for t in TYPES])
    return model, pos, matrix_to_rot6d(rot), q, active, posture


def _energy(model, active, posture):
    return HumanEnergy(model, Cube(), active, posture, HumanEnergyWeights(), hand_points=256)


def test_batched_terms_and_gradients_equal_one_grasp_at_a_time(batch):
    model, pos, rot6, q, active, posture = batch
    params = [x.clone().requires_grad_(True) for x in (pos, rot6, q)]
    e = _energy(model, active, posture)
    t, _ = e.terms(*params)
    e.total(t).sum().backward()
    for i in range(len(TYPES)):
        one = [x[i:i + 1].clone().requires_grad_(True) for x in (pos, rot6, q)]
        ei = _energy(model, active[i], posture[i])
        ti, _ = ei.terms(*one)
        for k in t:
            assert float(ti[k][0].detach()) == pytest.approx(float(t[k][i].detach()), rel=1e-9, abs=1e-12), k
        ei.total(ti).sum().backward()
        for a, b in zip(one, params):
            assert torch.allclose(a.grad[0], b.grad[i], rtol=1e-7, atol=1e-10)


def test_touch_is_the_mean_over_active_parts_of_the_nearest_point(batch):
    model, pos, rot6, q, active, posture = batch
    e = _energy(model, active, posture)
    with torch.no_grad():
        t, d = e.terms(pos, rot6, q)
    part = e.points.part
    for i, name in enumerate(TYPES):
        parts = [model.part_names.index(p) for p in BY_NAME[name].active]
        want = sum(float(d[i][part == b].abs().min()) for b in parts) / len(parts)
        assert float(t["touch"][i]) == pytest.approx(want, rel=1e-12)
