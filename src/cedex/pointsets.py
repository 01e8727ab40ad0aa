"""Point-set utilities shared by hands and objects: farthest-point sampling, capped hulls."""

from __future__ import annotations

import numpy as np
import trimesh


def farthest_point_sampling(points: np.ndarray, n: int, start: int | None = None) -> np.ndarray:
    """Indices (n,) of ``points`` (M,3) chosen greedily farthest from those chosen so far.

    ``start`` defaults to the point farthest from the centroid (deterministic, no RNG).
    """
    m = len(points)
    if n >= m:
        return np.arange(m)
    pts = np.asarray(points, dtype=np.float64)
    if start is None:
        start = int(np.argmax(((pts - pts.mean(0)) ** 2).sum(1)))
    # coordinates as separate contiguous arrays and preallocated buffers: ~10x faster
    # than ((pts - p) ** 2).sum(1) (and than torch on a 2-core CPU) for M ~ 3e4
    x, y, z = (np.ascontiguousarray(pts[:, i]) for i in range(3))
    d = np.full(m, np.inf)
    tmp = np.empty(m)
    t2 = np.empty(m)
    idx = np.empty(n, dtype=np.int64)
    j = int(start)
    for i in range(n):
        idx[i] = j
        np.subtract(x, x[j], out=tmp)
        np.multiply(tmp, tmp, out=tmp)
        np.subtract(y, y[j], out=t2)
        np.multiply(t2, t2, out=t2)
        tmp += t2
        np.subtract(z, z[j], out=t2)
        np.multiply(t2, t2, out=t2)
        tmp += t2
        np.minimum(d, tmp, out=d)
        j = int(np.argmax(d))
    return idx


def capped_convex_hull(points: np.ndarray, max_vertices: int) -> trimesh.Trimesh:
    """The convex hull of ``points`` (M, 3), with at most ``max_vertices`` vertices.

    A fine mesh's hull can have hundreds of vertices; a simulator's contact search
    and an SDF precomputation cost grow with them. The hull of the farthest-point
    subset of the hull's vertices differs from the full hull by a small fraction of
    the vertex spacing.
    """
    hull = trimesh.convex.convex_hull(np.asarray(points, dtype=np.float64))
    if len(hull.vertices) > max_vertices:
        v = np.asarray(hull.vertices)
        hull = trimesh.convex.convex_hull(v[farthest_point_sampling(v, max_vertices, start=0)])
    return hull


def fitted_convex_hull(points: np.ndarray, tolerance: float, min_vertices: int = 64) -> trimesh.Trimesh:
    """The convex hull of ``points`` (M, 3) on the fewest farthest-point hull vertices (at least
    ``min_vertices``) whose hull lies within ``tolerance`` (m) of the full hull.

    A 64-vertex cap makes a 4 cm sphere's hull 2.7 mm smaller than the sphere; a
    tolerance bounds that instead. The full hull's farthest point from a hull of
    a subset of its vertices is one of its vertices, so checking those bounds the
    deviation exactly. The count grows by half each try.
    """
    full = trimesh.convex.convex_hull(np.asarray(points, dtype=np.float64))
    v = np.asarray(full.vertices)
    m = len(v)
    if m <= min_vertices:
        return full
    order = farthest_point_sampling(v, m - 1, start=0)
    order = np.concatenate([order, np.setdiff1d(np.arange(m), order)])
    n = min_vertices
    while n < m:
        sub = trimesh.convex.convex_hull(v[order[:n]])
        _, dist, _ = trimesh.proximity.closest_point(sub, v)
        if float(np.max(dist)) <= tolerance:
            return sub
        n = min(m, int(n * 1.5) + 1)
    return full
