"""Mesh loading, unit scaling, validation, repair and centring.

Everything later (sampling, SDF, mass, collision) sees one clean triangle mesh in
metres, centred on its bounding-box centre; the factor and the centre are
returned so they can be recorded and the source reproduced.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from ..errors import MeshError

log = logging.getLogger(__name__)

UNIT_FACTORS: dict[str, float] = {"m": 1.0, "cm": 0.01, "mm": 0.001}
MESH_SUFFIXES = (".obj", ".stl", ".ply", ".off", ".glb", ".gltf")
BUILTIN_PREFIX = "builtin:"
PYBULLET_PREFIX = "pybullet_data:"
# plausible size of a graspable object: bounding-box diagonal after scaling
MIN_DIAGONAL_M = 0.005
MAX_DIAGONAL_M = 1.5


@dataclass(frozen=True)
class LoadedMesh:
    """A repaired mesh in metres, centred: ``mesh.vertices = source * unit_scale - center``."""

    mesh: trimesh.Trimesh
    source: str
    unit: str
    scale: float
    unit_scale: float
    center: np.ndarray  # (3,) metres
    repairs: dict


def unit_factor(unit: str, file: str | Path | None = None) -> float:
    try:
        return UNIT_FACTORS[unit]
    except KeyError:
        raise MeshError(file, "unit", f"one of {', '.join(UNIT_FACTORS)}", unit) from None


def resolve_source(source: str | Path, base_dir: str | Path | None = None) -> str | Path:
    """``builtin:NAME`` stays a string; ``pybullet_data:REL`` and relative paths become a Path."""
    s = str(source)
    if s.startswith(BUILTIN_PREFIX):
        return s
    if s.startswith(PYBULLET_PREFIX):
        import pybullet_data

        return Path(pybullet_data.getDataPath()) / s[len(PYBULLET_PREFIX):]
    p = Path(s).expanduser()
    if not p.is_absolute() and base_dir is not None:
        p = Path(base_dir) / p
    return p


def read_raw(source: str | Path, base_dir: str | Path | None = None) -> trimesh.Trimesh:
    """Read a mesh file (or a builtin primitive) as it is, scenes concatenated into one mesh."""
    resolved = resolve_source(source, base_dir)
    if isinstance(resolved, str):  # builtin
        from .defaults import builtin_mesh

        return builtin_mesh(resolved[len(BUILTIN_PREFIX):], file=source)
    path = resolved
    if not path.is_file():
        raise MeshError(source, None, "an existing mesh file", "no such file")
    if path.suffix.lower() not in MESH_SUFFIXES:
        raise MeshError(source, "format", f"a mesh file ({', '.join(MESH_SUFFIXES)})", path.suffix or "no suffix")
    try:
        loaded = trimesh.load(str(path), process=False, skip_materials=True)
    except Exception as e:  # trimesh raises many kinds on a corrupt file
        raise MeshError(source, None, "a readable mesh", f"{type(e).__name__}: {e}") from None
    return _as_single_mesh(loaded, source)


def _as_single_mesh(loaded, source) -> trimesh.Trimesh:
    if isinstance(loaded, trimesh.Scene):
        geoms = []
        for node in loaded.graph.nodes_geometry:
            transform, name = loaded.graph[node]
            g = loaded.geometry[name]
            if isinstance(g, trimesh.Trimesh) and len(g.faces):
                geoms.append(g.copy().apply_transform(transform))
        if not geoms:
            raise MeshError(source, "faces", "a mesh with vertices and faces", "a scene without triangle meshes")
        loaded = trimesh.util.concatenate(geoms)
    if not isinstance(loaded, trimesh.Trimesh):
        raise MeshError(source, "faces", "a triangle mesh", type(loaded).__name__)
    return trimesh.Trimesh(
        vertices=np.asarray(loaded.vertices, dtype=np.float64),
        faces=np.asarray(loaded.faces, dtype=np.int64),
        process=False,
    )


def validate_raw(mesh: trimesh.Trimesh, source) -> None:
    """Empty or non-finite meshes are rejected before anything else touches them."""
    nv, nf = len(mesh.vertices), len(mesh.faces)
    if nv == 0 or nf == 0:
        raise MeshError(source, "faces", "a mesh with vertices and faces", f"{nv} vertices and {nf} faces (empty mesh)")
    bad = ~np.isfinite(mesh.vertices)
    if bad.any():
        raise MeshError(source, "vertices", "finite coordinates", f"{int(bad.any(axis=1).sum())} vertices with NaN or inf")
    if mesh.faces.min() < 0 or mesh.faces.max() >= nv:
        raise MeshError(source, "faces", f"vertex indices in [0, {nv})", f"[{mesh.faces.min()}, {mesh.faces.max()}]")


def check_size(diag_m: float, source, unit: str, unit_scale: float) -> None:
    """A graspable object's diagonal lies in [5 mm, 1.5 m]; else guess the unit that was meant."""
    if MIN_DIAGONAL_M <= diag_m <= MAX_DIAGONAL_M:
        return
    hint = ""
    # the other unit whose reading lands in range, nearest (in log) to a hand-sized 15 cm
    trials = {
        name: diag_m * f / UNIT_FACTORS[unit] for name, f in UNIT_FACTORS.items() if name != unit
    }
    ok = {n: t for n, t in trials.items() if MIN_DIAGONAL_M <= t <= MAX_DIAGONAL_M}
    if ok:
        name = min(ok, key=lambda n: abs(np.log(ok[n] / 0.15)))
        word = {"m": "metres", "cm": "centimetres", "mm": "millimetres"}[name]
        hint = f"; it looks like {word}: pass --unit {name} (or set the 'unit' column to {name})"
    if not hint:
        hint = "; pass --scale or set the 'scale' column to bring it to a graspable size"
    raise MeshError(
        source,
        "unit",
        f"a bounding-box diagonal between {MIN_DIAGONAL_M * 1e3:.0f} mm and {MAX_DIAGONAL_M:g} m "
        f"after scaling by {unit_scale:g} (unit {unit})",
        f"{diag_m:.4g} m{hint}",
    )


def repair(mesh: trimesh.Trimesh, source) -> tuple[trimesh.Trimesh, dict]:
    """Merge duplicate vertices, drop degenerate/duplicate faces, fix winding and normals, fill small holes."""
    m = mesh.copy()
    nv0, nf0 = len(m.vertices), len(m.faces)
    m.merge_vertices(merge_tex=True, merge_norm=True)
    m.update_faces(m.nondegenerate_faces(height=1e-10))
    m.update_faces(m.unique_faces())
    m.remove_unreferenced_vertices()
    if len(m.faces) == 0:
        raise MeshError(source, "faces", "at least one non-degenerate triangle", f"all {nf0} faces degenerate")
    with np.errstate(invalid="ignore", divide="ignore"):  # fix_inversion's COM of a zero-volume body
        trimesh.repair.fix_normals(m, multibody=True)
    holes_before = not m.is_watertight
    if holes_before:
        trimesh.repair.fill_holes(m)
    m.remove_unreferenced_vertices()
    info = {
        "merged_vertices": nv0 - len(m.vertices),
        "removed_faces": nf0 - len(m.faces),
        "filled_holes": bool(holes_before and m.is_watertight),
    }
    return m, info


def check_degenerate(mesh: trimesh.Trimesh, source) -> None:
    area = float(mesh.area)
    ext = mesh.extents
    if not area > 0:
        raise MeshError(source, "faces", "a surface of positive area", f"area {area:g} m^2 (degenerate mesh)")
    thin = np.flatnonzero(ext <= 1e-6 * max(float(ext.max()), 1e-12))
    if thin.size:
        axes = ",".join("xyz"[i] for i in thin)
        raise MeshError(source, "vertices", "a mesh with extent in x, y and z", f"zero extent along {axes} (a flat mesh)")


def load_mesh(
    source: str | Path,
    unit: str = "m",
    scale: float = 1.0,
    base_dir: str | Path | None = None,
) -> LoadedMesh:
    """Read, validate, scale to metres, repair and centre one mesh.

    ``unit`` (m, cm, mm) and the extra numeric ``scale`` multiply into
    ``unit_scale``; ``center`` is the bounding-box centre of the scaled,
    repaired mesh (the vector subtracted from it).
    """
    factor = unit_factor(unit, source)
    if not (np.isfinite(scale) and scale > 0):
        raise MeshError(source, "scale", "a positive finite number", scale)
    raw = read_raw(source, base_dir)
    validate_raw(raw, source)
    unit_scale = float(factor * scale)
    raw.vertices = raw.vertices * unit_scale
    diag = float(np.linalg.norm(raw.vertices.max(0) - raw.vertices.min(0)))
    check_size(diag, source, unit, unit_scale)
    mesh, info = repair(raw, source)
    check_degenerate(mesh, source)
    lo, hi = mesh.bounds
    center = (lo + hi) / 2.0
    mesh.vertices = mesh.vertices - center
    log.debug("loaded %s: %d vertices, %d faces, repairs %s", source, len(mesh.vertices), len(mesh.faces), info)
    return LoadedMesh(mesh, str(source), unit, float(scale), unit_scale, center, info)
