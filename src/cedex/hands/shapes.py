"""All collision shapes of a hand, evaluated together: signed distance from each shape,
link and robot part to batched query points.

Shapes are grouped by kind so each kind is one vectorised evaluation; mesh links
are convex hulls sampled from precomputed grids with ``grid_sample`` (trilinear,
differentiable in the query points).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
import torch.nn.functional as F

from ..tensor_args import TensorArgs
from .geometry import hull_grid, hull_of, safe_norm, sdf_box, sdf_capsule, sdf_cylinder, sdf_sphere
from .tree import Geometry

_KINDS = ("sphere", "box", "capsule", "cylinder", "mesh")


def apply_to_local(x: torch.Tensor, A: torch.Tensor) -> torch.Tensor:
    """``[x, 1] @ A`` for one (4, 3) transform per point: x (T, 3) or (B, T, 3), A (B, T, 4, 3) -> (B, T, 3).

    Three broadcast multiply-adds: a batched product of (1, 4) by (4, 3) matrices runs as
    B x T tiny matrix products, slower forward and backward."""
    return x[..., 0:1] * A[..., 0, :] + x[..., 1:2] * A[..., 1, :] + x[..., 2:3] * A[..., 2, :] + A[..., 3, :]


def primitive_sdf(kind: str, local: torch.Tensor, prm: torch.Tensor) -> torch.Tensor:
    """Signed distance of points ``local`` (..., 3) in their shape's frame to a sphere, box,
    capsule or cylinder with parameters ``prm`` (..., P) broadcast against them -> (...)."""
    if kind == "sphere":
        return sdf_sphere(local, prm[..., 0])
    if kind == "box":
        return sdf_box(local, prm)
    if kind == "capsule":
        return sdf_capsule(local, prm[..., 0], prm[..., 1])
    if kind == "cylinder":
        return sdf_cylinder(local, prm[..., 0], prm[..., 1])
    raise ValueError(f"primitive_sdf: not a primitive kind: {kind!r}")


@dataclass(frozen=True)
class PairPlan:
    """Which shapes each (point, part) pair needs: per kind, the slots in a (Q, S)
    layout, the pair of each slot and the shape (within its kind group)."""

    Q: int
    S: int
    groups: dict
    gather: torch.Tensor | None = None  # (Q * S,) position of each slot in [inf, kind results...]
    # per kind (T,): each slot's row of the (B * G, 4, 3) shape frames, in a plan of :meth:`ShapeSet.entry_table`
    frames: dict | None = None


@dataclass
class _Group:
    index: torch.Tensor  # (Gk,) positions in the global shape order
    link: torch.Tensor  # (Gk,) link index of each shape
    origin: torch.Tensor  # (Gk, 4, 4) link <- shape
    params: torch.Tensor  # (Gk, p)
    grids: torch.Tensor | None = None  # (Gk, 1, R, R, R) for hulls, indexed [z, y, x]
    lo: torch.Tensor | None = None  # (Gk, 3)
    hi: torch.Tensor | None = None  # (Gk, 3)


class ShapeSet:
    """The hand's collision shapes: ``G`` shapes on ``L`` links forming ``Bp`` parts."""

    def __init__(
        self,
        shapes: list[tuple[int, Geometry]],
        n_links: int,
        link_part: np.ndarray,
        n_parts: int,
        tensor_args: TensorArgs,
        mesh_resolution: int = 32,
    ):
        self.tensor_args = tensor_args
        self.n_shapes = len(shapes)
        self.n_links = n_links
        self.n_parts = n_parts
        ta = tensor_args
        self.shape_link = torch.tensor([l for l, _ in shapes], dtype=torch.long, device=ta.device)
        self.shape_origin = ta.tensor(np.stack([g.origin for _, g in shapes]) if shapes else np.zeros((0, 4, 4)))
        self.groups: dict[str, _Group] = {}
        for kind in _KINDS:
            sel = [i for i, (_, g) in enumerate(shapes) if g.kind == kind]
            if not sel:
                continue
            geoms = [shapes[i][1] for i in sel]
            if kind == "sphere":
                params = [[g.size[0]] for g in geoms]
            elif kind == "box":
                params = [[s / 2 for s in g.size] for g in geoms]
            elif kind in ("capsule", "cylinder"):
                params = [[g.size[0], g.size[1] / 2] for g in geoms]
            else:
                params = [[0.0] for _ in geoms]
            grp = _Group(
                index=torch.tensor(sel, dtype=torch.long, device=ta.device),
                link=torch.tensor([shapes[i][0] for i in sel], dtype=torch.long, device=ta.device),
                origin=ta.tensor(np.stack([g.origin for g in geoms])),
                params=ta.tensor(np.asarray(params, dtype=np.float64)),
            )
            if kind == "mesh":
                grids = [hull_grid(g, mesh_resolution) for g in geoms]
                # grid_sample's last grid coordinate indexes depth: store values as [z, y, x]
                grp.grids = ta.tensor(np.stack([gr.values.transpose(2, 1, 0) for gr in grids]))[:, None]
                grp.lo = ta.tensor(np.stack([gr.lo for gr in grids]))
                grp.hi = ta.tensor(np.stack([gr.hi for gr in grids]))
            self.groups[kind] = grp
        kind_of = np.zeros(len(shapes), dtype=np.int64)
        local_of = np.zeros(len(shapes), dtype=np.int64)
        for ki, kind in enumerate(_KINDS):
            if kind in self.groups:
                idx = self.groups[kind].index.cpu().numpy()
                kind_of[idx] = ki
                local_of[idx] = np.arange(len(idx))
        self.shape_kind = torch.as_tensor(kind_of, device=ta.device)
        self.shape_local = torch.as_tensor(local_of, device=ta.device)
        if "mesh" in self.groups:
            g = self.groups["mesh"]
            self.mesh_values = g.grids[:, 0].permute(0, 3, 2, 1).contiguous()  # (Gm, R, R, R) as [x, y, z]
        centres, radii = zip(*(_bounding_sphere(g) for _, g in shapes)) if shapes else ((), ())
        self.bound_center = ta.tensor(np.asarray(centres, dtype=np.float64).reshape(-1, 3))  # (G, 3) in the link frame
        self.bound_radius = ta.tensor(np.asarray(radii, dtype=np.float64))  # (G,)
        link_part = np.asarray(link_part)
        shape_part = link_part[[l for l, _ in shapes]] if shapes else np.zeros(0, dtype=int)
        self.part_shapes = [
            torch.tensor(np.flatnonzero(shape_part == b), dtype=torch.long, device=ta.device) for b in range(n_parts)
        ]
        self.link_shapes = [
            torch.tensor([i for i, (l, _) in enumerate(shapes) if l == k], dtype=torch.long, device=ta.device)
            for k in range(n_links)
        ]

    def to_local(self, link_poses: torch.Tensor) -> torch.Tensor:
        """Each shape's world-to-shape transform as a (4, 3) matrix: link_poses (B, L, 4, 4) -> (B, G, 4, 3).

        ``[x, 1] @ M = R^T (x - t)`` for the shape's frame (R, t): one product per point,
        no broadcast subtraction, and one small matrix per shape rather than per query."""
        pose = link_poses.index_select(1, self.shape_link) @ self.shape_origin  # (B, G, 4, 4)
        rot, pos = pose[..., :3, :3], pose[..., :3, 3]
        return torch.cat([rot, -(pos[..., None, :] @ rot)], dim=-2)

    def shape_sdf(self, link_poses: torch.Tensor, points: torch.Tensor) -> torch.Tensor:
        """Signed distance from every shape's surface.

        link_poses: (B, L, 4, 4) link frames in the query frame; points: (B, N, 3) or (N, 3).
        Returns (B, G, N), negative inside a shape.
        """
        B = link_poses.shape[0]
        if points.dim() == 2:
            points = points.unsqueeze(0).expand(B, -1, -1)
        N = points.shape[1]
        out = link_poses.new_empty(B, self.n_shapes, N)
        ones = points.new_ones(points.shape[:-1] + (1,))
        xh = torch.cat([points, ones], dim=-1)[:, None]  # (B, 1, N, 4) homogeneous
        to_local = self.to_local(link_poses)  # (B, G, 4, 3)
        for kind, g in self.groups.items():
            local = xh @ to_local.index_select(1, g.index)  # (B, Gk, N, 3)
            d = self._hull_sdf(g, local) if kind == "mesh" else primitive_sdf(kind, local, g.params[None, :, None, :])
            out[:, g.index] = d
        return out

    @staticmethod
    def _hull_sdf(g: _Group, local: torch.Tensor) -> torch.Tensor:
        """Trilinear lookup in each hull's grid; beyond the grid add the distance to it."""
        B, Gk, N, _ = local.shape
        lo, hi = g.lo[None, :, None, :], g.hi[None, :, None, :]
        inside = torch.maximum(torch.minimum(local, hi), lo)
        outside = safe_norm(local - inside)
        uvw = (inside - lo) / (hi - lo) * 2 - 1  # (B, Gk, N, 3) in [-1, 1]
        grid = uvw.permute(1, 0, 2, 3).reshape(Gk, B * N, 1, 1, 3)
        vals = F.grid_sample(g.grids, grid, mode="bilinear", padding_mode="border", align_corners=True)
        vals = vals.reshape(Gk, B, N).permute(1, 0, 2)
        return vals + outside

    def pair_table(self, part_idx: torch.Tensor) -> "PairPlan":
        """The evaluation plan of (point, part) pairs: for every pair the shapes of its part,
        padded to S per pair, grouped by shape kind. Build it once and reuse it."""
        s_max = max(1, max(int(t.numel()) for t in self.part_shapes))
        table = torch.zeros(self.n_parts, s_max, dtype=torch.long, device=part_idx.device)
        mask = torch.zeros(self.n_parts, s_max, dtype=torch.bool, device=part_idx.device)
        for b, idx in enumerate(self.part_shapes):
            table[b, : idx.numel()] = idx
            mask[b, : idx.numel()] = True
        shapes, valid = table[part_idx], mask[part_idx]  # (Q, S)
        Q, S = shapes.shape
        flat, vflat = shapes.reshape(-1), valid.reshape(-1)
        slot = torch.arange(Q * S, device=part_idx.device)
        groups = {}
        for ki, kind in enumerate(_KINDS):
            if kind not in self.groups:
                continue
            sel = torch.nonzero((self.shape_kind[flat] == ki) & vflat).squeeze(1)
            if sel.numel():
                groups[kind] = (slot[sel], sel // S, self.shape_local[flat[sel]])
        gather = torch.zeros(Q * S, dtype=torch.long, device=part_idx.device)  # 0: the +inf column
        start = 1
        for slots, _, _ in groups.values():
            gather[slots] = torch.arange(start, start + slots.numel(), device=part_idx.device)
            start += slots.numel()
        return PairPlan(Q, S, groups, gather)

    def pair_sdf(self, link_poses: torch.Tensor, points: torch.Tensor, part_idx: torch.Tensor,
                 plan: "PairPlan | None" = None) -> torch.Tensor:
        """Signed distance from point ``q`` to part ``part_idx[q]`` only.

        link_poses: (B, L, 4, 4); points: (Q, 3) or (B, Q, 3); part_idx: (Q,).
        Returns (B, Q). Far cheaper than :meth:`part_sdf` when each point needs
        one part (the contact loss): Q x S shape evaluations instead of N x G.
        """
        plan = plan if plan is not None else self.pair_table(part_idx)
        B = link_poses.shape[0]
        cols = [link_poses.new_full((B, 1), float("inf"))]
        to_local = self.to_local(link_poses)  # (B, G, 4, 3), once for every kind
        for kind, (slots, qi, loc) in plan.groups.items():
            g = self.groups[kind]
            A = to_local.index_select(1, g.index.index_select(0, loc))  # (B, T, 4, 3): each slot's shape
            x = points.index_select(-2, qi)  # (T, 3) or (B, T, 3)
            cols.append(self._kind_sdf(kind, g, loc, apply_to_local(x, A)))  # local: (B, T, 3) = R^T (x - t)
        # one gather into the (Q, S) layout (empty slots read +inf); its backward is an index_add
        out = torch.cat(cols, dim=1).index_select(1, plan.gather)
        return out.reshape(B, plan.Q, plan.S).amin(-1)

    def entry_table(self, grasp_idx: torch.Tensor, part_idx: torch.Tensor) -> "PairPlan":
        """The plan of E (grasp, point, part) entries: :meth:`pair_table` of ``part_idx`` (E,),
        each entry evaluated in the pose of its own grasp ``grasp_idx`` (E,)."""
        plan = self.pair_table(part_idx)
        frames = {kind: grasp_idx.index_select(0, qi) * self.n_shapes + self.groups[kind].index.index_select(0, loc)
                  for kind, (_, qi, loc) in plan.groups.items()}  # (T,) each slot's row of to_local
        return PairPlan(plan.Q, plan.S, plan.groups, plan.gather, frames)

    def entry_sdf(self, link_poses: torch.Tensor, points: torch.Tensor, plan: "PairPlan") -> torch.Tensor:
        """Signed distance of entry ``e``'s point to its part, in its grasp's pose: (E,).

        link_poses: (B, L, 4, 4); points: (E, 3); ``plan`` from :meth:`entry_table`. The
        entries of every grasp (and contact map) in one evaluation per shape kind: what
        :meth:`pair_sdf` computes per grasp group, without a call (and its graph) per group.

        The min over a part's shapes is found without autograd; where ``link_poses`` needs a
        gradient only each entry's nearest shape is evaluated again with autograd (E slots, not
        E x S): the same value bit for bit, and the min's gradient (which flows to the nearest
        shape alone; at an exact tie the min would split it)."""
        to_local = self.to_local(link_poses).reshape(-1, 4, 3)  # (B * G, 4, 3)
        frames = plan.frames

        def kind_sdf(kind: str, qi: torch.Tensor, loc: torch.Tensor, frame: torch.Tensor, A: torch.Tensor):
            local = apply_to_local(points.index_select(0, qi), A.index_select(0, frame))  # (T, 3)
            return self._kind_sdf(kind, self.groups[kind], loc, local[None])[0]

        with torch.no_grad():
            A = to_local.detach()
            cols = [link_poses.new_full((1,), float("inf"))]
            cols += [kind_sdf(kind, qi, loc, frames[kind], A) for kind, (_, qi, loc) in plan.groups.items()]
            out = torch.cat(cols).index_select(0, plan.gather).reshape(plan.Q, plan.S)
            best, arg = out.min(-1)  # (E,)
        if not to_local.requires_grad:
            return best
        # the nearest slot of every entry: its position in [inf, kind results...] -> (kind, slot of the kind)
        pos = plan.gather.reshape(plan.Q, plan.S).gather(1, arg[:, None])[:, 0]  # (E,)
        parts, order, start = [], [], 1
        for kind, (_, qi, loc) in plan.groups.items():
            T = qi.numel()
            e = torch.nonzero((pos >= start) & (pos < start + T)).squeeze(1)
            t = pos.index_select(0, e) - start
            parts.append(kind_sdf(kind, qi.index_select(0, t), loc.index_select(0, t), frames[kind].index_select(0, t),
                                  to_local))
            order.append(e)
            start += T
        shapeless = torch.nonzero(pos == 0).squeeze(1)  # a part without shapes: +inf, no gradient
        parts.append(best.index_select(0, shapeless))
        order.append(shapeless)
        d = torch.cat(parts)
        inv = torch.empty_like(arg)
        inv[torch.cat(order)] = torch.arange(len(inv), device=inv.device)
        return d.index_select(0, inv)

    def _kind_sdf(self, kind: str, g: _Group, loc: torch.Tensor, local: torch.Tensor) -> torch.Tensor:
        """Signed distance of points ``local`` (B, T, 3), each in the frame of shape ``loc[t]`` of kind group ``g``."""
        if kind == "mesh":
            return self._hull_sdf_gather(g, loc, local)
        return primitive_sdf(kind, local, g.params[loc][None])

    def _hull_sdf_gather(self, g: _Group, loc: torch.Tensor, local: torch.Tensor) -> torch.Tensor:
        """Trilinear lookup with a different hull grid per column: local (B, T, 3) -> (B, T)."""
        lo, hi = g.lo[loc][None], g.hi[loc][None]
        inside = torch.maximum(torch.minimum(local, hi), lo)
        outside = safe_norm(local - inside)
        vals = self.mesh_values  # (Gm, R, R, R)
        R = vals.shape[-1]
        u = (inside - lo) / (hi - lo) * (R - 1)
        i0 = u.detach().floor().clamp(0, R - 2).long()
        w = u - i0
        flat = vals.reshape(vals.shape[0], -1)
        grid = loc[None, :].expand(i0.shape[:-1])
        acc = 0.0
        for dx in (0, 1):
            wx = w[..., 0] if dx else 1 - w[..., 0]
            for dy in (0, 1):
                wy = w[..., 1] if dy else 1 - w[..., 1]
                for dz in (0, 1):
                    wz = w[..., 2] if dz else 1 - w[..., 2]
                    lin = ((i0[..., 0] + dx) * R + (i0[..., 1] + dy)) * R + (i0[..., 2] + dz)
                    acc = acc + wx * wy * wz * flat[grid, lin]
        return acc + outside

    def bound_gap(self, link_poses: torch.Tensor, points: torch.Tensor) -> torch.Tensor:
        """Broad phase: distance from each point to the nearest shape's bounding sphere,
        negative inside one. link_poses (B, L, 4, 4), points (N, 3) or (B, N, 3) -> (B, N).

        A point with a positive gap is outside every shape, so its hand SDF is positive."""
        with torch.no_grad():
            T = link_poses[:, self.shape_link]  # (B, G, 4, 4)
            centres = (T[..., :3, :3] @ self.bound_center[..., None]).squeeze(-1) + T[..., :3, 3]  # (B, G, 3)
            dist = torch.cdist(points.expand(link_poses.shape[0], -1, -1), centres)  # (B, N, G)
            return (dist - self.bound_radius).amin(-1) - 1e-6  # the margin covers cdist's rounding

    def hand_sdf_candidates(self, link_poses: torch.Tensor, points: torch.Tensor, candidates: int) -> torch.Tensor:
        """Signed distance from the whole hand at the ``candidates`` points of each
        configuration nearest to (or inside) a shape's bounding sphere: (B, C).

        ``points`` (N, 3) shared by all configurations, or (B, N, 3) one set each (grasps of
        different objects). Every point inside the hand is among them while at most C points
        lie in a bounding sphere, so a penetration sum over them equals the one over all N
        points at a fraction of the cost. No host sync.
        """
        N = points.shape[-2]
        C = min(int(candidates), N)
        idx = torch.topk(self.bound_gap(link_poses, points), C, dim=1, largest=False, sorted=False).indices
        near = points[idx] if points.dim() == 2 else torch.gather(points, 1, idx[..., None].expand(-1, -1, 3))
        return self.shape_sdf(link_poses, near).amin(1)  # (B, C)

    def reduce(self, shape_sdf: torch.Tensor, groups: list[torch.Tensor]) -> torch.Tensor:
        """Minimum over each group of shapes: (B, G, N) -> (B, N, len(groups)); +inf for an empty group."""
        B, _, N = shape_sdf.shape
        cols = []
        for idx in groups:
            if idx.numel() == 0:
                cols.append(shape_sdf.new_full((B, N), float("inf")))
            else:
                cols.append(shape_sdf[:, idx].amin(dim=1))
        return torch.stack(cols, dim=-1)

    def part_sdf(self, link_poses: torch.Tensor, points: torch.Tensor) -> torch.Tensor:
        """(B, N, Bp): signed distance from each robot part's surface."""
        return self.reduce(self.shape_sdf(link_poses, points), self.part_shapes)

    def link_sdf(self, link_poses: torch.Tensor, points: torch.Tensor) -> torch.Tensor:
        """(B, N, L): signed distance from each link's surface (+inf for links without shapes)."""
        return self.reduce(self.shape_sdf(link_poses, points), self.link_shapes)


def _bounding_sphere(g: Geometry) -> tuple[np.ndarray, float]:
    """Centre (3,) in the link frame and radius of a sphere enclosing shape ``g``."""
    origin = np.asarray(g.origin, dtype=np.float64)
    if g.kind == "sphere":
        c, r = np.zeros(3), float(g.size[0])
    elif g.kind == "box":
        c, r = np.zeros(3), float(np.linalg.norm(np.asarray(g.size, dtype=np.float64) / 2))
    elif g.kind == "capsule":
        c, r = np.zeros(3), float(g.size[0] + g.size[1] / 2)
    elif g.kind == "cylinder":
        c, r = np.zeros(3), float(np.hypot(g.size[0], g.size[1] / 2))
    else:
        v = np.asarray(hull_of(g).vertices, dtype=np.float64)
        c = (v.min(0) + v.max(0)) / 2
        r = float(np.linalg.norm(v - c, axis=1).max())
    return origin[:3, :3] @ c + origin[:3, 3], r
