"""Geometry of a grasp at its pose, before any simulation: how deep the hand starts inside
the object, and which object points it touches.

Both use the same models as the optimiser (the hand's collision shapes and
surface points, the object's SDF grid), so a grasp the optimiser calls
penetration-free is penetration-free here.
"""

from __future__ import annotations

import numpy as np
import torch

from ..rotations import quat_wxyz_to_matrix


def _poses(model, wrist_pos: np.ndarray, wrist_quat_wxyz: np.ndarray, q: np.ndarray, s: int, e: int):
    ta = model.tensor_args
    pos = ta.tensor(np.asarray(wrist_pos[s:e], dtype=np.float64))
    rot = quat_wxyz_to_matrix(ta.tensor(np.asarray(wrist_quat_wxyz[s:e], dtype=np.float64)))
    return model.forward(pos, rot, ta.tensor(np.asarray(q[s:e], dtype=np.float64)))


@torch.no_grad()
def initial_penetration(model, sdf, wrist_pos: np.ndarray, wrist_quat_wxyz: np.ndarray, q: np.ndarray,
                        chunk: int = 64) -> np.ndarray:
    """Penetration depth (G,) in m: max over the hand's surface points of -SDF_object, at least 0.

    model: a :class:`~cedex.hands.model.HandModel`; sdf: the object's
    :class:`~cedex.objects.sdf.SDFGrid`; wrist_pos (G,3), wrist_quat_wxyz (G,4), q (G,D).
    """
    G = len(wrist_pos)
    out = np.zeros(G, dtype=np.float64)
    for s in range(0, G, chunk):
        e = min(G, s + chunk)
        pts, _ = model.surface_points(_poses(model, wrist_pos, wrist_quat_wxyz, q, s, e))  # (B, P, 3)
        d = sdf.query(pts)  # (B, P)
        out[s:e] = (-d).amax(-1).clamp_min(0).double().cpu().numpy()
    return out


def too_deep(penetration_m: np.ndarray, max_penetration: float | None) -> np.ndarray:
    """(G,) bool: grasps that start deeper in the object than ``max_penetration`` m (``sim.max_penetration``),
    which the physics test fails without simulating them; none where the limit is None."""
    pen = np.asarray(penetration_m)
    return pen > max_penetration if max_penetration is not None else np.zeros(pen.shape, dtype=bool)


@torch.no_grad()
def touched_points(model, points: np.ndarray, wrist_pos: np.ndarray, wrist_quat_wxyz: np.ndarray, q: np.ndarray,
                   distance: float, chunk: int = 16) -> np.ndarray:
    """Which object points each grasp touches: (G, N) bool, True where the hand's surface
    (its collision shapes' signed distance) is closer than ``distance`` m to the point.

    points (N,3) are the object file's surface points (object frame).
    """
    G, N = len(wrist_pos), len(points)
    out = np.zeros((G, N), dtype=bool)
    pts = model.tensor_args.tensor(np.asarray(points, dtype=np.float64))
    for s in range(0, G, chunk):
        e = min(G, s + chunk)
        d = model.hand_sdf(_poses(model, wrist_pos, wrist_quat_wxyz, q, s, e), pts)  # (B, N)
        out[s:e] = (d < distance).cpu().numpy()
    return out
