"""Topological merging: human contact maps aligned to a robot hand's parts.

A robot part that carries several human parts (Allegro's third finger carries the
human ring and little fingers) gets one contact region from them. For parts i and
j with part maps C^i = C^h * P^i and C^j = C^h * P^j, object centroid M^o and
contact-weighted centroids M^i, M^j, every contacted point x of part i moves to
the object point nearest to the ray from M^o along

    v_x = normalize( (o_x - M^o)/|o_x - M^o| + (M^j - M^o)/|M^j - M^o| ),

and part j's points move toward M^i likewise; the merged map is the union of the
two remapped maps, summed where both land on the same point. Three or more parts
merge pairwise, in turn (docs/design.md, "The method").

Shapes: N object points, 16 human parts, Bp robot parts.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import torch
import torch.nn.functional as F

from .human_parts import HUMAN_PARTS

CONTACT_EPS = 1e-6


@dataclass(frozen=True)
class AlignedMaps:
    """The robot's maps: ``contact (N,)`` in [0, 1] and ``part (N, Bp)`` (rows sum to 1 where contacted),
    plus each robot part's own map ``per_part (Bp, N)``."""

    contact: torch.Tensor
    part: torch.Tensor
    per_part: torch.Tensor
    part_names: tuple[str, ...]


def nearest_point_to_rays(points: torch.Tensor, origin: torch.Tensor, dirs: torch.Tensor,
                          chunk: int = 64) -> torch.Tensor:
    """For each ray from ``origin`` along ``dirs`` (M, 3, unit), the index of the object
    point (N, 3) nearest to it (points behind the origin count by their distance to it)."""
    rel = points - origin  # (N, 3)
    rel_t = rel.T.contiguous()
    n2 = (rel * rel).sum(-1)  # (N,)
    out = torch.empty(dirs.shape[0], dtype=torch.long, device=points.device)
    # the squared distance to a unit ray is |rel|^2 - max(s, 0)^2, s the projection on it: three passes
    # in place over (m, N) rows, ``chunk`` rays at a time so that they stay in cache (a dense map
    # remaps every point: M = N); argmin is the slowest of the passes
    for a in range(0, dirs.shape[0], chunk):
        s = dirs[a:a + chunk] @ rel_t  # (m, N) projections on each ray
        s.clamp_(min=0.0).square_()
        torch.sub(n2, s, out=s)
        out[a:a + chunk] = s.argmin(dim=1)
    return out


def remap_toward(points: torch.Tensor, part_map: torch.Tensor, target: torch.Tensor, centroid: torch.Tensor) -> torch.Tensor:
    """Move part map (N,) toward ``target`` along the bisector rays; returns the remapped (N,) map.

    Where several points land on the same object point the largest value is kept,
    so a remapped map stays in [0, 1].
    """
    src = torch.nonzero(part_map > CONTACT_EPS).squeeze(1)
    out = torch.zeros_like(part_map)
    if src.numel() == 0:
        return out
    to_x = F.normalize(points[src] - centroid, dim=-1)
    to_t = F.normalize(target - centroid, dim=-1)
    v = F.normalize(to_x + to_t, dim=-1)
    # where x points straight away from the target the bisector is undefined: keep x's direction
    v = torch.where((to_x + to_t).norm(dim=-1, keepdim=True) < 1e-6, to_x, v)
    dest = nearest_point_to_rays(points, centroid, v)
    return out.scatter_reduce(0, dest, part_map[src], reduce="amax", include_self=True)


def merge_pair(points: torch.Tensor, ci: torch.Tensor, cj: torch.Tensor, centroid: torch.Tensor) -> torch.Tensor:
    """Merge two part maps (N,) into one region between them (the union, summed where both land)."""
    wi, wj = ci.sum(), cj.sum()
    if wi <= CONTACT_EPS:
        return cj.clone()
    if wj <= CONTACT_EPS:
        return ci.clone()
    mi = (ci[:, None] * points).sum(0) / wi
    mj = (cj[:, None] * points).sum(0) / wj
    return remap_toward(points, ci, mj, centroid) + remap_toward(points, cj, mi, centroid)


def merge_parts(points: torch.Tensor, maps: Sequence[torch.Tensor], centroid: torch.Tensor) -> torch.Tensor:
    """Merge any number of part maps pairwise, in turn: ((m1 + m2) + m3) + ..."""
    if not maps:
        return torch.zeros(points.shape[0], dtype=points.dtype, device=points.device)
    merged = maps[0].clone()
    for m in maps[1:]:
        merged = merge_pair(points, merged, m, centroid)
    return merged


def align_contacts(
    points: torch.Tensor,
    contact: torch.Tensor,
    part: torch.Tensor,
    mapping: Sequence[tuple[str, Sequence[str]]],
    human_parts: Sequence[str] = HUMAN_PARTS,
    centroid: torch.Tensor | None = None,
) -> AlignedMaps:
    """Align one human contact map to a robot hand.

    points: (N, 3) object points; contact: (N,) C^h in [0, 1]; part: (N, 16) P^h
    (one-hot or soft, rows summing to 1 where contacted); mapping: for each robot part
    its name and the human part names merged into it (``HandSpec.parts``). Human parts
    that no robot part carries are dropped. ``centroid``: M^o, default the points' mean.
    """
    if centroid is None:
        centroid = points.mean(0)
    col = {h: i for i, h in enumerate(human_parts)}
    per_part = []
    for _, humans in mapping:
        maps = [contact * part[:, col[h]] for h in humans]
        per_part.append(merge_parts(points, maps, centroid))
    per = torch.stack(per_part) if per_part else points.new_zeros(0, points.shape[0])  # (Bp, N)
    total = per.sum(0)
    contact_r = total.clamp(max=1.0)
    part_r = torch.where(total[:, None] > CONTACT_EPS, per.T / total.clamp_min(CONTACT_EPS)[:, None], torch.zeros_like(per.T))
    return AlignedMaps(contact_r, part_r, per, tuple(n for n, _ in mapping))


def hand_agnostic_maps(contact: torch.Tensor, part_names: Sequence[str]) -> AlignedMaps:
    """The maps of the ablation without alignment: ``contact`` is the human map (N,), the target of
    GenDexGrasp's hand-agnostic loss (``optimize/agnostic.py``), which assigns no part to any
    point; the uniform part map (N, Bp) only fills the grasps file's ``aligned/part``."""
    n = len(part_names)
    part = torch.full((contact.shape[0], n), 1.0 / max(1, n), dtype=contact.dtype, device=contact.device)
    per = contact[None].expand(n, -1).clone()
    return AlignedMaps(contact.clamp(0, 1), part, per, tuple(part_names))


def spec_mapping(spec) -> list[tuple[str, tuple[str, ...]]]:
    """(robot part, human parts) pairs of a hand spec, in the spec's part order."""
    return [(p.name, tuple(p.human)) for p in spec.parts]
