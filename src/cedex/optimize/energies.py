"""The grasp energy: contact loss plus physics-aware losses (docs/design.md, "The method").

Shapes: B grasps, U (point, part) contact pairs, P hand surface points, Bp robot parts.
Every term returns (B,), one value per grasp, so grasps are optimised independently.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from ..align import AlignedMaps
from ..hands.model import HandModel, HandPose


@dataclass
class ContactTargets:
    """The contact loss's pairs for a batch: each grasp weighs the union of pairs by its own map.

    points: (U, 3) object points; part: (U,) robot part of each pair; weights: (B, U)
    c^r_k p^r_kb of the grasp's contact map (0 for pairs of other maps). ``groups`` holds,
    per contact map, its grasps and its own pairs, gathered once: points (Uk, 3), parts
    (Uk,) and weights (Bk, Uk); the loss evaluates a grasp on its map's pairs only, K times
    fewer than the union. Targets merged over several objects (:func:`merge_contact_targets`)
    keep only ``groups`` (the union fields None).
    """

    points: torch.Tensor | None
    part: torch.Tensor | None
    point_index: torch.Tensor | None
    weights: torch.Tensor | None
    groups: list[tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]]  # grasps, points, parts, weights
    entries: "ContactEntries | None" = None  # the loss's flat layout, built on its first evaluation

    needs_hand = False  # the loss reads the part SDFs at the pairs' points, not the hand surface points

    def loss(self, model: HandModel, pose: HandPose, hand: torch.Tensor | None = None) -> torch.Tensor:
        """(B,) the aligned contact loss L_c (``hand`` unused)."""
        return contact_loss(model, pose, self)

    def rows(self, idx: torch.Tensor, batch: int) -> "ContactTargets":
        """The targets of rows ``idx`` (B',) (ascending) of a batch of ``batch`` grasps, renumbered
        0..B'-1: each kept grasp keeps its map's pairs in their order, so its loss is the same."""
        new = torch.full((batch,), -1, dtype=torch.long, device=idx.device)
        new[idx] = torch.arange(idx.numel(), device=idx.device)
        groups = []
        for g, pts, part, w in self.groups:
            at = new[g]
            keep = at >= 0
            if bool(keep.any()):
                groups.append((at[keep], pts, part, w[keep]))
        return ContactTargets(points=self.points, part=self.part, point_index=self.point_index,
                              weights=None if self.weights is None else self.weights[idx], groups=groups)


@dataclass(frozen=True)
class ContactCells:
    """The contact loss's coarser point set: ``sites`` (n,) indices of well-spread object points
    (farthest-point sampling) and ``cell`` (N,) the site nearest to each of the N points."""

    sites: torch.Tensor
    cell: torch.Tensor


def contact_cells(object_points: torch.Tensor, n: int | None) -> ContactCells | None:
    """The ``n`` sites of :class:`ContactCells` for object points (N, 3); None where ``n`` is
    None or at least N (every point its own site)."""
    from ..pointsets import farthest_point_sampling

    pts = object_points.detach().cpu().double()
    if n is None or n >= len(pts):
        return None
    sites = torch.as_tensor(farthest_point_sampling(pts.numpy(), n, start=0), dtype=torch.long)
    cell = torch.cdist(pts, pts[sites]).argmin(1)  # (N,): ties to the lower site index
    return ContactCells(sites, cell)


def build_contact_targets(
    model: HandModel,
    object_points: torch.Tensor,
    maps: list[AlignedMaps],
    map_of_grasp: torch.Tensor,
    threshold: float,
    cells: ContactCells | None = None,
) -> ContactTargets:
    """Pairs (k, b) with c^r_k p^r_kb above ``threshold`` in any map, weighted per grasp.

    A map whose pairs all lie at or below ``threshold`` (a faint sampled map) keeps its
    strongest ones instead, those above half its largest weight: otherwise its contact loss
    would be 0 whatever the pose and its untouched initial poses would rank best.

    ``cells``: the pairs' weights are summed per (site, part) and the pairs lie at the sites:
    the same total weight per map and part on n instead of N points, so a broad map costs
    n / N of the part-distance evaluations (each point moves to a site at most a cell's
    radius away). ``point_index`` then indexes the sites.
    """
    w_maps = torch.stack([m.contact[:, None] * m.part for m in maps])  # (K, N, Bp)
    peak = w_maps.flatten(1).amax(1)[:, None, None]  # (K, 1, 1)
    cut = torch.minimum(torch.full_like(peak, threshold), 0.5 * peak)
    w_maps = torch.where((w_maps > cut) & (w_maps > 0), w_maps, torch.zeros_like(w_maps))
    if cells is not None:
        w_maps = w_maps.new_zeros(w_maps.shape[0], len(cells.sites), w_maps.shape[2]).index_add_(1, cells.cell, w_maps)
        object_points = object_points[cells.sites]
    used = (w_maps > 0).any(0)  # (N, Bp)
    k_idx, b_idx = torch.nonzero(used, as_tuple=True)
    weights_per_map = w_maps[:, k_idx, b_idx]  # (K, U)
    ta = model.tensor_args
    part = b_idx.to(ta.device)
    points = ta.tensor(object_points[k_idx])
    weights = ta.tensor(weights_per_map)[map_of_grasp.to(ta.device)]  # (B, U)
    map_of_grasp = map_of_grasp.cpu()
    groups = []
    for k in range(len(maps)):
        grasps = torch.nonzero(map_of_grasp == k).squeeze(1)
        if grasps.numel() == 0:
            continue
        pairs = torch.nonzero(weights_per_map[k] > 0).squeeze(1).to(ta.device)
        g = grasps.to(ta.device)
        groups.append((g, points[pairs], part[pairs], weights[g][:, pairs]))
    return ContactTargets(
        points=points,
        part=part,
        point_index=k_idx.to(ta.device),
        weights=weights,
        groups=groups,
    )


def merge_contact_targets(parts: list[tuple[int, ContactTargets]]) -> ContactTargets:
    """The targets of a batch over several objects: (offset, targets) per object, its grasps
    at rows offset.. of the batch, in order. One object's targets are returned as they are."""
    if len(parts) == 1 and parts[0][0] == 0:
        return parts[0][1]
    groups = [(g + off, pts, part, w) for off, t in parts for g, pts, part, w in t.groups]
    return ContactTargets(points=None, part=None, point_index=None, weights=None, groups=groups)


@dataclass(frozen=True)
class ContactEntries:
    """Every grasp's pairs in one list: E (grasp, point, part) entries, the evaluation plan of
    :meth:`~cedex.hands.shapes.ShapeSet.entry_table`, and a padded (B, Umax) layout of each
    grasp's entries (``pad``: entry index, ``weight``: 0 at padding) for a fixed-order sum."""

    points: torch.Tensor  # (E, 3)
    plan: object
    pad: torch.Tensor  # (B * Umax,)
    weight: torch.Tensor  # (B, Umax)
    valid: torch.Tensor  # (B, Umax) False at padding


def contact_entries(model: HandModel, targets: ContactTargets, batch: int) -> ContactEntries:
    """The :class:`ContactEntries` of ``targets``' groups for a batch of ``batch`` grasps."""
    ta = model.tensor_args
    grasp, points, part, weight, count = [], [], [], [], torch.zeros(batch, dtype=torch.long)
    for g, pts, prt, w in targets.groups:
        Bk, Uk = w.shape
        grasp.append(g.repeat_interleave(Uk))
        points.append(pts.repeat(Bk, 1))
        part.append(prt.repeat(Bk))
        weight.append(w.reshape(-1))
        count[g.cpu()] = Uk
    grasp, points, part, weight = torch.cat(grasp), torch.cat(points), torch.cat(part), torch.cat(weight)
    order = torch.argsort(grasp.cpu(), stable=True).to(grasp.device)  # entries grasp-major, in pair order
    grasp, points, part, weight = grasp[order], points[order], part[order], weight[order]
    umax = max(1, int(count.max()))
    start = torch.cumsum(count, 0) - count  # (B,) first entry of each grasp
    slot = torch.arange(umax)
    valid = slot[None, :] < count[:, None]  # (B, Umax)
    pad = torch.where(valid, start[:, None] + slot[None, :], torch.zeros_like(valid, dtype=torch.long))
    w_pad = torch.zeros(batch, umax, dtype=weight.dtype, device=weight.device)
    w_pad[valid.to(weight.device)] = weight
    return ContactEntries(points, model.shapes.entry_table(grasp, part), pad.reshape(-1).to(ta.device), w_pad,
                          valid.to(ta.device))


def contact_loss(model: HandModel, pose: HandPose, targets: ContactTargets) -> torch.Tensor:
    """L_c = sum_k c_k sum_b p_kb |SDF_b(o_k)|, normalised by the map's total weight (metres).

    One evaluation for all grasps, each on its own map's pairs (:class:`ContactEntries`, built
    on the first call): no loop over maps or grasps.
    """
    B = pose.links.shape[0]
    if targets.entries is None or targets.entries.weight.shape[0] != B:
        targets.entries = contact_entries(model, targets, B)
    e = targets.entries
    if e.points.shape[0] == 0:
        return pose.links.new_zeros(B)
    d = model.shapes.entry_sdf(pose.links, e.points, e.plan).abs()  # (E,)
    d = d.index_select(0, e.pad).reshape(e.weight.shape)  # (B, Umax), padding reads entry 0
    d = torch.where(e.valid, d, torch.zeros_like(d))
    return (e.weight * d).sum(-1) / e.weight.sum(-1).clamp_min(1e-9)


def object_sdf_at(sdf, points: torch.Tensor) -> torch.Tensor:
    """The object SDF at hand points (B, P, 3) -> (B, P).

    The hand model returns its points as a view of a point-major (P, B, 3) tensor; the
    lookup reads that tensor as it lies (a (B, P, 3) reshape would copy it forward and back).
    """
    return sdf.query(points.transpose(0, 1)).transpose(0, 1)


def spf(d: torch.Tensor, threshold: float, eta: float) -> torch.Tensor:
    """Surface pulling: sum over hand points within ``threshold`` of the surface of sqrt(|d|), / (|S| + eta).

    d: (B, P) object SDF at the hand's surface points.
    """
    near = (d.abs() < threshold).to(d.dtype)
    return (near * torch.sqrt(d.abs() + 1e-8)).sum(-1) / (near.sum(-1) + eta)


def part_point_table(model: HandModel, points=None) -> tuple[torch.Tensor, torch.Tensor]:
    """Surface point indices of each part, padded: (Bp, Pmax) and a validity mask.

    ``points``: a :class:`~cedex.hands.model.SurfacePoints` set (default: all of them).
    """
    parts = (points if points is not None else model.surface).part
    n = len(model.part_names)
    counts = torch.bincount(parts, minlength=n)
    pmax = max(1, int(counts.max()))
    table = torch.zeros(n, pmax, dtype=torch.long, device=parts.device)
    mask = torch.zeros(n, pmax, dtype=torch.bool, device=parts.device)
    for b in range(n):
        idx = torch.nonzero(parts == b).squeeze(1)
        table[b, : idx.numel()] = idx
        mask[b, : idx.numel()] = True
    return table, mask


def erf(d: torch.Tensor, table: tuple[torch.Tensor, torch.Tensor]) -> torch.Tensor:
    """External repulsion: mean over parts of the deepest penetration of that part's points (metres)."""
    idx, mask = table
    pen = torch.relu(-d).index_select(1, idx.reshape(-1)).view(d.shape[0], *idx.shape)  # (B, Bp, Pmax)
    pen = torch.where(mask, pen, torch.zeros_like(pen))
    has = mask.any(-1)
    return pen.amax(-1)[:, has].mean(-1)


def penetration_sum(d: torch.Tensor) -> torch.Tensor:
    """Total penetration depth of all hand points (metres): the penetration phase's ERF term."""
    return torch.relu(-d).sum(-1)


def shallow_penetration_sum(d: torch.Tensor, threshold: float) -> torch.Tensor:
    """Total penetration depth of the hand points less than ``threshold`` inside (metres): the
    penetration phase's SPF term, the inside half of SPF's band (deeper points SPF does not see)."""
    pen = torch.relu(-d)
    return torch.where(pen < threshold, pen, torch.zeros_like(pen)).sum(-1)


def srf(model: HandModel, pose: HandPose) -> torch.Tensor:
    """Self repulsion: over keypoint pairs of links that may collide, sum of max(0, r_i + r_j - |h_i - h_j|),
    each pair counted for the part of its first keypoint, averaged over parts."""
    pairs = model.keypoint_pairs
    if pairs.numel() == 0:
        return pose.links[:, 0, 0, 0] * 0.0  # zero, still part of the graph
    kp = model.keypoints(pose).transpose(0, 1)  # (K, B, 3): point-major rows, so the gathers are row copies
    i, j = pairs[:, 0].contiguous(), pairs[:, 1].contiguous()
    r = model.keypoint_radius
    reach = (r[i] + r[j])[:, None]  # (Q, 1)
    with torch.no_grad():
        dist = (kp.index_select(0, i) - kp.index_select(0, j)).norm(dim=-1)  # (Q, B)
    if not kp.requires_grad:
        return torch.relu(reach - dist).sum(0) / len(model.part_names)
    # most pairs are apart: the overlapping (pair, grasp) entries, found without autograd, are
    # evaluated again with it (the others add exact zeros to the value and the gradient)
    qa, ba = torch.nonzero(reach - dist > 0, as_tuple=True)  # (A,) pair, grasp
    B = kp.shape[1]
    flat = kp.reshape(-1, 3)  # (K * B, 3), row k * B + b
    d = (flat.index_select(0, i.index_select(0, qa) * B + ba) - flat.index_select(0, j.index_select(0, qa) * B + ba)).norm(dim=-1)
    pen = torch.relu(reach[:, 0].index_select(0, qa) - d)  # (A,)
    return kp.new_zeros(B).index_add(0, ba, pen) / len(model.part_names)


def joint_limit(model: HandModel, q: torch.Tensor) -> torch.Tensor:
    """How far each joint is beyond its limits, summed (radians)."""
    return (torch.relu(q - model.upper) + torch.relu(model.lower - q)).sum(-1)
