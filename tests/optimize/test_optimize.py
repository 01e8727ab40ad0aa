"""Optimisation on a 5 cm sphere and a 5 cm cube with opposing contact patches, for every
built-in robot hand: kept grasps touch their contact regions without penetrating."""

from __future__ import annotations

import hashlib

import numpy as np
import pytest
import torch

from cedex.align import align_contacts, spec_mapping
from cedex.hands.model import HandModel
from cedex.human_parts import HUMAN_PARTS
from cedex.hands.registry import builtin_names
from cedex.optimize.config import OptimizeConfig
from cedex.optimize.init import fibonacci_sphere
from cedex.optimize.optimizer import optimize_grasps
from cedex.rotations import quat_wxyz_to_matrix
from cedex.tensor_args import TensorArgs

ROBOT_HANDS = [h for h in builtin_names() if h != "human"]
HALF = 0.025  # sphere radius and cube half-extent: 5 cm objects


class Sphere:
    def query(self, p):
        return p.norm(dim=-1) - HALF

    @staticmethod
    def surface(n):
        return fibonacci_sphere(n) * HALF


class Cube:
    def query(self, p):
        q = p.abs() - HALF
        return q.clamp_min(0).norm(dim=-1) + q.amax(-1).clamp_max(0)

    @staticmethod
    def surface(n):
        g = torch.Generator().manual_seed(0)
        pts = (torch.rand(n, 3, generator=g, dtype=torch.float64) * 2 - 1) * HALF
        axis = torch.arange(n) % 3
        sign = torch.where(torch.arange(n) % 2 == 0, 1.0, -1.0).double()
        pts[torch.arange(n), axis] = sign * HALF
        return pts


def opposing_maps(points: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """A thumb patch at +x and an index-finger patch at -x (1 cm radius discs)."""
    r = torch.linalg.norm(points[:, 1:], dim=1)
    plus = (points[:, 0] > HALF * 0.6) & (r < 0.012)
    minus = (points[:, 0] < -HALF * 0.6) & (r < 0.012)
    contact = (plus | minus).double() * (1 - r / 0.012).clamp(0.3, 1)
    part = torch.zeros(points.shape[0], 16, dtype=torch.float64)
    part[plus, HUMAN_PARTS.index("thumb_distal")] = 1.0
    part[minus, HUMAN_PARTS.index("index_distal")] = 1.0
    return contact, part


def run(hand: str, shape, n_init: int = 64, seed: int = 0, selection: str = "energy"):
    """The optimiser on ``shape`` with opposing thumb/index patches; by default it keeps the
    lowest-energy grasps (the optimiser's own criterion, which the acceptance case is about)."""
    ta = TensorArgs(dtype=torch.float32)
    model = HandModel.load(hand, ta)
    pts = shape.surface(2048)
    contact, part = opposing_maps(pts)
    maps = [align_contacts(pts, contact, part, spec_mapping(model.spec))]
    cfg = OptimizeConfig(n_init=n_init, top_k=8, seed=seed, selection=selection)
    res = optimize_grasps(model, pts, shape, maps, cfg, seed_keys=(hand, type(shape).__name__))
    return model, pts, maps[0], res


def meets_target(hand: str, shape, pts, aligned, res) -> tuple[torch.Tensor, torch.Tensor]:
    """Per kept grasp (G,): does it meet the target (no penetration beyond 2 mm either way, every
    contacted robot part within 5 mm of its patch), and its penetration (m), in float64."""
    m64 = HandModel.load(hand, TensorArgs(dtype=torch.float64))
    pose = m64.forward(torch.as_tensor(res.wrist_pos, dtype=torch.float64),
                       quat_wxyz_to_matrix(torch.as_tensor(res.wrist_quat_wxyz, dtype=torch.float64)),
                       torch.as_tensor(res.q, dtype=torch.float64))
    # penetration both ways: hand points inside the object, object points inside the hand
    surf, _ = m64.surface_points(pose)
    dense = shape.surface(8000)
    pen = torch.maximum(torch.relu(-shape.query(surf)).amax(-1), torch.relu(-m64.hand_sdf(pose, dense)).amax(-1))
    ok = pen < 0.002
    contacted = [b for b in range(len(m64.part_names)) if float(aligned.per_part[b].sum()) > 1.0]
    assert len(contacted) >= 2, "the two patches must reach two robot parts"
    for b in contacted:
        region = pts[aligned.per_part[b] > 0.5]
        dist = m64.part_sdf(pose, region)[..., b].abs().amin(-1)
        ok &= dist < 0.005
    return ok, pen


@pytest.mark.slow
@pytest.mark.parametrize("shape", [Sphere(), Cube()], ids=["sphere", "cube"])
@pytest.mark.parametrize("hand", ROBOT_HANDS)
def test_kept_grasps_touch_contacts_without_penetration(hand, shape):
    """The rate over 16 kept grasps (top 8 of 64, two seeds) is at least 50 %.

    Measured over 4 seeds (8 grasps each), the per-grasp rate is 0.78 (Allegro, cube) to 1.0;
    a broken contact loss or penetration phase gives a rate near 0. The bound leaves room for
    rounding on other CPUs (CEDEX_PERTURB runs flipped an 80 %-of-8 bound): at a true rate of
    0.78, 16 grasps fall below 50 % with probability 0.3 %.
    """
    flags, pens = [], []
    for seed in (0, 1):
        model, pts, aligned, res = run(hand, shape, seed=seed)
        ok, pen = meets_target(hand, shape, pts, aligned, res)
        flags.append(ok)
        pens.append(pen)
    frac = float(torch.cat(flags).double().mean())
    assert frac >= 0.5, (f"{hand}: {frac:.0%} of kept grasps meet the target "
                         f"(penetration mm {np.round(torch.cat(pens).numpy() * 1e3, 2)})")


def test_same_seed_same_bytes(tmp_path):
    """run_optimize twice from the same files and config writes identical grasp files."""
    from cedex.io.contacts import ContactMaps, write_contacts
    from cedex.objects.prepare import IngestConfig, prepare_object
    from cedex.optimize.run import run_optimize

    obj = tmp_path / "sphere.h5"
    prepare_object("builtin:sphere_s", obj, object_id="sphere_s", config=IngestConfig(sdf_resolution=32))
    from cedex.objects.record import ObjectRecord

    rec = ObjectRecord.load(obj)
    pts = torch.as_tensor(rec.points, dtype=torch.float64)
    r = torch.linalg.norm(pts[:, 1:], dim=1)
    contact = ((pts[:, 0].abs() > 0.012) & (r < 0.01)).float().numpy()
    part = np.zeros((1, pts.shape[0], 16), dtype=np.float32)
    part[0, pts[:, 0] > 0, HUMAN_PARTS.index("thumb_distal")] = 1
    part[0, pts[:, 0] <= 0, HUMAN_PARTS.index("index_distal")] = 1
    write_contacts(tmp_path / "c.h5", ContactMaps(contact[None], part))
    cfg = OptimizeConfig(n_init=8, top_k=2, iterations=20, penetration_iterations=5)
    hand = "tests/hand_specs/gripper2.yaml"
    run_optimize(hand, obj, tmp_path / "c.h5", tmp_path / "a.h5", cfg, progress=False)
    run_optimize(hand, obj, tmp_path / "c.h5", tmp_path / "b.h5", cfg, progress=False)
    digest = lambda p: hashlib.sha256(p.read_bytes()).hexdigest()  # noqa: E731
    assert digest(tmp_path / "a.h5") == digest(tmp_path / "b.h5")
    from cedex.io.grasps import read_grasps

    g = read_grasps(tmp_path / "a.h5")
    assert g.count == 2 and g.q.shape == (2, 3) and set(g.energy_terms) == {"contact", "spf", "erf", "srf", "joint_limit"}


def test_penetration_phase_learning_rate_scale():
    """The penetration phase's step size follows penetration_lr_scale: from the initial poses
    (fingers in the cube or in each other), 10 penetration-only steps move the wrist further
    with a scale of 1 than with the default (lr_final_fraction, 0.1); a scale near 0 leaves it."""
    ta = TensorArgs(dtype=torch.float64)
    model = HandModel.load("tests/hand_specs/gripper2.yaml", ta)
    shape = Cube()
    pts = shape.surface(1024)
    contact, part = opposing_maps(pts)
    maps = [align_contacts(pts, contact, part, spec_mapping(model.spec))]
    moved = {}
    for scale in (1e-9, None, 1.0):
        cfg = OptimizeConfig(n_init=4, top_k=4, iterations=0, penetration_iterations=10, penetration_lr_scale=scale)
        res = optimize_grasps(model, pts, shape, maps, cfg, seed_keys=("g",))
        moved[scale] = float(np.abs(res.wrist_pos - res.init_wrist_pos[res.init_index]).max())
    assert moved[1e-9] < 1e-6 < moved[None] < moved[1.0]

