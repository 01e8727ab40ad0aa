"""``optimize.physics_losses`` governs both phases: on constructed poses, the energy of the main
phase and of the penetration phase moves the pose exactly where one of the named losses acts
(SPF: hand points within 1 cm of the surface; ERF: penetration at any depth; SRF: links in each
other), and ``none`` has no penetration phase at all."""

from __future__ import annotations

import pytest
import torch

from cedex.align import align_contacts, spec_mapping
from cedex.hands.model import HandModel
from cedex.optimize.config import PHYSICS_LOSS_SETS, EnergyWeights, OptimizeConfig
from cedex.optimize.energies import build_contact_targets, object_sdf_at
from cedex.optimize.init import fibonacci_sphere
from cedex.optimize.optimizer import ContactEnergy, descend, penetration_energy, penetration_probe
from cedex.rotations import matrix_to_rot6d, rot6d_to_matrix

from .test_energies import _slide_hand

R_OBJ = 0.025


def two_spheres() -> HandModel:
    """Two 1 cm sphere fingers 4 cm apart (b slides toward a), the palm 5 cm below them."""
    return _slide_hand(palm_z=-0.05, spacing=0.002)


class Ball:
    """A 2.5 cm sphere centred at ``c``."""

    def __init__(self, c):
        self.c = torch.tensor(c, dtype=torch.float64)

    def query(self, p):
        return (p - self.c).norm(dim=-1) - R_OBJ


# Constructed configurations, the wrist at the origin (sphere a at (-0.02, 0, 0)): the object's
# centre and the slide joint. "deep": the object around sphere a, all of a 1.3-1.7 cm inside,
# b slid away, nothing else within 1 cm of the surface; "shallow": the object beside a, a at most
# 5 mm inside; "self": b slid into a, the object far away.
CONFIGS = {"deep": ((-0.022, 0.0, 0.001), 0.02), "shallow": ((-0.05, 0.0, 0.0), 0.0), "self": ((1.0, 0.0, 0.0), -0.03)}
ACTS_ON = {"deep": {"erf"}, "shallow": {"spf", "erf"}, "self": {"srf"}}  # the losses that act on each


def _config(physics: str, **kw) -> OptimizeConfig:
    """No contact attraction (weight 0), joints within limits: only physics can move the pose."""
    return OptimizeConfig(n_init=1, top_k=1, physics_losses=physics, weights=EnergyWeights(contact=0.0), **kw)


def _energy(model: HandModel, ball: Ball, cfg: OptimizeConfig) -> tuple[ContactEnergy, torch.Tensor]:
    """The optimiser's energy on ``ball`` (an empty contact map) and the ball's surface points (256, 3)."""
    pts = fibonacci_sphere(256) * R_OBJ + ball.c
    maps = [align_contacts(pts, torch.zeros(256, dtype=torch.float64), torch.zeros(256, 16, dtype=torch.float64),
                           spec_mapping(model.spec))]
    targets = build_contact_targets(model, pts, maps, torch.zeros(1, dtype=torch.long), cfg.contact_threshold)
    return ContactEnergy(model, ball, targets, cfg), pts


def _params(q: float):
    pos = torch.zeros(1, 3, dtype=torch.float64, requires_grad=True)
    rot6 = matrix_to_rot6d(torch.eye(3, dtype=torch.float64)[None]).requires_grad_(True)
    return pos, rot6, torch.tensor([[q]], dtype=torch.float64, requires_grad=True)


def _grad_norm(e: torch.Tensor, params) -> float:
    if not e.requires_grad:
        return 0.0
    grads = torch.autograd.grad(e.sum(), params, allow_unused=True)
    return float(sum(g.abs().sum() for g in grads if g is not None))


def test_the_constructed_configurations_are_what_they_say():
    model = two_spheres()
    cfg = _config("all")
    for name, (centre, q) in CONFIGS.items():
        energy, _ = _energy(model, Ball(centre), cfg)
        terms, d = energy.terms(*_params(q))
        terms, d = {k: v.detach() for k, v in terms.items()}, d.detach()
        inside = torch.relu(-d)[d < 0]
        assert (float(terms["srf"]) > 0) == (name == "self")
        assert (float(terms["spf"]) > 0) == (name == "shallow"), name  # "deep": every point beyond the band
        assert (float(terms["erf"]) > 0) == (name != "self")
        if name == "deep":
            assert float(inside.min()) > cfg.spf_threshold and float(inside.max()) < 0.0175
        if name == "shallow":
            assert 0.0 < float(inside.max()) <= 0.0051


@pytest.mark.parametrize("physics", sorted(PHYSICS_LOSS_SETS))
def test_each_phase_moves_the_pose_exactly_where_a_named_loss_acts(physics):
    """Per configuration, the gradient of the main phase's energy and of the penetration phase's
    energy is non-zero exactly where one of the named losses acts on it; zero (exactly) elsewhere."""
    model = two_spheres()
    named = set(PHYSICS_LOSS_SETS[physics])
    cfg = _config(physics)
    for name, (centre, q) in CONFIGS.items():
        ball = Ball(centre)
        energy, pts = _energy(model, ball, cfg)
        moves = bool(ACTS_ON[name] & named)
        params = _params(q)
        terms, _ = energy.terms(*params)
        main = _grad_norm(energy.total(terms), params)
        assert (main > 1e-6) == moves and (moves or main == 0.0), (physics, name, "main", main)
        pose = model.forward(params[0], rot6d_to_matrix(params[1]), params[2])
        d = object_sdf_at(ball, model.surface_positions(pose))
        e_pen, s = penetration_energy(model, pose, d, penetration_probe(model, pts, 64), cfg)
        assert (s is not None) == ("srf" in named)
        pen = _grad_norm(e_pen, params)
        assert (pen > 1e-6) == moves and (moves or pen == 0.0), (physics, name, "penetration", pen)


@pytest.mark.parametrize("physics", sorted(PHYSICS_LOSS_SETS))
def test_the_optimisers_result_follows_the_named_losses(physics):
    """Both phases run (10 + 10 steps): a configuration is changed by the optimiser exactly where a
    named loss acts on it; with ``none`` the deep finger stays in the object and there is no
    penetration phase (10 recorded steps, not 20)."""
    model = two_spheres()
    named = set(PHYSICS_LOSS_SETS[physics])
    cfg = _config(physics, iterations=10, penetration_iterations=10, penetration_lr_scale=1.0)
    for name, (centre, q) in CONFIGS.items():
        energy, pts = _energy(model, Ball(centre), cfg)
        before = {k: v.detach() for k, v in energy.terms(*_params(q))[0].items()}
        eye = torch.eye(3, dtype=torch.float64)[None]
        run = descend(model, energy, torch.zeros(1, 3, dtype=torch.float64), eye, torch.tensor([[q]], dtype=torch.float64),
                      cfg, pts)
        moved = float(run.pos.abs().max() + (run.rot - eye).abs().max() + (run.q - q).abs().max())
        moves = bool(ACTS_ON[name] & named)
        assert (moved > 1e-5) == moves and (moves or moved == 0.0), (physics, name, moved)
        assert run.history.shape[0] == (10 if physics == "none" else 20)
        if name == "deep":  # pushed out where ERF acts, left deep in the object otherwise
            assert (float(run.terms["erf"]) < 0.5 * float(before["erf"])) == moves
        if name == "self":
            assert (float(run.terms["srf"]) < 0.5 * float(before["srf"])) == moves
