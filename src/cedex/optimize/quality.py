"""Pre-simulation grasp quality: how deep a grasp starts in the object, how many hand links
touch it and whether its contacts' friction cones can balance a force from any direction.

The optimiser's energy says how well a grasp matches its contact map, not whether it
holds: among the 16 grasps per map of an evaluation run, the 4 lowest energies held
barely more often than 4 drawn at random. These geometric tests, on the same hand
surface points and object SDF the energy uses, choose the grasps a map keeps. A grasp
that leaves a robot part with contact targets (a mapped part) away from the object has
not reached the pose its map asks for, and the physics test's short closing rarely
makes up for it (docs/design.md, "Selection"): such grasps rank after every grasp whose
mapped parts all touch.

Shapes: B grasps, P hand surface points, Bp robot parts, W test directions, C contacts of
all grasps.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import torch

from ..hands.model import HandModel, HandPose
from .energies import ContactTargets
from .init import fibonacci_sphere

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class GraspQuality:
    """Per grasp (B,): the deepest hand surface point inside the object (m, >= 0), the
    hand's rigid bodies (links joined by fixed joints count once) with a surface point within
    the contact distance of the surface, the
    force-closure margin (see :func:`closure_margin`), whether it is in force closure, and
    how many of its mapped parts (:func:`mapped_parts`) have no surface point within the
    contact distance of the object (inside counts as touching; None: no maps given)."""

    penetration: torch.Tensor
    links_in_contact: torch.Tensor
    closure_margin: torch.Tensor
    force_closure: torch.Tensor
    untouched_parts: torch.Tensor | None = None

    @property
    def rejected(self) -> torch.Tensor:
        """(B,) bool: a mapped part is away from the object (the grasp is not to be kept)."""
        if self.untouched_parts is None:
            return torch.zeros_like(self.force_closure)
        return self.untouched_parts > 0


def mapped_parts(targets: ContactTargets, batch: int, n_parts: int) -> torch.Tensor:
    """(batch, Bp) bool: the robot parts with a contact target of positive weight in each
    grasp's map, i.e. the parts the contact loss pulls onto the object."""
    out = torch.zeros(batch, n_parts, dtype=torch.bool)
    for grasps, _points, part, w in targets.groups:
        hits = torch.zeros(len(grasps), n_parts, dtype=w.dtype, device=w.device)
        hits.index_add_(1, part, (w > 0).to(w.dtype))
        out[grasps.cpu()] = (hits > 0).cpu()
    return out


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
                  n_directions: int = 256, chunk: int = 256, mapped: torch.Tensor | None = None) -> GraspQuality:
    """The tests of B grasps at their poses, on every hand surface point. ``sdf`` is the
    object's SDF: its gradient is the outward normal. ``chunk`` grasps at a time.
    ``mapped`` (B, Bp) bool: each grasp's mapped parts, for ``untouched_parts`` (parts
    without surface points are not checked)."""
    dirs = fibonacci_sphere(n_directions).to(device=pose.links.device, dtype=pose.links.dtype)
    bound = -math.sin(math.atan(friction))
    body = model.surface_body  # (P,)
    part = model.surface.part  # (P,)
    n_parts = len(model.part_names)
    pen, links, margin, near_parts = [], [], [], []
    for s in range(0, pose.batch, chunk):
        part_pose = HandPose(pose.links[s:s + chunk])
        pts = model.surface_positions(part_pose).transpose(0, 1)  # (P, b, 3), the model's own layout
        d, g = _value_and_gradient(sdf, pts)  # (P, b), (P, b, 3)
        touch = d.abs() < contact_distance  # (P, b)
        per_body = torch.zeros(len(model.body_names), part_pose.batch, dtype=pts.dtype, device=pts.device)
        per_body.index_add_(0, body, touch.to(pts.dtype))
        pi, bi = torch.nonzero(touch, as_tuple=True)
        normals = torch.nn.functional.normalize(g[pi, bi], dim=-1)
        near = torch.zeros(n_parts, part_pose.batch, dtype=pts.dtype, device=pts.device)
        near.index_add_(0, part, (d < contact_distance).to(pts.dtype))  # (Bp, b): inside counts
        pen.append(torch.relu(-d).amax(0))
        links.append((per_body > 0).sum(0))
        margin.append(closure_margin(normals, bi, part_pose.batch, dirs))
        near_parts.append((near > 0).T.cpu())
    m = torch.cat(margin)
    untouched = None
    if mapped is not None:
        has_points = torch.bincount(part.cpu(), minlength=n_parts) > 0  # (Bp,)
        untouched = (mapped.cpu() & has_points & ~torch.cat(near_parts)).sum(-1).to(m.device)
    return GraspQuality(torch.cat(pen), torch.cat(links), m, m > bound, untouched)


def selection_key(energy: torch.Tensor, quality: GraspQuality, max_penetration: float,
                  penetration_step: float | None = None) -> torch.Tensor:
    """(B,) a key whose ascending order is lexicographic in: deeper than ``max_penetration``
    (last), more mapped parts away from the object (``untouched_parts``; 0 passes the
    selection rule), not in force closure, a lower contact score, then the energy.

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
    untouched = quality.untouched_parts
    top = 0.0
    if untouched is not None:
        key = key + 2.0 * step * untouched.to(key)  # each untouched part above every closure / score / energy
        top = float(untouched.max()) if untouched.numel() else 0.0
    return key + 2.0 * step * (top + 1.0) * (quality.penetration > max_penetration).to(energy.dtype)


def passes_selection(quality: GraspQuality, max_penetration: float) -> torch.Tensor:
    """(B,) bool: a grasp the selection would keep without reservation: no deeper than
    ``max_penetration``, in force closure and, where the mapped-part rule ranks
    (``untouched_parts`` given), every mapped part touching."""
    ok = (quality.penetration <= max_penetration) & quality.force_closure
    if quality.untouched_parts is not None:
        ok = ok & (quality.untouched_parts == 0)
    return ok


def pooled_top_k(key: torch.Tensor, passing: torch.Tensor, top_k: int) -> torch.Tensor:
    """(K, top_k) indices into the object's K x M candidates (map-major) of the grasps to keep.

    key, passing: (K, M), a candidate's selection key (lower first) and whether it passes.
    Each map keeps its ``top_k`` lowest-key passing candidates. A map with fewer gives its
    free slots, maps in order, to the object's other passing candidates of lowest key (each
    kept once): a grasp that holds for another of the object's maps is worth more than one
    that does not for this one, and it keeps its own map's index. What no passing candidate
    fills takes the map's own lowest-key remaining candidates, as without pooling. Ties go
    to the lower index, so the choice is deterministic.
    """
    K, M = key.shape
    order = torch.argsort(key.reshape(-1).double(), stable=True).tolist()  # the object's candidates, best first
    flat_pass = passing.reshape(-1).tolist()
    taken = [False] * (K * M)
    slots: list[list[int]] = [[] for _ in range(K)]
    for i in order:  # each map's own passing candidates
        k = i // M
        if flat_pass[i] and len(slots[k]) < top_k:
            slots[k].append(i)
            taken[i] = True
    pool = iter([i for i in order if flat_pass[i] and not taken[i]])
    for k in range(K):  # free slots to the object's best unused passing candidates
        while len(slots[k]) < top_k:
            i = next(pool, None)
            if i is None:
                break
            slots[k].append(i)
            taken[i] = True
    for k in range(K):  # then the map's own best remaining candidates
        own = (i for i in order if i // M == k and not taken[i])
        while len(slots[k]) < top_k:
            i = next(own)
            slots[k].append(i)
            taken[i] = True
    return torch.tensor(slots, dtype=torch.long, device=key.device)


def rejected_per_map(quality: GraspQuality, maps: int) -> torch.Tensor:
    """(K,) how many of each map's candidates (grasps map-major, B = K x M) the mapped-part rule rejects."""
    return quality.rejected.reshape(maps, -1).sum(1)


def log_rejections(quality: GraspQuality, kept: torch.Tensor, maps: int, name: str, ranked: bool = True) -> None:
    """Log the candidates the mapped-part rule rejects, and the kept grasps among them: where the rule
    ranks (``ranked``, ``optimize.selection_mapped_parts``) a map with fewer passing candidates than
    ``top_k`` fills its rest with the least-bad rejected ones; where it does not, the count is a report."""
    rejected = quality.rejected
    log.info("%s: the mapped-part rule %s %d of %d candidates (%d maps); %d of the %d kept grasps fail it",
             name, "rejected" if ranked else "would reject (not ranked)", int(rejected.sum()), rejected.numel(),
             maps, int(rejected[kept].sum()), kept.numel())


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
