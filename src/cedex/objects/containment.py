"""Which points lie inside a watertight mesh, the same answer on every run.

trimesh's ``mesh.contains`` casts a ray each way along one direction and counts the hits; where
the two parities disagree (a ray through an edge or a vertex counts a hit twice or not at all) it
casts again along a direction drawn from an *unseeded* generator, so such a point may come out
inside on one run and outside on the next (seen: one SDF cell of pb_random_010 flipped sign
between two ingests of the same mesh). Here the two parities are counted the same way, and where
they disagree the point's generalized winding number decides: exact, and computed in a fixed
order.
"""

from __future__ import annotations

import numpy as np
import trimesh

#: trimesh's own default ray direction (an arbitrary unit vector, fixed so results repeat)
RAY_DIRECTION = np.array([0.4395064455, 0.617598629942, 0.652231566745])


def winding_number(mesh: trimesh.Trimesh, points: np.ndarray, chunk: int = 1024,
                   max_pairs: int = 1 << 20) -> np.ndarray:
    """Generalized winding number of ``points: (P, 3)`` w.r.t. the closed ``mesh``: ``(P,)``, 1 inside
    and 0 outside (Van Oosterom and Strackee's solid angle of each triangle, summed over the faces).
    At most ``chunk`` points and ``max_pairs`` point-face pairs at a time (a (C, F, 3) array each),
    so a mesh of many faces does not take gigabytes; the sums do not depend on the chunking."""
    tri = np.asarray(mesh.triangles, np.float64)  # (F, 3, 3)
    points = np.asarray(points, np.float64).reshape(-1, 3)
    chunk = max(1, min(chunk, max_pairs // max(1, len(tri))))
    out = np.empty(len(points))
    for s in range(0, len(points), chunk):
        q = points[s:s + chunk, None, :]  # (C, 1, 3)
        a, b, c = tri[None, :, 0] - q, tri[None, :, 1] - q, tri[None, :, 2] - q  # (C, F, 3)
        la, lb, lc = (np.linalg.norm(x, axis=2) for x in (a, b, c))
        det = np.einsum("cfk,cfk->cf", a, np.cross(b, c))
        den = (la * lb * lc + np.einsum("cfk,cfk->cf", a, b) * lc + np.einsum("cfk,cfk->cf", b, c) * la
               + np.einsum("cfk,cfk->cf", c, a) * lb)
        out[s:s + chunk] = np.arctan2(det, den).sum(axis=1) / (2 * np.pi)
    return out


def contains(mesh: trimesh.Trimesh, points: np.ndarray) -> np.ndarray:
    """``(P,)`` bool: whether each of ``points: (P, 3)`` is inside the watertight ``mesh``.

    Ray parity forwards and backwards along :data:`RAY_DIRECTION` (mesh.ray, embree where
    installed); where they disagree and neither ray left into free space, the winding number.
    """
    points = np.asarray(points, np.float64).reshape(-1, 3)
    inside = np.zeros(len(points), bool)
    lo, hi = mesh.bounds
    box = np.all((points > lo) & (points < hi), axis=1)  # strictly, as trimesh: the box's own faces are outside
    if not box.any():
        return inside
    p = points[box]
    d = np.tile(RAY_DIRECTION, (len(p), 1))
    _, index_ray, _ = mesh.ray.intersects_location(np.vstack((p, p)), np.vstack((d, -d)), multiple_hits=True)
    hits = np.bincount(index_ray, minlength=2 * len(p)).reshape(2, -1)
    odd = hits % 2 == 1
    agree = odd[0] == odd[1]
    free = (hits == 0).any(axis=0)  # a ray that meets nothing left the mesh: outside
    result = np.where(agree, odd[0], False)
    broken = ~agree & ~free
    if broken.any():
        result[broken] = winding_number(mesh, p[broken]) > 0.5
    inside[box] = result
    return inside
