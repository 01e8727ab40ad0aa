"""Collision model: convex parts of the watertight substitute, and loading it into pybullet.

Simulators collide convex shapes quickly and robustly; a concave object becomes
a compound of convex hulls (CoACD). A mesh that is already (nearly) convex
keeps its single hull; when CoACD fails the whole convex hull stands in.
"""

from __future__ import annotations

import logging
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np
import trimesh

from ..pointsets import fitted_convex_hull

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class CollisionSettings:
    threshold: float = 0.08  # CoACD concavity threshold (fraction of the bbox diagonal)
    max_convex_hull: int = 8
    mcts_iterations: int = 20
    mcts_nodes: int = 8
    mcts_max_depth: int = 2
    resolution: int = 400
    max_ch_vertex: int = 64  # CoACD's cap; hulls made here keep at least this many vertices
    surface_tolerance: float = 3e-4  # m: hulls made here keep as many more vertices as it takes to stay this close
    max_input_faces: int = 1000  # the substitute is simplified to about this many faces first
    convex_tolerance: float = 0.01  # volume within 1 % of its hull -> the hull alone
    timeout: float = 10.0  # s; CoACD runs in a child process, past this the voxel decomposition stands in
    # auto: CoACD for closed sources, the voxel decomposition for grid_shell substitutes
    # (thin walls: CoACD needs 5-90 s there and would mostly hit the timeout)
    # split: planes cut the solid until every hull is within surface_tolerance (objects.plane_split; many parts)
    # voxel_fit: the voxel decomposition split by how far its hulls reach outside the solid (voxel_fit_tolerance),
    # each piece's disconnected parts apart: thin walls' parts no longer bridge their hollows (more parts)
    method: str = "auto"  # auto | coacd | voxel | voxel_fit | split | hull
    split_max_parts: int = 256
    voxel_max_parts: int = 32
    voxel_concavity: float = 0.1  # split a part while hull volume exceeds its solid volume by this fraction
    voxel_fit_max_parts: int = 128
    voxel_fit_tolerance: float = 1e-3  # m: split a part while its hull reaches more than this outside the solid
    voxel_fit_resolution: int | None = 128  # its own SDF grid of the substitute (None: the ingest's): at 64 thin walls
    # and blades miss voxels, and the parts miss the surface there


@dataclass(frozen=True)
class ConvexParts:
    vertices: np.ndarray  # (V,3) all parts concatenated
    faces: np.ndarray  # (F,3) GLOBAL indices into vertices
    part_vertex_offsets: np.ndarray  # (P+1,)
    part_face_offsets: np.ndarray  # (P+1,)
    method: str  # coacd | voxel | voxel_fit | split | convex_hull | single_hull

    @property
    def n_parts(self) -> int:
        return len(self.part_vertex_offsets) - 1

    def part(self, i: int) -> trimesh.Trimesh:
        v0, v1 = self.part_vertex_offsets[i], self.part_vertex_offsets[i + 1]
        f0, f1 = self.part_face_offsets[i], self.part_face_offsets[i + 1]
        return trimesh.Trimesh(self.vertices[v0:v1], self.faces[f0:f1] - v0, process=False)

    @classmethod
    def from_meshes(cls, parts: Sequence[trimesh.Trimesh], method: str) -> "ConvexParts":
        vs, fs, vo, fo = [], [], [0], [0]
        for p in parts:
            vs.append(np.asarray(p.vertices, dtype=np.float64))
            fs.append(np.asarray(p.faces, dtype=np.int64) + vo[-1])
            vo.append(vo[-1] + len(p.vertices))
            fo.append(fo[-1] + len(p.faces))
        return cls(np.concatenate(vs), np.concatenate(fs), np.array(vo, np.int64), np.array(fo, np.int64), method)


def _hull(mesh_or_points) -> trimesh.Trimesh:
    pts = mesh_or_points.vertices if isinstance(mesh_or_points, trimesh.Trimesh) else mesh_or_points
    return trimesh.convex.convex_hull(np.asarray(pts, dtype=np.float64))


def simplify_for_decomposition(mesh: trimesh.Trimesh, max_faces: int) -> trimesh.Trimesh:
    """Fewer faces make CoACD many times faster; manifold3d keeps the mesh closed."""
    if len(mesh.faces) <= max_faces:
        return mesh
    import manifold3d as mf

    from .watertight import _from_manifold

    m = mf.Manifold(mf.Mesh(vert_properties=np.asarray(mesh.vertices, np.float32),
                            tri_verts=np.asarray(mesh.faces, np.uint32)))
    if m.status() != mf.Error.NoError:
        return mesh
    tol = 2e-4 * float(np.linalg.norm(mesh.extents))
    for _ in range(12):
        if m.num_tri() <= max_faces:
            break
        m = m.simplify(tol)
        tol *= 1.6
    out = _from_manifold(m)
    return out if out is not None and out.volume > 0 else mesh


def convex_decomposition(
    mesh: trimesh.Trimesh,
    settings: CollisionSettings = CollisionSettings(),
    seed: int = 0,
    sdf=None,
    thin: bool = False,
) -> ConvexParts:
    """Convex parts of watertight ``mesh`` (object frame, metres).

    ``sdf`` (an :class:`~cedex.objects.sdf.SDFArrays` of the same mesh) feeds the
    voxel decomposition, used for ``method="voxel"``, for ``method="auto"`` when
    ``thin`` (a grid_shell substitute), and when CoACD fails or runs past
    ``settings.timeout`` (a warning is logged: that result depends on machine speed).
    """
    method = settings.method
    if method == "auto":
        method = "voxel" if thin else "coacd"
    hull = fitted_convex_hull(mesh.vertices, settings.surface_tolerance, settings.max_ch_vertex)
    if method == "hull":
        return ConvexParts.from_meshes([hull], "convex_hull")
    if mesh.volume >= (1 - settings.convex_tolerance) * _hull(mesh).volume:
        return ConvexParts.from_meshes([hull], "single_hull")
    if method == "split":
        from .plane_split import plane_split_decomposition

        return ConvexParts.from_meshes(
            plane_split_decomposition(mesh, settings.surface_tolerance, settings.split_max_parts), "split")
    if method == "coacd":
        try:
            parts = _run_coacd(mesh, settings, seed)
            return ConvexParts.from_meshes(parts, "coacd")
        except Exception as e:
            log.warning("CoACD gave no decomposition (%s); using the voxel decomposition", e)
    elif method not in ("voxel", "voxel_fit"):
        raise ValueError(f"collision method: expected auto, coacd, voxel, voxel_fit, split or hull, got {settings.method!r}")
    try:
        if method == "voxel_fit":
            if settings.voxel_fit_resolution is not None:
                from .sdf import compute_sdf

                sdf = compute_sdf(mesh, resolution=settings.voxel_fit_resolution)
            parts = voxel_decomposition(mesh, sdf, settings.voxel_fit_max_parts, tolerance=settings.voxel_fit_tolerance)
        else:
            parts = voxel_decomposition(mesh, sdf, settings.voxel_max_parts, settings.voxel_concavity)
            method = "voxel"
        parts = [fitted_convex_hull(p.vertices, settings.surface_tolerance, settings.max_ch_vertex) for p in parts]
        if method == "voxel_fit":  # a thin piece's fitted hull can come out flat: no solid to collide with
            parts = [p for p in parts if len(p.faces) >= 4 and p.volume > 0]
        return ConvexParts.from_meshes(parts, method)
    except Exception as e:  # pragma: no cover - qhull on degenerate input
        log.warning("voxel decomposition failed (%s); using the convex hull", e)
        return ConvexParts.from_meshes([hull], "convex_hull")


_COACD_CHILD = r"""
import sys, numpy as np, coacd
coacd.set_log_level("error")
a = np.load(sys.argv[1])
kw = {k: a[k].item() for k in a.files if k not in ("v", "f")}
parts = coacd.run_coacd(coacd.Mesh(a["v"], a["f"]), **kw)
out = {}
for i, (v, f) in enumerate(parts):
    out[f"v{i}"] = np.asarray(v, np.float64)
np.savez(sys.argv[2], n=len(parts), **out)
"""


def _run_coacd(mesh: trimesh.Trimesh, settings: CollisionSettings, seed: int) -> list[trimesh.Trimesh]:
    """CoACD in a child process, so a decomposition that runs long can be stopped."""
    import subprocess
    import sys

    simple = simplify_for_decomposition(mesh, settings.max_input_faces)
    with tempfile.TemporaryDirectory(prefix="cedex-coacd-") as tmp:
        inp, out = Path(tmp) / "in.npz", Path(tmp) / "out.npz"
        np.savez(
            inp,
            v=np.asarray(simple.vertices, np.float64),
            f=np.asarray(simple.faces, np.int32),
            threshold=settings.threshold,
            max_convex_hull=settings.max_convex_hull,
            preprocess_mode="off",  # the substitute is already manifold
            resolution=settings.resolution,
            mcts_nodes=settings.mcts_nodes,
            mcts_iterations=settings.mcts_iterations,
            mcts_max_depth=settings.mcts_max_depth,
            decimate=True,
            max_ch_vertex=settings.max_ch_vertex,
            seed=int(seed) % (2**31),
        )
        try:
            subprocess.run([sys.executable, "-c", _COACD_CHILD, str(inp), str(out)], check=True,
                           timeout=settings.timeout, capture_output=True)
        except subprocess.TimeoutExpired:
            raise RuntimeError(f"CoACD ran past {settings.timeout:g} s") from None
        except subprocess.CalledProcessError as e:
            raise RuntimeError(f"CoACD failed: {e.stderr.decode(errors='replace')[-300:]}") from None
        res = np.load(out)
        raw = [res[f"v{i}"] for i in range(int(res["n"]))]
    parts = []
    for v in raw:
        if len(v) >= 4 and np.linalg.matrix_rank(v - v.mean(0), tol=1e-9) == 3:
            parts.append(_hull(v))
    if not parts:
        raise RuntimeError("CoACD returned no usable parts")
    # a stable order that does not depend on CoACD's internal ordering
    parts.sort(key=lambda p: tuple(np.round(p.bounds[0], 9)) + tuple(np.round(p.bounds[1], 9)))
    return parts


def voxel_decomposition(mesh: trimesh.Trimesh, sdf=None, max_parts: int = 32, concavity: float = 0.1,
                        resolution: int = 48, tolerance: float | None = None) -> list[trimesh.Trimesh]:
    """Approximate convex decomposition by recursive bisection of the solid's voxels.

    Fast and deterministic. Solid voxel centres near the surface are projected onto it
    (p - sdf * grad), so hulls hug the real surface. Disconnected pieces start as separate
    parts. While fewer than ``max_parts`` parts exist, the worst part is split along one of
    9 axis-aligned planes (3 axes x 3 quantiles):

    - ``tolerance`` None: while its hull exceeds its solid volume by more than ``concavity``,
      along the plane that minimises the children's excess hull volume;
    - ``tolerance`` (m): while its hull reaches more than ``tolerance`` outside the solid
      (:func:`hull_bulge_on_grid`; a slab through a thin wall bridges the hollow behind it),
      each child's disconnected pieces (a one-voxel gap joins) becoming parts of their own
      (pieces under 4 voxels are dropped), along the plane that leaves the smallest largest
      bulge, then the smallest excess volume. The last split may pass ``max_parts``.
    """
    from scipy import ndimage

    if sdf is None:
        from .sdf import compute_sdf

        sdf = compute_sdf(mesh, resolution=resolution)
    vals, h = sdf.values.astype(np.float64), sdf.spacing
    inside = vals < 0
    grad = np.stack(np.gradient(vals, h), -1)
    gn = np.linalg.norm(grad, axis=-1, keepdims=True)
    grad = grad / np.where(gn > 1e-12, gn, 1.0)
    ijk = np.argwhere(inside)
    pos = sdf.origin + h * ijk
    v = vals[inside]
    near = v > -1.5 * h
    pos[near] = pos[near] - v[near, None] * grad[inside][near]
    # outward surface points of boundary voxels too (a voxel centre is up to h/2 inside)
    cell_vol = h**3
    labels, n = ndimage.label(inside)
    lab = labels[inside]

    from scipy.spatial import ConvexHull, QhullError

    def hull_vol(idx):
        if len(idx) < 4:
            return 0.0, None
        try:
            hh = ConvexHull(pos[idx])
            return float(hh.volume), hh
        except (QhullError, ValueError):
            return 0.0, None

    def excess(idx):
        hv, hh = hull_vol(idx)
        return max(hv - len(idx) * cell_vol, 0.0), hv, hh

    def connected(idx):
        """The voxel sets of ``idx``'s connected pieces (26-neighbours: a wall one voxel thick stays one)."""
        sub = ijk[idx]
        lo = sub.min(0) - 1
        mask = np.zeros(tuple(sub.max(0) - lo + 2), bool)
        at = tuple((sub - lo).T)
        mask[at] = True
        mask = ndimage.binary_dilation(mask, structure=np.ones((3, 3, 3), bool))  # a gap of one voxel does not part them
        lab_sub, k = ndimage.label(mask, structure=np.ones((3, 3, 3), bool))
        if k == 1:
            return [idx]
        which = lab_sub[at]
        return [idx[which == j] for j in range(1, k + 1)]

    def score(part) -> float:
        idx, ex, _, hh = part
        if tolerance is not None:
            return 0.0 if hh is None else hull_bulge_on_grid(hh.points[hh.simplices], sdf) / tolerance
        return ex / max(len(idx) * cell_vol, 1e-18) if len(idx) * cell_vol > 1e-3 * total else 0.0

    parts = []
    for k in range(1, n + 1):
        idx = np.flatnonzero(lab == k)
        if len(idx) >= 4:
            parts.append([idx, *excess(idx)])
    total = sum(len(p[0]) for p in parts) * cell_vol
    limit = 1.0 if tolerance is not None else concavity
    scores = [score(p) for p in parts]
    while len(parts) < max_parts:
        w = int(np.argmax(scores))
        if scores[w] <= limit:
            break
        idx = parts[w][0]
        best = None
        for axis in range(3):
            c = pos[idx, axis]
            for q in (0.25, 0.5, 0.75):
                cut = np.quantile(c, q)
                a, b = idx[c <= cut], idx[c > cut]
                if len(a) < 4 or len(b) < 4:
                    continue
                if tolerance is None:
                    children = [[a, *excess(a)], [b, *excess(b)]]
                    s, child_scores = (0.0, children[0][1] + children[1][1]), None
                else:  # each child's connected pieces apart; the cut that leaves the smaller bulge, then excess volume
                    children = [[k, *excess(k)] for k in connected(a) + connected(b) if len(k) >= 4]
                    if not children:
                        continue
                    child_scores = [score(k) for k in children]
                    s = (max(child_scores), sum(k[1] for k in children))
                if best is None or s[0] < best[0][0] or (s[0] == best[0][0] and s[1] < best[0][1] - 1e-15):
                    best = (s, children, child_scores)
        if best is None:
            scores[w] = 0.0
            continue
        parts[w:w + 1] = best[1]
        scores[w:w + 1] = best[2] if best[2] is not None else [score(k) for k in best[1]]
    meshes = [_hull(pos[p[0][p[3].vertices]]) for p in parts if p[3] is not None and p[2] > 0]
    if tolerance is not None:  # small pieces of a thin wall can be flat (their hulls no solids)
        meshes = [m for m in meshes if len(m.vertices) >= 4 and m.volume > 0]
    if not meshes:
        raise RuntimeError("no solid voxels")
    return meshes


# barycentric weights of the points a hull face is checked at: its centre and three points between
# the centre and each corner (the corners are solid voxel points, on or inside the surface)
_FACE_SAMPLES = np.array([[1 / 3, 1 / 3, 1 / 3], [2 / 3, 1 / 6, 1 / 6], [1 / 6, 2 / 3, 1 / 6], [1 / 6, 1 / 6, 2 / 3]])


def hull_bulge_on_grid(triangles: np.ndarray, sdf) -> float:
    """How far (m) hull faces ``triangles`` (F, 3, 3) reach outside the solid of SDF grid ``sdf``
    (an :class:`~cedex.objects.sdf.SDFArrays`): the largest trilinearly interpolated SDF at four
    points per face, 0 when every one is inside."""
    from scipy import ndimage

    x = np.einsum("sk,fkd->fsd", _FACE_SAMPLES, triangles).reshape(-1, 3)
    u = ((x - sdf.origin) / sdf.spacing).T
    d = ndimage.map_coordinates(np.asarray(sdf.values, np.float64), u, order=1, mode="nearest")
    return max(float(d.max(initial=0.0)), 0.0)


def load_into_pybullet(
    record,
    client_id: int = 0,
    position: Sequence[float] = (0.0, 0.0, 0.0),
    orientation_xyzw: Sequence[float] = (0.0, 0.0, 0.0, 1.0),
    lateral_friction: float | None = None,
) -> int:
    """Create a dynamic multibody for ``record`` (an ObjectRecord) and return its body id.

    The body frame is the object frame (the centred mesh frame): the convex parts
    sit at their stored coordinates, without Bullet's collision margin (so its distances are
    the parts' own), the inertial frame at the recorded COM along the principal axes of the
    recorded inertia, with the recorded mass.
    """
    import pybullet as p

    from ..rotations import matrix_to_quat_wxyz_np, wxyz_to_xyzw
    from .mass import principal_axes

    parts: ConvexParts = record.collision
    with tempfile.TemporaryDirectory(prefix="cedex-col-") as tmp:
        files = []
        for i in range(parts.n_parts):
            f = Path(tmp) / f"part_{i:03d}.obj"
            parts.part(i).export(str(f))
            files.append(str(f))
        col = p.createCollisionShapeArray(
            shapeTypes=[p.GEOM_MESH] * len(files),
            fileNames=files,
            meshScales=[[1.0, 1.0, 1.0]] * len(files),
            physicsClientId=client_id,
        )
    if col < 0:
        raise RuntimeError(f"pybullet could not create the collision shape of {record.object_id}")
    moments, axes = principal_axes(record.inertia)
    q_xyzw = wxyz_to_xyzw(matrix_to_quat_wxyz_np(axes))
    body = p.createMultiBody(
        baseMass=float(record.mass),
        baseCollisionShapeIndex=col,
        baseVisualShapeIndex=-1,
        basePosition=list(map(float, position)),
        baseOrientation=list(map(float, orientation_xyzw)),
        baseInertialFramePosition=[float(x) for x in record.com],
        baseInertialFrameOrientation=[float(x) for x in q_xyzw],
        physicsClientId=client_id,
    )
    # collisionMargin 0: Bullet pads a convex hull by its margin (pybullet's default 1 mm), which made
    # the simulated object 1 mm larger on every side than its parts (the hand's primitives are exact)
    kw = {"localInertiaDiagonal": [float(max(m, 1e-12)) for m in moments], "collisionMargin": 0.0}
    if lateral_friction is not None:
        kw["lateralFriction"] = float(lateral_friction)
    p.changeDynamics(body, -1, physicsClientId=client_id, **kw)
    return body


def object_pose(body: int, client_id: int = 0) -> tuple[tuple, tuple]:
    """The object-frame pose (position, quaternion xyzw) of a body made by :func:`load_into_pybullet`.

    pybullet's ``getBasePositionAndOrientation`` reports the inertial (COM,
    principal-axes) frame; this undoes the local inertial offset.
    """
    import pybullet as p

    pos_c, orn_c = p.getBasePositionAndOrientation(body, physicsClientId=client_id)
    info = p.getDynamicsInfo(body, -1, physicsClientId=client_id)
    inv_pos, inv_orn = p.invertTransform(info[3], info[4])
    return p.multiplyTransforms(pos_c, orn_c, inv_pos, inv_orn)
