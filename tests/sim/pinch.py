"""Constructed two-finger pinches: FK finds a configuration whose two fingertip pads face
each other, and a box is built to fit exactly between them.

For a hand and two distal parts (thumb and index), random configurations of the
two fingers are kept when the closest pair of surface points of the two parts
faces each other (both outward normals along the line joining them, at a
distance inside the wanted range). Among those (the 400 of lowest cost), the one whose pads the grasp
controller moves most symmetrically toward each other, with the least sliding
across the pads, and that leaves the rest of the hand clear of the box (every
other part ``clearance`` away, by the exact part SDFs), becomes the grasp. The box's x axis is the pad-to-pad line and its x extent the pad
distance, so the pads touch the box faces at q and press them when the
controller closes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
import torch

from cedex.hands.model import HandModel
from cedex.rotations import matrix_to_quat_wxyz_np
from cedex.sim.protocol import controller_targets
from cedex.tensor_args import TensorArgs

F64 = TensorArgs(dtype=torch.float64)


@dataclass
class Pinch:
    q: np.ndarray  # (D,)
    wrist_pos: np.ndarray  # (3,) in the box frame
    wrist_quat_wxyz: np.ndarray  # (4,)
    extents: tuple[float, float, float]  # box size, m
    gap: float  # pad distance at q, m
    cost: float  # asymmetry + sliding of the pads when closing, m


def _frame_from_x(u: np.ndarray) -> np.ndarray:
    """A rotation whose first column is the unit vector u."""
    a = np.array([0.0, 0.0, 1.0]) if abs(u[2]) < 0.9 else np.array([0.0, 1.0, 0.0])
    y = np.cross(a, u)
    y /= np.linalg.norm(y)
    return np.stack([u, y, np.cross(u, y)], axis=1)


def box_sdf(points: torch.Tensor, half: torch.Tensor) -> torch.Tensor:
    q = points.abs() - half
    return q.clamp_min(0).norm(dim=-1) + q.amax(-1).clamp_max(0)


def box_surface(half: torch.Tensor, per_axis: int = 24) -> torch.Tensor:
    """Points on a grid over the six faces of the box of half extents ``half`` (3,): (6 per_axis^2, 3)."""
    t = torch.linspace(-1.0, 1.0, per_axis, dtype=torch.float64)
    u, v = torch.meshgrid(t, t, indexing="ij")
    u, v = u.reshape(-1), v.reshape(-1)
    faces = []
    for axis in range(3):
        a, b = [i for i in range(3) if i != axis]
        for sign in (-1.0, 1.0):
            f = torch.empty(u.numel(), 3, dtype=torch.float64)
            f[:, axis], f[:, a], f[:, b] = sign, u, v
            faces.append(f)
    return torch.cat(faces) * half


def find_pinch(hand: str, parts=("thumb_distal", "index_distal"), n: int = 3000, gap=(0.025, 0.045),
               side: float = 0.02, seed: int = 0, clearance: float = 0.002,
               accept: Callable[[Pinch], bool] | None = None, tries: int = 8) -> Pinch:
    """The best geometric pinch (see the module) that ``accept`` (when given) takes too, from the
    first of ``tries`` seeded searches (seed, seed + 1, ...) that has one."""
    for s in range(seed, seed + tries):
        try:
            return _search(hand, parts, n, gap, side, s, clearance, accept)
        except RuntimeError as e:
            last = e
    raise RuntimeError(f"{last} in {tries} searches of {n} configurations")


def _search(hand, parts, n, gap, side, seed, clearance, accept) -> Pinch:
    model = HandModel.load(hand, F64)
    pa, pb = (model.part_names.index(p) for p in parts)
    links = {model.link_index[l] for p in parts for l in model.spec.parts[model.part_names.index(p)].links}
    # joints that move the two parts: those whose child link is an ancestor of a part link
    tree = model.tree
    parent = {j.child: j for j in tree.joints}
    moving = set()
    for li in links:
        name = model.link_names[li]
        while name in parent:
            j = parent[name]
            if j.movable:
                moving.add(j.name)
            name = j.parent
    cols = [i for i, n_ in enumerate(model.joint_names) if n_ in moving]
    g = torch.Generator().manual_seed(seed)
    lo, hi = model.lower, model.upper
    mid = torch.where((lo <= 0) & (hi >= 0), torch.zeros_like(lo), lo)
    q = mid.expand(n, -1).clone()
    u = torch.rand(n, len(cols), generator=g, dtype=torch.float64)
    q[:, cols] = lo[cols] + (hi[cols] - lo[cols]) * u
    eye = torch.eye(3, dtype=torch.float64).expand(n, 3, 3)
    pose = model.forward(torch.zeros(n, 3, dtype=torch.float64), eye, q)
    pts, nrm = model.surface_points(pose)
    A, NA = pts[:, model.surface_part == pa], nrm[:, model.surface_part == pa]
    B, NB = pts[:, model.surface_part == pb], nrm[:, model.surface_part == pb]
    d = torch.cdist(A, B)  # (n, a, b)
    flat = d.reshape(n, -1).argmin(-1)
    ia, ib = flat // B.shape[1], flat % B.shape[1]
    r = torch.arange(n)
    a, b, na, nb = A[r, ia], B[r, ib], NA[r, ia], NB[r, ib]
    dist = (b - a).norm(dim=-1)
    u_ab = (b - a) / dist[:, None].clamp_min(1e-9)
    align = (na * u_ab).sum(-1) + (-(nb * u_ab)).sum(-1)  # 2 when both pads face each other
    ok = (dist > gap[0]) & (dist < gap[1]) & (align > 1.9)
    idx = ok.nonzero()[:, 0]
    if idx.numel() == 0:
        raise RuntimeError(f"no facing pads found for {hand}")
    # how the two pad points move when the controller closes: both should press toward
    # each other by similar amounts, with little sliding across the pads
    _, q_close = controller_targets(q[idx].numpy(), model.lower.numpy(), model.upper.numpy(),
                                    model.closing_direction.numpy(), model.spec.controller_open,
                                    model.spec.controller_close)
    pose_c = model.forward(torch.zeros(len(idx), 3, dtype=torch.float64), eye[: len(idx)], torch.as_tensor(q_close))
    pts_c, _ = model.surface_points(pose_c)
    r = torch.arange(len(idx))
    ac = pts_c[:, model.surface_part == pa][r, ia[idx]]
    bc = pts_c[:, model.surface_part == pb][r, ib[idx]]
    uu = u_ab[idx]
    ma, mb = ac - a[idx], bc - b[idx]
    sa, sb = (ma * uu).sum(-1), -(mb * uu).sum(-1)
    lateral = (ma - sa[:, None] * uu).norm(dim=-1) + (mb + sb[:, None] * uu).norm(dim=-1)
    cost = (sa - sb).abs() + lateral
    cost = torch.where((sa > 1e-3) & (sb > 1e-3), cost, torch.full_like(cost, float("inf")))
    for j in torch.argsort(cost)[:400].tolist():
        if not torch.isfinite(cost[j]):
            break
        k = int(idx[j])
        m = ((a[k] + b[k]) / 2).numpy()
        R = _frame_from_x(u_ab[k].numpy())  # box axes in the wrist frame
        # wrist pose in the box frame: inverse of (R, m)
        Rw = R.T
        pw = -R.T @ m
        half = torch.tensor([dist[k] / 2, side / 2, side / 2], dtype=torch.float64)
        pose_k = model.forward(torch.as_tensor(pw)[None], torch.as_tensor(Rw)[None], q[k:k + 1])
        sp, _ = model.surface_points(pose_k)
        pen = float((-box_sdf(sp[0], half)).clamp_min(0).max())
        # with the exact collision shapes (not the sampled points): the two pads touch the box
        # (within 2 mm, either way) and every other part stays `clearance` away from it, so the
        # pinch does not depend on where the hand's surface points happen to be sampled
        part_gap = model.part_sdf(pose_k, box_surface(half, 48)[None])[0].amin(0)  # (Bp,)
        pads_touch = bool((part_gap[[pa, pb]].abs() < 2e-3).all())
        others = [i for i in range(len(model.part_names)) if i not in (pa, pb)]
        clear = bool((part_gap[others] > clearance).all())
        if pen < 5e-4 and pads_touch and clear:
            pinch = Pinch(q[k].numpy(), pw, matrix_to_quat_wxyz_np(Rw), (float(dist[k]), side, side),
                          float(dist[k]), float(cost[j]))
            if accept is None or accept(pinch):
                return pinch
    raise RuntimeError(f"no pinch found for {hand}")
