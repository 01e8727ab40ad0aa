"""Pre-simulation grasp quality: how deep a grasp starts in the object, how many hand links
touch it and whether its contacts' friction cones can balance a force from any direction.

The optimiser's energy says how well a grasp matches its contact map, not whether it
holds: among the 16 grasps per map of an evaluation run, the 4 lowest energies held
barely more often than 4 drawn at random. These geometric tests, on the same hand
surface points and object SDF the energy uses, choose the grasps a map keeps.

Shapes: B grasps, P hand surface points, W test directions, C contacts of all grasps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch

from ..hands.model import HandModel, HandPose
from .init import fibonacci_sphere


@dataclass(frozen=True)
class GraspQuality:
    """Per grasp (B,): the deepest hand surface point inside the object (m, >= 0), the
    hand's rigid bodies (links joined by fixed joints count once) with a surface point within
    the contact distance of the surface, the
    force-closure margin (see :func:`closure_margin`) and whether it is in force closure."""

    penetration: torch.Tensor
    links_in_contact: torch.Tensor
    closure_margin: torch.Tensor
    force_closure: torch.Tensor


def closure_margin(normals: torch.Tensor, grasp: torch.Tensor, batch: int, directions: torch.Tensor) -> torch.Tensor:
    """min over unit directions w of max over a grasp's contacts i of (-n_i . w).

    normals: (C, 3) outward object normals at the contacts; grasp: (C,) the grasp of each
    contact; directions: (W, 3) unit test directions. Returns (batch,), -2 for a grasp
    without contacts.

    The hand pushes on the object along -n_i, within a friction cone of half-angle
    atan(mu). The cones span every direction (the contacts can balance any force on the
    object, as the physics test's six pushes demand) exactly when no direction w lies in
    all their polar cones, i.e. when every w has a contact with angle(-n_i, w) < 90 deg +
    atan(mu): margin > -sin(atan(mu)). Two opposed contacts give 0, contacts on one face
    -1. Sampled directions make the test approximate only near the bound.
    """
    s = -normals @ directions.to(normals.dtype).T  # (C, W)
    best = s.new_full((batch, directions.shape[0]), -2.0)
    best = best.scatter_reduce(0, grasp[:, None].expand_as(s), s, reduce="amax", include_self=True)  # (B, W)
    return best.amin(-1)


@torch.no_grad()
def grasp_quality(model: HandModel, sdf, pose: HandPose, contact_distance: float = 0.003, friction: float = 1.0,
                  n_directions: int = 256, chunk: int = 256) -> GraspQuality:
    """The tests of B grasps at their poses, on every hand surface point. ``sdf`` is the
    object's SDF: its gradient is the outward normal. ``chunk`` grasps at a time."""
    dirs = fibonacci_sphere(n_directions).to(device=pose.links.device, dtype=pose.links.dtype)
    bound = -math.sin(math.atan(friction))
    body = model.surface_body  # (P,)
    pen, links, margin = [], [], []
    for s in range(0, pose.batch, chunk):
        part = HandPose(pose.links[s:s + chunk])
        pts = model.surface_positions(part).transpose(0, 1)  # (P, b, 3), the model's own layout
        d, g = _value_and_gradient(sdf, pts)  # (P, b), (P, b, 3)
        touch = d.abs() < contact_distance  # (P, b)
        per_body = torch.zeros(len(model.body_names), part.batch, dtype=pts.dtype, device=pts.device)
        per_body.index_add_(0, body, touch.to(pts.dtype))
        pi, bi = torch.nonzero(touch, as_tuple=True)
        normals = torch.nn.functional.normalize(g[pi, bi], dim=-1)
        pen.append(torch.relu(-d).amax(0))
        links.append((per_body > 0).sum(0))
        margin.append(closure_margin(normals, bi, part.batch, dirs))
    m = torch.cat(margin)
    return GraspQuality(torch.cat(pen), torch.cat(links), m, m > bound)


def selection_key(energy: torch.Tensor, quality: GraspQuality, max_penetration: float,
                  penetration_step: float | None = None) -> torch.Tensor:
    """(B,) a key whose ascending order is lexicographic in: deeper than ``max_penetration``
    (last), not in force closure, a lower contact score, then the energy.

    The contact score is the number of hand links in contact less one per
    ``penetration_step`` (m) of penetration (None: links only): among grasps that hold
    alike, the shallower one. Each level is shifted by more than the whole range of the
    levels below it, so the order is exact (in float64); the energy is reported unchanged.
    """
    energy = energy.double()
    span = (energy.max() - energy.min()).abs() + 1.0
    score = quality.links_in_contact.to(energy.dtype)
    if penetration_step:
        score = score - torch.floor(quality.penetration.to(energy.dtype) / penetration_step)
    step = span * (score.max() - score.min() + 2.0)  # above any (score level x span + energy) difference
    key = energy + span * (score.max() - score)
    key = key + step * (~quality.force_closure).to(energy.dtype)
    return key + 2.0 * step * (quality.penetration > max_penetration).to(energy.dtype)


def _value_and_gradient(sdf, pts: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """SDF value (...,) and gradient (..., 3) at pts (..., 3): the grid's own analytic
    gradient, or autograd for any other SDF with ``query``."""
    if hasattr(sdf, "value_and_gradient"):
        d, g = sdf.value_and_gradient(pts.reshape(-1, 3).to(sdf.values.dtype))
        return d.view(pts.shape[:-1]).to(pts.dtype), g.view(pts.shape).to(pts.dtype)
    with torch.enable_grad():
        p = pts.detach().requires_grad_(True)
        d = sdf.query(p)
        (g,) = torch.autograd.grad(d.sum(), p)
    return d.detach(), g
