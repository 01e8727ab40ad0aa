"""Convex parts within a distance of the surface: the solid cut by planes until every hull fits.

CoACD bounds a part's concavity as a fraction of the bounding box (8 %: a hull
may bridge a torus's hole by several millimetres). Here the watertight solid
is cut exactly (manifold3d) by axis-aligned planes through the middle of a
piece's longest extent, worst piece first, until every piece's convex hull
reaches at most ``tolerance`` beyond the solid (the exact distance outside the
mesh over samples of the hull's surface) or ``max_parts`` pieces exist. The
pieces tile the solid, so the union of the hulls contains it: the hulls keep
all their vertices (thinning them would open cracks between neighbours).
Opt-in (``CollisionSettings(method="split")``): a torus takes about 140 parts
for 0.3 mm, and the cost grows with them in the simulators.
"""

from __future__ import annotations

import heapq
import logging

import numpy as np
import trimesh

log = logging.getLogger(__name__)


def hull_bulge(hull: trimesh.Trimesh, mesh: trimesh.Trimesh, spacing: float = 5e-4, max_samples: int = 3000) -> float:
    """How far (m) ``hull`` reaches outside the closed ``mesh``: the largest exact outside distance over
    about one sample per ``spacing``^2 of its surface, its face centres and its vertices (0 when inside)."""
    n = int(np.clip(hull.area / spacing**2, 64, max_samples))
    pts, _ = trimesh.sample.sample_surface(hull, n, seed=0)
    pts = np.vstack([pts, hull.triangles_center])
    return max(0.0, float(-trimesh.proximity.signed_distance(mesh, pts).min()))


def _solid(mesh: trimesh.Trimesh):
    import manifold3d as mf

    return mf.Manifold(mf.Mesh(vert_properties=np.asarray(mesh.vertices, np.float32),
                               tri_verts=np.asarray(mesh.faces, np.uint32)))


def _vertices(piece) -> np.ndarray:
    return np.asarray(piece.to_mesh().vert_properties, dtype=np.float64)[:, :3]


def plane_split_decomposition(mesh: trimesh.Trimesh, tolerance: float, max_parts: int = 256) -> list[trimesh.Trimesh]:
    """Convex hulls of pieces of watertight ``mesh`` each reaching at most ``tolerance`` (m) beyond it,
    at most ``max_parts`` of them (a warning when that stops the cutting short). Deterministic.
    Pieces are cut to 0.9 x ``tolerance``: the sampled bulge misses a little of the true maximum."""
    target = 0.9 * tolerance
    heap: list[tuple[float, int, object, np.ndarray]] = []
    order = 0

    def push(piece) -> None:
        nonlocal order
        v = _vertices(piece)
        if len(v) < 4 or np.linalg.matrix_rank(v - v.mean(0), tol=1e-9) < 3:
            return  # a flat sliver of a cut along a face: nothing to collide
        hull = trimesh.convex.convex_hull(v)
        if len(hull.faces) == 0 or not hull.area > 0:
            return  # qhull found no volume either
        heapq.heappush(heap, (-hull_bulge(hull, mesh), order, piece, v))
        order += 1

    for piece in _solid(mesh).decompose():
        push(piece)
    while heap and -heap[0][0] > target and len(heap) < max_parts:
        _, _, piece, v = heapq.heappop(heap)
        lo, hi = v.min(0), v.max(0)
        axis = int(np.argmax(hi - lo))
        normal = [0.0, 0.0, 0.0]
        normal[axis] = 1.0
        for half in piece.split_by_plane(normal, float(0.5 * (lo[axis] + hi[axis]))):
            for sub in half.decompose():
                push(sub)
    if not heap:
        raise RuntimeError("the solid has no volume to cut")
    if -heap[0][0] > target:
        log.warning("plane-split parts: %d parts, the worst still %.2f mm beyond the surface (tolerance %.2f mm)",
                    len(heap), -heap[0][0] * 1e3, tolerance * 1e3)
    return [trimesh.convex.convex_hull(v) for _, _, _, v in sorted(heap, key=lambda h: h[1])]
