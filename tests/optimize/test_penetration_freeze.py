"""``optimize.penetration_freeze``: in the penetration phase a grasp stops moving once its
penetration energy is 0, so it ends at the surface instead of stepping on (Adam's steps do not
shrink with the depth); grasps stay independent of their batch, and ending the phase early when
every grasp has stopped changes nothing but the time."""

from __future__ import annotations

import torch

import cedex.optimize.optimizer as optimizer
from cedex.align import align_contacts, spec_mapping
from cedex.optimize.energies import build_contact_targets, object_sdf_at
from cedex.optimize.init import fibonacci_sphere
from cedex.optimize.optimizer import ContactEnergy, descend

from .test_physics_losses import R_OBJ, Ball, _config, two_spheres

SHALLOW = (-0.05, 0.0, 0.0)  # the ball beside finger a: a at most 5 mm inside (test_physics_losses.CONFIGS)
FAR_WRIST = (0.0, 0.3, 0.0)  # a wrist 30 cm away: nothing near the ball


def _run(wrists, iterations: int, freeze: bool, **kw):
    """The penetration phase alone (no main steps) from wrists (B, 3), q = 0, on the shallow ball."""
    model = two_spheres()
    ball = Ball(SHALLOW)
    cfg = _config("all", iterations=0, penetration_iterations=iterations, penetration_lr_scale=1.0,
                  penetration_freeze=freeze, **kw)
    pts = fibonacci_sphere(256) * R_OBJ + ball.c
    maps = [align_contacts(pts, torch.zeros(256, dtype=torch.float64), torch.zeros(256, 16, dtype=torch.float64),
                           spec_mapping(model.spec))]
    B = len(wrists)
    targets = build_contact_targets(model, pts, maps, torch.zeros(B, dtype=torch.long), cfg.contact_threshold)
    energy = ContactEnergy(model, ball, targets, cfg)
    pos0 = torch.tensor(wrists, dtype=torch.float64)
    eye = torch.eye(3, dtype=torch.float64).expand(B, 3, 3)
    run = descend(model, energy, pos0, eye, torch.zeros(B, 1, dtype=torch.float64), cfg, pts)
    pose = model.forward(run.pos, run.rot, run.q)
    gap = object_sdf_at(ball, model.surface_positions(pose)).amin(-1)  # (B,) < 0: still inside
    return run, gap


def test_a_frozen_grasp_ends_at_the_surface_and_an_unfrozen_one_steps_past_it():
    free, gap_free = _run([(0.0, 0.0, 0.0)], 40, freeze=False)
    frozen, gap_frozen = _run([(0.0, 0.0, 0.0)], 40, freeze=True)
    assert float(gap_frozen[0]) >= 0.0 and float(gap_free[0]) >= 0.0  # both leave the ball
    # one step of 3 mm (lr_position, scale 1) at most past the surface, against Adam's momentum
    # carrying the unfrozen grasp on for several steps
    assert float(gap_frozen[0]) < 0.004
    assert float(gap_free[0]) > 2 * float(gap_frozen[0]) + 0.002
    # stopped for good: 20 more steps give the same grasp
    longer, _ = _run([(0.0, 0.0, 0.0)], 60, freeze=True)
    assert torch.equal(longer.pos, frozen.pos) and torch.equal(longer.q, frozen.q)


def test_frozen_grasps_do_not_depend_on_their_batch():
    both, _ = _run([(0.0, 0.0, 0.0), FAR_WRIST], 40, freeze=True)
    alone, _ = _run([(0.0, 0.0, 0.0)], 40, freeze=True)
    assert torch.allclose(both.pos[:1], alone.pos, atol=1e-12) and torch.allclose(both.q[:1], alone.q, atol=1e-12)
    # the far grasp never penetrated: not one parameter changed
    assert torch.equal(both.pos[1], torch.tensor(FAR_WRIST, dtype=torch.float64)) and float(both.q[1].abs()) == 0.0


def test_ending_the_phase_when_every_grasp_has_stopped_changes_nothing(monkeypatch):
    steps = []
    inner = optimizer.penetration_energy
    monkeypatch.setattr(optimizer, "penetration_energy", lambda *a: steps.append(1) or inner(*a))
    early, _ = _run([(0.0, 0.0, 0.0), FAR_WRIST], 45, freeze=True)
    ran_early, steps[:] = len(steps), []
    monkeypatch.setattr(optimizer, "FREEZE_CHECK", 10 ** 9)  # never asks: every step runs
    full, _ = _run([(0.0, 0.0, 0.0), FAR_WRIST], 45, freeze=True)
    assert ran_early < 45 and len(steps) == 45  # the phase did end early
    assert early.history.shape == full.history.shape == (45, 1)
    assert torch.equal(early.history, full.history) and torch.equal(early.history_min, full.history_min)
    assert torch.equal(early.pos, full.pos) and torch.equal(early.q, full.q) and torch.equal(early.rot, full.rot)


def test_a_tolerance_stops_a_grasp_where_the_exact_freeze_passed_it():
    """``penetration_tolerance``: the grasp takes the steps of the exact freeze (tolerance 0) until its penetration
    energy is at most the tolerance, then keeps its parameters: the same grasp as the exact freeze cut after that
    many steps, still a little inside; a tolerance above the starting energy takes no step at all."""
    exact, gap_exact = _run([(0.0, 0.0, 0.0)], 40, freeze=True)
    start, _ = _run([(0.0, 0.0, 0.0)], 0, freeze=True)
    assert float(gap_exact[0]) >= 0.0
    untouched, _ = _run([(0.0, 0.0, 0.0)], 40, freeze=True, penetration_tolerance=1e3)
    assert torch.equal(untouched.pos, start.pos) and torch.equal(untouched.q, start.q)
    # its energy is 0.157 at the start and 0.017 after one step (0 after the second): 0.05 stops it after one
    loose, gap_loose = _run([(0.0, 0.0, 0.0)], 40, freeze=True, penetration_tolerance=0.05)
    assert float(gap_loose[0]) < 0.0  # stopped before leaving the ball
    one, _ = _run([(0.0, 0.0, 0.0)], 1, freeze=True)
    assert torch.equal(one.pos, loose.pos) and torch.equal(one.q, loose.q) and not torch.equal(exact.pos, loose.pos)
