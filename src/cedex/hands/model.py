"""HandModel: one class for every hand. Joints and limits, batched forward kinematics,
labelled surface points, self-collision keypoints and differentiable part SDFs.

All tensors come from one :class:`TensorArgs`. Shapes: B configurations, D actuated
joints, J model joints (after locking), L links, P surface points, K keypoints,
Bp robot parts, N query points.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from ..errors import SpecError
from ..rotations import make_transform
from ..seeding import numpy_rng
from ..tensor_args import CPU, TensorArgs
from .geometry import geometry_area, geometry_keypoints, sample_surface
from .shapes import ShapeSet
from .spec import HandSpec
from .tree import Joint, KinematicTree, Link, rigid_body_groups, tree_to_urdf


@dataclass(frozen=True)
class SurfacePoints:
    """Points on the hand's surface in their links' frames, sorted by link.

    local, normals: (P, 3); link, part: (P,) link and robot part of each point;
    segments: the (link, start, end) runs used to transform them; index: (P,) positions
    in the full surface set for a subset (None for the full set itself).
    """

    local: torch.Tensor
    normals: torch.Tensor
    link: torch.Tensor
    part: torch.Tensor
    segments: tuple[tuple[int, int, int], ...]
    index: torch.Tensor | None = None

    @property
    def count(self) -> int:
        return int(self.local.shape[0])


@dataclass(frozen=True)
class HandPose:
    """Link frames of B configurations in the object frame: ``links (B, L, 4, 4)``."""

    links: torch.Tensor

    @property
    def batch(self) -> int:
        return self.links.shape[0]


class HandModel:
    """A hand built from a :class:`HandSpec`."""

    def __init__(self, spec: HandSpec, tensor_args: TensorArgs = CPU, seed: int = 0):
        import pytorch_kinematics as pk

        self.spec = spec
        self.name = spec.name
        self.tensor_args = ta = tensor_args
        self.tree: KinematicTree = spec.build_tree()
        tree = self.tree

        # ---------------------------------------------------------------- kinematics
        fk_tree = tree
        if not tree.joints:  # pytorch-kinematics needs at least one joint
            root = tree.root()
            fk_tree = KinematicTree(
                tree.name, {**tree.links, "__anchor": Link("__anchor")}, [Joint("__anchor", "fixed", root, "__anchor")]
            )
        self.fk_urdf = tree_to_urdf(fk_tree, geometry=False)
        self.chain = pk.build_chain_from_urdf(self.fk_urdf).to(dtype=ta.dtype, device=ta.device)
        self.model_joint_names: list[str] = list(self.chain.get_joint_parameter_names())
        _exact_chain_constants(self.chain, fk_tree, self.model_joint_names, ta)
        by_name = {j.name: j for j in tree.joints}
        actuated = [j.name for j in tree.joints if j.movable and j.mimic is None]
        self.joint_names: list[str] = list(spec.joint_order) if spec.joint_order else actuated
        A = np.zeros((len(self.model_joint_names), len(self.joint_names)))
        b = np.zeros(len(self.model_joint_names))
        col = {n: i for i, n in enumerate(self.joint_names)}
        for r, n in enumerate(self.model_joint_names):
            mult, off, cur, seen = 1.0, 0.0, by_name[n], set()
            while cur.mimic is not None:
                if cur.name in seen:
                    raise SpecError(spec.file, "coupling", "couplings without a cycle", f"a cycle through '{cur.name}'")
                seen.add(cur.name)
                leader = by_name.get(cur.mimic.leader)
                if leader is None or not leader.movable:
                    raise SpecError(
                        spec.file, f"coupling of joint '{cur.name}'", "a movable leader joint of the model", cur.mimic.leader
                    )
                off = mult * cur.mimic.offset + off
                mult = mult * cur.mimic.multiplier
                cur = leader
            A[r, col[cur.name]] = mult
            b[r] = off
        self.coupling_np = (A, b)  # float64 (J, D), (J,): exact, whatever the tensors' dtype
        self.coupling_matrix = ta.tensor(A)  # (J, D)
        self.coupling_offset = ta.tensor(b)  # (J,)
        lower, upper = spec.actuated_limits(tree, self.joint_names)
        self.limits_np = (lower.copy(), upper.copy())  # float64 (D,), (D,)
        self.lower = ta.tensor(lower)
        self.upper = ta.tensor(upper)
        self.closing_direction = ta.tensor(
            np.array([spec.closing_direction.get(n, 1) for n in self.joint_names], dtype=float)
        )

        # ---------------------------------------------------------------- links and parts
        # depth-first from the root, so link 0 is the wrist frame
        self.link_names: list[str] = tree.descendants(tree.root())
        self.link_index = {n: i for i, n in enumerate(self.link_names)}
        self._frame_idx = torch.tensor(
            [self.chain.frame_to_idx[n] for n in self.link_names], dtype=torch.long, device=ta.device
        )
        self.part_names: list[str] = [p.name for p in spec.parts]
        link_part = np.full(len(self.link_names), -1, dtype=np.int64)
        for n, bi in spec.link_parts(tree).items():  # a part's links and their fixed children
            link_part[self.link_index[n]] = bi
        self.link_part = link_part
        # rigid bodies (links joined by fixed joints: collision helpers, pads, tips) count as one
        # wherever contacts are counted (the quality selection)
        self.body_names: list[str] = list(rigid_body_groups(tree))
        body_of = {n: bi for bi, members in enumerate(rigid_body_groups(tree).values()) for n in members}
        self.link_body = np.array([body_of[n] for n in self.link_names], dtype=np.int64)  # (L,)

        # ---------------------------------------------------------------- shapes
        shapes = [(self.link_index[n], g) for n in self.link_names for g in tree.links[n].collision]
        self.shapes = ShapeSet(
            shapes, len(self.link_names), link_part, len(self.part_names), ta, spec.mesh_sdf_resolution
        )
        self._shape_list = shapes

        # ---------------------------------------------------------------- surface points
        rng = numpy_rng(seed, "hand-surface", spec.name)
        pts, nrm, plink = [], [], []
        for li, n in enumerate(self.link_names):
            for g in tree.links[n].collision:
                k = max(spec.min_points_per_link, int(round(geometry_area(g) / spec.surface_spacing**2)))
                p, nm = sample_surface(g, k, rng)
                pts.append(p)
                nrm.append(nm)
                plink.append(np.full(len(p), li))
        pts_np = np.concatenate(pts) if pts else np.zeros((0, 3))
        nrm_np = np.concatenate(nrm) if nrm else np.zeros((0, 3))
        plink_np = np.concatenate(plink) if plink else np.zeros(0, dtype=np.int64)
        # drop points buried inside another shape of the same link (the union's surface remains)
        keep = self._outer_surface_mask(pts_np, nrm_np, plink_np)
        self.surface_local = ta.tensor(pts_np[keep])  # (P, 3) link frame
        self.surface_normals_local = ta.tensor(nrm_np[keep])  # (P, 3)
        self.surface_link = torch.as_tensor(plink_np[keep], dtype=torch.long, device=ta.device)  # (P,)
        self.surface_part = torch.as_tensor(link_part[plink_np[keep]], dtype=torch.long, device=ta.device)
        self.surface_body = torch.as_tensor(self.link_body[plink_np[keep]], dtype=torch.long, device=ta.device)  # (P,)

        # ---------------------------------------------------------------- keypoints
        kp, kr, kl = [], [], []
        for li, g in shapes:
            c, r = geometry_keypoints(g, spec.keypoint_spacing)
            kp.append(c)
            kr.append(r)
            kl.append(np.full(len(c), li))
        self.keypoints_local = ta.tensor(np.concatenate(kp) if kp else np.zeros((0, 3)))  # (K, 3)
        self.keypoint_radius = ta.tensor(np.concatenate(kr) if kr else np.zeros(0))  # (K,)
        self.keypoint_link = torch.as_tensor(
            np.concatenate(kl) if kl else np.zeros(0, dtype=np.int64), dtype=torch.long, device=ta.device
        )
        self._layouts: dict[tuple, tuple] = {}
        self.keypoint_pairs = self._keypoint_pairs()  # (Q, 2)
        self._surface_segments = self._segments(self.surface_link)
        self.surface = SurfacePoints(self.surface_local, self.surface_normals_local, self.surface_link,
                                     self.surface_part, tuple(self._surface_segments))
        self._subsets: dict[int, SurfacePoints] = {}
        self._keypoint_segments = tuple(self._segments(self.keypoint_link))

        # ---------------------------------------------------------------- palm
        self.palm_center = ta.tensor(spec.palm_center)
        self.palm_approach = ta.tensor(spec.palm_approach)

    # ------------------------------------------------------------------ construction helpers
    def _outer_surface_mask(self, pts: np.ndarray, nrm: np.ndarray, plink: np.ndarray) -> np.ndarray:
        """Points on the outer surface of their link's union of shapes.

        A point is kept when, nudged 0.1 mm along its normal, it is outside every
        other shape of the link: points on faces where two shapes touch (inside the
        union) are dropped, points on flush outer faces are kept.
        """
        keep = np.ones(len(pts), dtype=bool)
        if len(pts) == 0:
            return keep
        ta = self.tensor_args
        eye = torch.eye(4, dtype=ta.dtype, device=ta.device).expand(1, len(self.link_names), 4, 4)
        for li in np.unique(plink):
            idx = self.shapes.link_shapes[li]
            if idx.numel() < 2:
                continue
            sel = np.flatnonzero(plink == li)
            x = ta.tensor(pts[sel] + 1e-4 * nrm[sel])[None]
            d = self.shapes.shape_sdf(eye, x)[0][idx]  # (Gl, n)
            keep[sel] = (d.amin(0) > 0).cpu().numpy()
        return keep

    def _keypoint_pairs(self) -> torch.Tensor:
        """Keypoint pairs on links that may collide: not the same link or rigid body, not
        neighbours in the tree, not declared in ``self_collision.ignore_pairs``.

        Links without collision shapes (the pivot links of two-axis joints, tip
        frames) are looked through: two shaped links whose path in the tree passes
        only through shapeless links are neighbours, and so are links joined by a
        fixed joint to a neighbour.
        """
        n = self.keypoint_link.numel()
        if n == 0:
            return torch.zeros(0, 2, dtype=torch.long)
        links = self.keypoint_link.cpu().numpy()
        parent = {j.child: j.parent for j in self.tree.joints}
        fixed = {j.child for j in self.tree.joints if not j.movable}
        shaped = {name for name, l in self.tree.links.items() if l.collision}

        def shaped_parent(name: str) -> str | None:
            """The nearest ancestor that has collision shapes."""
            p = parent.get(name)
            while p is not None and p not in shaped:
                p = parent.get(p)
            return p

        skip = set()
        for a in self.link_names:
            p = shaped_parent(a)
            if p is None:
                continue
            skip.add(frozenset((a, p)))
            # a link rigidly attached to its parent moves with it: the parent's neighbour is its neighbour
            if a in fixed or p in fixed:
                gp = shaped_parent(p)
                if gp is not None:
                    skip.add(frozenset((a, gp)))
        # links of one rigid body (joined by fixed joints: collision helpers, pads) never collide
        for members in rigid_body_groups(self.tree).values():
            shaped_links = [n for n in members if n in shaped]
            skip.update(frozenset((a, b)) for k, a in enumerate(shaped_links) for b in shaped_links[k + 1:])
        for a, b in self.spec.ignore_pairs:
            skip.add(frozenset((a, b)))
        names = self.link_names
        L = len(names)
        allowed = np.ones((L, L), dtype=bool)
        np.fill_diagonal(allowed, False)
        for pair in skip:
            a, b = tuple(pair) if len(pair) == 2 else (next(iter(pair)),) * 2
            if a in self.link_index and b in self.link_index:
                allowed[self.link_index[a], self.link_index[b]] = allowed[self.link_index[b], self.link_index[a]] = False
        i, j = np.triu_indices(n, k=1)
        ok = allowed[links[i], links[j]]
        i, j = i[ok], j[ok]
        i, j = self._reachable_pairs(i, j)
        return torch.as_tensor(np.stack([i, j], 1), dtype=torch.long, device=self.tensor_args.device)

    def _reachable_pairs(self, i: np.ndarray, j: np.ndarray, n_configs: int = 512, margin: float = 0.003):
        """Keep keypoint pairs that come within ``margin`` of touching somewhere in the joint
        range (checked at seeded random configurations and both limits): a broad phase
        that drops pairs which can never collide, such as a palm sphere and a far fingertip.

        Keypoints against links first: a sphere about each link's keypoints bounds them all, so a
        keypoint that stays ``margin`` + 0.1 mm from a link's sphere at every configuration pairs with
        none of its keypoints (the 0.1 mm is far above float rounding); only the other pairs are
        measured, as before."""
        if len(i) == 0 or self.dof == 0:
            return i, j
        ta = self.tensor_args
        r = self.keypoint_radius
        with torch.no_grad():
            pose = HandPose(self.link_poses_local(self.range_configurations(n_configs)))
            segments = self._segments(self.keypoint_link)
            kp = self._apply(pose, self.keypoints_local, segments)  # (C, K, 3)
            far = self._far_from_links(pose, kp, segments, margin + 1e-4)  # (K, L)
            links = self.keypoint_link.cpu().numpy()
            near = ~(far[i, links[j]] | far[j, links[i]])
            i, j = i[near], j[near]
            ii = torch.as_tensor(i, device=ta.device)
            jj = torch.as_tensor(j, device=ta.device)
            closest = torch.full((len(ii),), float("inf"), dtype=ta.dtype, device=ta.device)
            for s in range(0, len(ii), 65536):
                a, b = ii[s:s + 65536], jj[s:s + 65536]
                d = (kp[:, a] - kp[:, b]).norm(dim=-1).amin(0) - r[a] - r[b]
                closest[s:s + 65536] = d
        keep = (closest < margin).cpu().numpy()
        return i[keep], j[keep]

    def range_configurations(self, n: int = 512) -> torch.Tensor:
        """(n + 2, D) joint configurations spanning the range: n seeded uniform draws, then the lower
        and the upper limits (the configurations the self-collision pairs are measured at)."""
        g = torch.Generator().manual_seed(0)
        u = torch.rand(n, self.dof, generator=g, dtype=torch.float64)
        u = torch.cat([u, torch.zeros(1, self.dof, dtype=torch.float64), torch.ones(1, self.dof, dtype=torch.float64)])
        lo = self.lower.detach().cpu().double()
        hi = self.upper.detach().cpu().double()
        return self.tensor_args.tensor(lo + (hi - lo) * u)

    def _far_from_links(self, pose: HandPose, kp: torch.Tensor, segments, gap: float) -> np.ndarray:
        """(K, L) keypoint x link: True where the keypoint stays more than ``gap`` from every keypoint of
        the link (surface to surface) at each of the C configurations of ``pose``, ``kp`` (C, K, 3) the
        keypoints there. A sphere about the link's keypoints bounds them: the keypoint's distance to its
        centre, less its radius (each keypoint's distance from the centre plus its own radius) and the
        keypoint's own radius."""
        local, r = self.keypoints_local, self.keypoint_radius
        centres, radii, held = [], [], []
        for link, a, b in segments:
            c = local[a:b].mean(0)
            centres.append(c)
            radii.append(((local[a:b] - c).norm(dim=-1) + r[a:b]).amax())
            held.append(link)
        world = self._apply(pose, torch.stack(centres), [(link, k, k + 1) for k, link in enumerate(held)])  # (C, S, 3)
        dist = torch.cdist(kp, world, compute_mode="donot_use_mm_for_euclid_dist").amin(0)  # (K, S)
        bound = (dist - torch.stack(radii)[None, :] - r[:, None]).cpu().numpy()
        far = np.zeros((kp.shape[1], len(self.link_names)), dtype=bool)
        far[:, np.asarray(held)] = bound > gap
        return far

    # ------------------------------------------------------------------ loading
    @classmethod
    def load(cls, name_or_path: str | Path, tensor_args: TensorArgs = CPU, seed: int = 0) -> "HandModel":
        """A built-in hand by name (``allegro``) or a spec file by path."""
        from .registry import resolve_spec_path

        return _cached_model(str(resolve_spec_path(name_or_path)), tensor_args, seed)

    # ------------------------------------------------------------------ joints
    @property
    def dof(self) -> int:
        return len(self.joint_names)

    def model_joint_values(self, q: torch.Tensor) -> torch.Tensor:
        """Actuated q (B, D) -> every model joint (B, J), couplings applied."""
        q = q.to(dtype=self.coupling_matrix.dtype, device=self.coupling_matrix.device)
        return q @ self.coupling_matrix.T + self.coupling_offset

    def clamp(self, q: torch.Tensor) -> torch.Tensor:
        return torch.maximum(torch.minimum(q, self.upper), self.lower)

    # ------------------------------------------------------------------ kinematics
    def link_poses_local(self, q: torch.Tensor) -> torch.Tensor:
        """Link frames relative to the wrist: q (B, D) -> (B, L, 4, 4)."""
        th = self.model_joint_values(q)
        T = self.chain.forward_kinematics_tensor(th)  # (frames, B, 4, 4)
        return T[self._frame_idx].transpose(0, 1)

    def forward(self, wrist_pos: torch.Tensor, wrist_rot: torch.Tensor, q: torch.Tensor) -> HandPose:
        """Link frames in the object frame.

        wrist_pos: (B, 3); wrist_rot: (B, 3, 3) rotation matrices; q: (B, D).
        """
        wrist = make_transform(wrist_rot, wrist_pos)  # (B, 4, 4)
        return HandPose(wrist[:, None] @ self.link_poses_local(q))

    @staticmethod
    def _segments(link: torch.Tensor) -> list[tuple[int, int, int]]:
        """(link, start, end) runs of a link-sorted index: points of one link are contiguous."""
        li = link.cpu().numpy()
        if li.size == 0:
            return []
        if np.any(np.diff(li) < 0):
            raise ValueError("points must be sorted by link")
        cuts = np.flatnonzero(np.diff(li)) + 1
        starts = np.concatenate([[0], cuts])
        ends = np.concatenate([cuts, [li.size]])
        return [(int(li[a]), int(a), int(b)) for a, b in zip(starts, ends)]

    def _layout(self, segments) -> tuple[torch.Tensor, torch.Tensor, int]:
        """The padded layout of link-sorted points, built once per segment table: the links
        that hold points (S,), each point's slot in an (S * Pmax) array (P,), and Pmax
        (a point's link among the S is its slot // Pmax)."""
        key = tuple(segments)
        lay = self._layouts.get(key)
        if lay is None:
            dev = self.tensor_args.device
            pmax = max(b - a for _, a, b in key)
            slot = torch.cat([s * pmax + torch.arange(b - a) for s, (_, a, b) in enumerate(key)])
            lay = (torch.tensor([li for li, _, _ in key], dtype=torch.long, device=dev), slot.to(dev), pmax)
            self._layouts[key] = lay
        return lay

    def _apply(self, pose: HandPose, local: torch.Tensor, segments, direction: bool = False) -> torch.Tensor:
        """Link-frame points (P, 3) -> (B, P, 3), a view of a point-major (P, B, 3) tensor.

        One batched product over the links that hold points (points padded to the longest
        link), not one product per link: a (n, 3) @ (B, 3, 3) product per link runs as B
        small matrix products each, and its many small operators cost more than the
        arithmetic. Point-major rows make later gathers of points (SRF's keypoint pairs)
        contiguous.
        """
        B = pose.batch
        if not segments:
            return pose.links.new_zeros(B, 0, 3)
        links, slot, pmax = self._layout(segments)
        S = links.numel()
        padded = local.new_zeros(S * pmax, 3).index_copy_(0, slot, local).view(S, pmax, 3)
        T = pose.links.index_select(1, links)  # (B, S, 4, 4)
        rot_t = T[..., :3, :3].permute(1, 3, 0, 2).reshape(S, 3, B * 3)  # [s, j, (b, i)] = R[b, s, i, j]
        x = torch.bmm(padded, rot_t).view(S * pmax, B, 3).index_select(0, slot)  # (P, B, 3)
        if not direction:
            x = x + T[..., :3, 3].transpose(0, 1).index_select(0, slot // pmax)
        return x.transpose(0, 1)

    def surface_points(self, pose: HandPose, points: SurfacePoints | None = None) -> tuple[torch.Tensor, torch.Tensor]:
        """Surface points (B, P, 3) and outward normals (B, P, 3) of ``points`` (default: all,
        labelled by ``surface_link`` and ``surface_part`` (P,))."""
        sp = points if points is not None else self.surface
        return (
            self._apply(pose, sp.local, sp.segments),
            self._apply(pose, sp.normals, sp.segments, direction=True),
        )

    def surface_positions(self, pose: HandPose, points: SurfacePoints | None = None) -> torch.Tensor:
        """Surface points (B, P, 3) only, for energies that need no normals."""
        sp = points if points is not None else self.surface
        return self._apply(pose, sp.local, sp.segments)

    def surface_subset(self, max_points: int | None) -> SurfacePoints:
        """At most ``max_points`` of the surface points, well spread: each link keeps its share
        (at least ``surface.min_points_per_link``), chosen by farthest-point sampling.

        The optimiser's physics losses evaluate the object SDF at every hand point each
        iteration; a sparser set makes that cheaper, the full set still checks the result.
        """
        from .geometry import farthest_point_indices

        P = self.surface.count
        if not max_points or max_points >= P:
            return self.surface
        if max_points in self._subsets:
            return self._subsets[max_points]
        keep = []
        local = self.surface_local.detach().cpu().double().numpy()
        for li, a, b in self._surface_segments:
            n = max(min(self.spec.min_points_per_link, b - a), int(round((b - a) * max_points / P)))
            keep.append(a + farthest_point_indices(local[a:b], n))
        idx = torch.as_tensor(np.concatenate(keep), device=self.surface_local.device)
        sub = SurfacePoints(self.surface_local[idx], self.surface_normals_local[idx], self.surface_link[idx],
                            self.surface_part[idx], tuple(self._segments(self.surface_link[idx])), index=idx)
        self._subsets[max_points] = sub
        return sub

    def keypoints(self, pose: HandPose) -> torch.Tensor:
        """Self-collision sphere centres (B, K, 3); radii in ``keypoint_radius`` (K,)."""
        return self._apply(pose, self.keypoints_local, self._keypoint_segments)

    def palm(self, pose: HandPose) -> tuple[torch.Tensor, torch.Tensor]:
        """Palm centre (B, 3) and approach direction (B, 3) in the object frame."""
        # the palm is given in the wrist frame, which is link 0 (the root)
        root = pose.links[:, 0]
        return (
            (root[:, :3, :3] @ self.palm_center[:, None]).squeeze(-1) + root[:, :3, 3],
            (root[:, :3, :3] @ self.palm_approach[:, None]).squeeze(-1),
        )

    # ------------------------------------------------------------------ distances
    def part_sdf(self, pose: HandPose, points: torch.Tensor, chunk: int = 0) -> torch.Tensor:
        """Signed distance from each robot part's surface: points (B, N, 3) or (N, 3) -> (B, N, Bp).

        ``chunk`` > 0 evaluates that many configurations at a time (less memory).
        """
        return self._chunked(self.shapes.part_sdf, pose, points, chunk)

    def link_sdf(self, pose: HandPose, points: torch.Tensor, chunk: int = 0) -> torch.Tensor:
        """(B, N, L) signed distance from each link (+inf where a link has no shape)."""
        return self._chunked(self.shapes.link_sdf, pose, points, chunk)

    def part_sdf_pairs(self, pose: HandPose, points: torch.Tensor, part_idx: torch.Tensor, table=None) -> torch.Tensor:
        """Signed distance from each point to one named part: points (Q, 3), part_idx (Q,) -> (B, Q).

        ``table`` (from ``self.shapes.pair_table(part_idx)``) can be computed once and reused.
        """
        return self.shapes.pair_sdf(pose.links, points, part_idx, table)

    def hand_sdf(self, pose: HandPose, points: torch.Tensor, chunk: int = 0) -> torch.Tensor:
        """(B, N) signed distance from the whole hand."""
        return self.part_sdf(pose, points, chunk).amin(-1)

    def hand_sdf_candidates(self, pose: HandPose, points: torch.Tensor, candidates: int) -> torch.Tensor:
        """(B, C) signed distance from the whole hand at each configuration's ``candidates``
        points (N, 3), or its own (B, N, 3), nearest to its shapes' bounding spheres; see
        :meth:`ShapeSet.hand_sdf_candidates`. For penetration sums over many points."""
        return self.shapes.hand_sdf_candidates(pose.links, points, candidates)

    @staticmethod
    def _chunked(fn, pose: HandPose, points: torch.Tensor, chunk: int) -> torch.Tensor:
        B = pose.batch
        if chunk <= 0 or chunk >= B:
            return fn(pose.links, points)
        outs = []
        for s in range(0, B, chunk):
            pts = points if points.dim() == 2 else points[s:s + chunk]
            outs.append(fn(pose.links[s:s + chunk], pts))
        return torch.cat(outs)

    # ------------------------------------------------------------------ description
    def describe(self) -> dict:
        """What ``cedex hands show`` prints."""
        lo, hi = (x.tolist() for x in self.limits_np)
        coupled = []
        A, b = self.coupling_np
        for r, n in enumerate(self.model_joint_names):
            if n in self.joint_names:
                continue
            c = int(np.flatnonzero(np.abs(A[r]) > 0)[0])
            coupled.append({"joint": n, "leader": self.joint_names[c], "multiplier": float(A[r, c]), "offset": float(b[r])})
        return {
            "name": self.name,
            "spec": str(self.spec.file),
            "model": self.spec.model_kind if self.spec.model_path is None else str(self.spec.model_path),
            "description": self.spec.description,
            "dof": self.dof,
            "joints": [
                {"name": n, "lower": lo[i], "upper": hi[i], "closing": int(self.closing_direction[i])}
                for i, n in enumerate(self.joint_names)
            ],
            "coupled_joints": coupled,
            "locked_joints": dict(self.spec.locked_joints),
            "wrist_link": self.spec.wrist_link,
            "links": self.link_names,
            "parts": [
                {"name": p.name, "links": list(p.links), "human": list(p.human)} for p in self.spec.parts
            ],
            "human_to_robot": self.spec.human_to_robot(),
            "surface_points": int(self.surface_local.shape[0]),
            "keypoints": int(self.keypoints_local.shape[0]),
            "controller": {"open": self.spec.controller_open, "close": self.spec.controller_close},
        }


def _exact_chain_constants(chain, tree: KinematicTree, joint_names: list[str], ta: TensorArgs) -> None:
    """Replace the chain's joint offsets and axes with the tree's float64 values.

    pytorch-kinematics parses URDF origins in float32; in float64 that would cap FK
    accuracy at ~1e-8 m. The offsets are the same transforms, only exact.
    """
    if not hasattr(chain, "_static_offsets") or not hasattr(chain, "frame_to_idx"):
        return
    by_child = tree.joint_by_child()
    offsets = chain._static_offsets.clone()
    for name, idx in chain.frame_to_idx.items():
        j = by_child.get(name)
        offsets[idx] = ta.tensor(j.origin if j is not None else np.eye(4))
    chain._static_offsets = offsets
    by_name = {j.name: j for j in tree.joints}
    axes = chain.axes.clone()
    for i, n in enumerate(joint_names):
        a = by_name[n].axis
        axes[i] = ta.tensor(a / np.linalg.norm(a))
    chain.axes = axes


@functools.lru_cache(maxsize=32)
def _cached_model(path: str, tensor_args: TensorArgs, seed: int) -> HandModel:
    return HandModel(HandSpec.from_yaml(path), tensor_args, seed)
