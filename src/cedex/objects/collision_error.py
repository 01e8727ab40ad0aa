"""How far the collision parts lie from the object's surface (two-sided, sampled).

The simulators collide the union of the convex parts, the optimiser the SDF of
the watertight substitute: where the two differ by a millimetre, a grasp that
touches in one does not touch in the other. Two directions are measured:

- ``surface_to_parts``: points sampled on the mesh, distance to the union of
  the parts (0 inside it): where the parts fall short of the surface (a hull
  whose vertices were thinned cuts across a sphere's curvature);
- ``parts_to_surface``: points sampled on the union's boundary (part surfaces
  not buried in another part), distance to the mesh surface: where the parts
  bulge beyond it (a hull bridging a concavity).

Their maximum is the sampled Hausdorff distance.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

from .collision import ConvexParts


@dataclass(frozen=True)
class SurfaceDeviation:
    """Sampled distances (m): N mesh samples and M union-boundary samples."""

    surface_to_parts: np.ndarray  # (N,)
    parts_to_surface: np.ndarray  # (M,)

    @property
    def all(self) -> np.ndarray:
        return np.concatenate([self.surface_to_parts, self.parts_to_surface])

    @property
    def max(self) -> float:
        return float(self.all.max())

    def quantile(self, q: float) -> float:
        return float(np.quantile(self.all, q))


def _plane_bound(parts: list[trimesh.Trimesh], x: np.ndarray) -> np.ndarray:
    """(P, N): max over each part's facet planes of n.x - d (<= 0 inside; a lower bound of the distance outside)."""
    out = np.empty((len(parts), len(x)))
    for k, p in enumerate(parts):
        n, o = np.asarray(p.face_normals), p.triangles[:, 0]
        ok = np.linalg.norm(n, axis=1) > 0.5  # degenerate faces have no plane
        n, o = n[ok], o[ok]
        d = np.einsum("fi,fi->f", n, o)
        out[k] = (x @ n.T - d).max(axis=1)
    return out


def distance_to_union(parts: list[trimesh.Trimesh], x: np.ndarray) -> np.ndarray:
    """(N,) distance of points x (N, 3) to the union of convex ``parts`` (0 inside any)."""
    bound = _plane_bound(parts, x)
    best = np.full(len(x), np.inf)
    best[(bound <= 0).any(axis=0)] = 0.0
    for k in np.argsort(bound.min(axis=1)):
        todo = np.flatnonzero(bound[k] < best)
        if len(todo):
            _, dist, _ = trimesh.proximity.closest_point(parts[k], x[todo])
            best[todo] = np.minimum(best[todo], dist)
    return best


def union_boundary_samples(parts: list[trimesh.Trimesh], n: int, rng: np.random.Generator,
                           step: float = 1e-5) -> np.ndarray:
    """About ``n`` points (M, 3) on part surfaces, area-weighted, keeping those on the union's boundary:
    a step of ``step`` (m) out of their own part must leave every other part too (a face two parts
    share, such as a cut between neighbours, is inside the union)."""
    areas = np.array([p.area for p in parts])
    counts = np.maximum(1, np.round(n * areas / areas.sum()).astype(int))
    pts, out, owner = [], [], []
    for k, (p, c) in enumerate(zip(parts, counts)):
        s, face = trimesh.sample.sample_surface(p, int(c), seed=int(rng.integers(2**31)))
        pts.append(s)
        out.append(s + step * p.face_normals[face])
        owner.append(np.full(len(s), k))
    pts, out, owner = np.vstack(pts), np.vstack(out), np.concatenate(owner)
    bound = _plane_bound(parts, out)
    bound[owner, np.arange(len(pts))] = np.inf  # the step leaves its own part by construction
    return pts[(bound > 0).all(axis=0)]


def surface_deviation(parts: ConvexParts, mesh: trimesh.Trimesh, n: int = 20000, seed: int = 0) -> SurfaceDeviation:
    """Two-sided sampled distances between the union of ``parts`` and ``mesh`` (the watertight substitute)."""
    rng = np.random.default_rng(seed)
    hulls = [parts.part(i) for i in range(parts.n_parts)]
    x, _ = trimesh.sample.sample_surface(mesh, n, seed=int(rng.integers(2**31)))
    x = np.vstack([x, mesh.vertices])
    d1 = distance_to_union(hulls, x)
    y = union_boundary_samples(hulls, n, rng)
    _, d2, _ = trimesh.proximity.closest_point(mesh, y)
    return SurfaceDeviation(d1, np.asarray(d2))
