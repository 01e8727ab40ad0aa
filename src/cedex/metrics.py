"""Grasp metrics: success rate, diversity, penetration distribution, surface coverage.

Definitions (docs/design.md "Diversity"; the choices the text leaves open are fixed here):

- **Success rate**: successful grasps / all grasps (a fraction in [0, 1]); None for no grasps.
- **Diversity**: the standard deviation, across the successful grasps of one hand,
  of each dimension of the grasp vector [wrist x, y, z (m), wrist Euler X, Y, Z
  (rad, :func:`cedex.rotations.matrix_to_euler_xyz`, the URDF rpy convention),
  joints (rad or m)] in the object frame, averaged over the dimensions (radians and
  metres mixed, as the papers do). *Joint diversity* is the same over the joint
  dimensions only. The std is the **sample** standard deviation (``ddof=1``, the
  default of ``torch.std``, which the reference evaluation code uses on its grasp
  tensors); it needs at least two grasps, else None. Grasps of **different objects
  pool**: all successful grasps of the hand, each in its own object's frame, form
  one set (the "across the successful grasps of one hand" of the text);
  :func:`mean_object_diversity` (the per-object value averaged over objects) is
  reported beside it, since pooling also counts how objects differ.
- **Penetration**: the initial penetration depth of each grasp (m; max over the
  hand's surface points of minus the object SDF, at least 0), summarised by
  mean / quantiles / max and a histogram on fixed edges (:data:`PENETRATION_EDGES_M`).
- **Surface coverage** of one object: the fraction of its N surface points
  touched by at least one successful grasp, where a grasp touches a point when
  the hand's collision surface is within ``contact_distance`` (the filter stage's
  setting, 5 mm by default) of it at the grasp pose. A hand's coverage is the mean
  over its objects.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import torch

from .rotations import matrix_to_euler_xyz, quat_wxyz_to_matrix

POSE_DIMENSIONS = ("wrist_x", "wrist_y", "wrist_z", "euler_x", "euler_y", "euler_z")
#: histogram edges of penetration depth: 0 to 10 mm in 0.5 mm bins, then one overflow bin
PENETRATION_EDGES_M = tuple(float(x) for x in np.round(np.arange(0, 0.0105, 0.0005), 6)) + (float("inf"),)


def success_rate(success) -> float | None:
    """Fraction of True in ``success`` (G,); None when G = 0."""
    s = np.asarray(success, dtype=bool)
    return float(s.mean()) if s.size else None


def grasp_vectors(wrist_pos, wrist_quat_wxyz, q) -> np.ndarray:
    """(G, 6 + D): [wrist xyz, wrist Euler XYZ, q] of each grasp, float64."""
    pos = np.asarray(wrist_pos, dtype=np.float64).reshape(-1, 3)
    quat = torch.as_tensor(np.asarray(wrist_quat_wxyz, dtype=np.float64).reshape(-1, 4))
    euler = matrix_to_euler_xyz(quat_wxyz_to_matrix(quat)).numpy()
    qq = np.asarray(q, dtype=np.float64)
    qq = qq.reshape(len(pos), qq.shape[-1] if qq.ndim == 2 else -1)  # (0, D) stays (0, D): an object without grasps
    return np.concatenate([pos, euler, qq], axis=1)


@dataclass(frozen=True)
class Diversity:
    """Diversity of one set of grasps."""

    all: float | None  # mean std over [xyz, Euler, joints]
    joints: float | None  # mean std over the joints
    n: int  # grasps in the set
    ddof: int
    per_dimension: dict[str, float] | None  # std of each dimension

    def to_dict(self) -> dict:
        return asdict(self)


def diversity_of_vectors(vectors: np.ndarray, joint_names=None, ddof: int = 1) -> Diversity:
    """Diversity of grasp vectors (G, 6 + D) from :func:`grasp_vectors`."""
    v = np.asarray(vectors, dtype=np.float64)
    n = int(v.shape[0])
    D = v.shape[1] - 6
    names = list(POSE_DIMENSIONS) + (list(joint_names) if joint_names is not None else [f"q{i}" for i in range(D)])
    if n <= ddof or n < 2:
        return Diversity(None, None, n, ddof, None)
    std = v.std(axis=0, ddof=ddof)
    return Diversity(
        all=float(std.mean()),
        joints=float(std[6:].mean()) if D > 0 else None,
        n=n,
        ddof=ddof,
        per_dimension={k: float(s) for k, s in zip(names, std)},
    )


def diversity(wrist_pos, wrist_quat_wxyz, q, success=None, joint_names=None, ddof: int = 1) -> Diversity:
    """Diversity of the grasps where ``success`` (G,) is True (all grasps when None)."""
    v = grasp_vectors(wrist_pos, wrist_quat_wxyz, q)
    if success is not None:
        v = v[np.asarray(success, dtype=bool)]
    return diversity_of_vectors(v, joint_names, ddof)


def pooled_diversity(sets, joint_names=None, ddof: int = 1) -> Diversity:
    """Diversity of the union of several sets (one per object): ``sets`` yields
    (wrist_pos, wrist_quat_wxyz, q, success) tuples of one hand."""
    vs = []
    for pos, quat, q, ok in sets:
        v = grasp_vectors(pos, quat, q)
        vs.append(v[np.asarray(ok, dtype=bool)] if ok is not None else v)
    if not vs:
        return Diversity(None, None, 0, ddof, None)
    return diversity_of_vectors(np.concatenate(vs), joint_names, ddof)


def mean_object_diversity(per_object: list[Diversity]) -> dict[str, float | None]:
    """Per-object diversity averaged over the objects where it is defined."""
    out = {}
    for key in ("all", "joints"):
        vals = [getattr(d, key) for d in per_object if getattr(d, key) is not None]
        out[key] = float(np.mean(vals)) if vals else None
    out["objects"] = sum(1 for d in per_object if d.all is not None)
    return out


def penetration_summary(penetration_m, edges=PENETRATION_EDGES_M) -> dict:
    """Mean, median, p90, p99, max (m) and a histogram on ``edges`` (m; the last bin is open)."""
    x = np.asarray(penetration_m, dtype=np.float64)
    x = x[np.isfinite(x)]
    e = np.asarray(edges, dtype=np.float64)
    # bin i holds edges[i] <= x < edges[i+1]; the last edge may be inf (an open overflow bin)
    idx = np.clip(np.searchsorted(e, x, side="right") - 1, 0, len(e) - 2)
    counts = np.bincount(idx, minlength=len(e) - 1)
    if x.size == 0:
        stats = {"n": 0, "mean": None, "median": None, "p90": None, "p99": None, "max": None}
    else:
        stats = {
            "n": int(x.size),
            "mean": float(x.mean()),
            "median": float(np.median(x)),
            "p90": float(np.quantile(x, 0.9)),
            "p99": float(np.quantile(x, 0.99)),
            "max": float(x.max()),
        }
    stats["fraction_over_1mm"] = float((x > 0.001).mean()) if x.size else None
    stats["histogram"] = {"edges_m": [e if np.isfinite(e) else None for e in edges], "counts": [int(c) for c in counts]}
    return stats


def coverage(touched, success) -> float | None:
    """Fraction of an object's N points touched by at least one successful grasp: touched (G, N) bool, success (G,)."""
    t = np.asarray(touched, dtype=bool)
    if t.ndim != 2 or t.shape[1] == 0:
        return None
    ok = np.asarray(success, dtype=bool)
    if t.shape[0] == 0 or not ok.any():
        return 0.0
    return float(t[ok].any(axis=0).mean())
