"""The HDF5 file contracts of docs/design.md, named in one place.

Each file kind is a :class:`FileSchema`: its datasets (name, shape pattern,
dtype kind), groups and root attributes. Shape patterns mix fixed sizes and
symbols (``("N", 3)``); a symbol must take the same value everywhere in one
file, so ``points (N,3)`` and ``normals (N,3)`` are checked to agree. Later
stages add their schemas here (``SCHEMAS[name] = FileSchema(...)``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Sequence

import h5py
import numpy as np

from ..errors import InputError
from .h5read import check_finite, open_h5, read_array

Shape = tuple  # of int | str; "*" matches any size


@dataclass(frozen=True)
class AttrSpec:
    """An attribute: ``shape=()`` for a scalar; ``kind`` a numpy dtype kind set ("f", "iu", "b", "S")."""

    name: str
    shape: Shape = ()
    kind: str = "f"
    doc: str = ""


@dataclass(frozen=True)
class DatasetSpec:
    name: str
    shape: Shape
    kind: str = "f"
    attrs: tuple[AttrSpec, ...] = ()
    doc: str = ""


@dataclass(frozen=True)
class FileSchema:
    """What one kind of file must hold; ``extra_checks`` see the open file and the bound symbols."""

    name: str
    datasets: tuple[DatasetSpec, ...]
    attrs: tuple[AttrSpec, ...] = ()
    groups: tuple[str, ...] = ()
    extra_checks: tuple[Callable[[h5py.File, dict, Path], None], ...] = field(default=())

    def validate(self, path: str | Path) -> dict[str, int]:
        """Raise :class:`InputError` naming the file and field on the first problem; return bound symbols."""
        path = Path(path)
        symbols: dict[str, int] = {}
        with open_h5(path, self.name) as f:
            for g in self.groups:
                if g not in f or not isinstance(f[g], h5py.Group):
                    raise InputError(path, g, "a group", "missing")
            for a in self.attrs:
                _check_attr(path, f, a, a.name, symbols)
            for d in self.datasets:
                if d.name not in f or not isinstance(f[d.name], h5py.Dataset):
                    raise InputError(path, d.name, f"a dataset of shape {_fmt(d.shape)}", "missing")
                ds = f[d.name]
                _check_shape(path, d.name, ds.shape, d.shape, symbols)
                _check_kind(path, d.name, ds.dtype, d.kind)
                if d.kind == "f":
                    check_finite(path, d.name, read_array(path, f, d.name))
                for a in d.attrs:
                    _check_attr(path, ds, a, f"{d.name}@{a.name}", symbols)
            for check in self.extra_checks:
                check(f, symbols, path)
        return symbols


def _fmt(shape: Shape) -> str:
    return "(" + ",".join(str(s) for s in shape) + ")"


def _check_shape(path: Path, name: str, got: Sequence[int], want: Shape, symbols: dict) -> None:
    got = tuple(int(s) for s in got)
    if len(got) != len(want):
        raise InputError(path, name, f"shape {_fmt(want)}", got)
    for g, w in zip(got, want):
        if w == "*":
            continue
        if isinstance(w, str):
            if w in symbols and symbols[w] != g:
                raise InputError(path, name, f"shape {_fmt(want)} with {w}={symbols[w]}", got)
            symbols.setdefault(w, g)
        elif g != w:
            raise InputError(path, name, f"shape {_fmt(want)}", got)


def _check_kind(path: Path, name: str, dtype: np.dtype, kind: str) -> None:
    k = dtype.kind
    if kind == "S":
        ok = k in "SUO" or h5py.check_string_dtype(dtype) is not None
    elif kind == "b":
        ok = k in "biu"
    else:
        ok = k in kind
    if not ok:
        raise InputError(path, name, f"dtype kind {kind!r}", str(dtype))


def _check_attr(path: Path, obj, spec: AttrSpec, label: str, symbols: dict) -> None:
    if spec.name not in obj.attrs:
        raise InputError(path, label, "an attribute", "missing")
    v = obj.attrs[spec.name]
    if spec.kind == "S":
        if not isinstance(v, (str, bytes)):
            raise InputError(path, label, "a string", type(v).__name__)
        return
    arr = np.asarray(v)
    _check_shape(path, label, arr.shape, spec.shape, symbols)
    _check_kind(path, label, arr.dtype, spec.kind)
    if arr.dtype.kind == "f" and not np.all(np.isfinite(arr)):
        raise InputError(path, label, "finite values", arr.tolist())


# ----------------------------------------------------------------------------- results/objects/{object}.h5

OBJECTS_SCHEMA_VERSION = 1

# datasets
POINTS = "points"  # (N,3) surface points, object frame, metres
NORMALS = "normals"  # (N,3) unit outward normals
SDF_VALUES = "sdf/values"  # (R,R,R) signed distance, negative inside, metres; [i,j,k] at origin + spacing*(i,j,k)
SDF_ORIGIN = "origin"  # attr of sdf/values (3): position of voxel [0,0,0]
SDF_SPACING = "spacing"  # attr of sdf/values: voxel size, metres
MESH_VERTICES = "mesh/vertices"  # (V,3) the repaired, scaled, centred source surface
MESH_FACES = "mesh/faces"  # (F,3)
WATERTIGHT_VERTICES = "watertight/vertices"  # (Vw,3) the watertight substitute (SDF, volume, mass)
WATERTIGHT_FACES = "watertight/faces"  # (Fw,3)
# collision/: P convex parts concatenated. Part p has vertices
# collision/vertices[part_vertex_offsets[p]:part_vertex_offsets[p+1]] and faces
# collision/faces[part_face_offsets[p]:part_face_offsets[p+1]], whose indices are
# GLOBAL (into collision/vertices). Attribute collision@method: coacd | voxel | voxel_fit | split | convex_hull
# | single_hull.
COLLISION_VERTICES = "collision/vertices"  # (Vc,3)
COLLISION_FACES = "collision/faces"  # (Fc,3)
COLLISION_PART_VERTEX_OFFSETS = "collision/part_vertex_offsets"  # (P+1,)
COLLISION_PART_FACE_OFFSETS = "collision/part_face_offsets"  # (P+1,)
COLLISION_METHOD = "method"  # attr of the collision group

# root attributes (docs/design.md contract first, then extras)
OBJECT_ID = "object_id"
SOURCE_PATH = "source_path"
UNIT = "unit"  # m | cm | mm as given
SCALE = "scale"  # extra numeric factor as given
UNIT_SCALE = "unit_scale"  # total factor: source units -> metres (unit factor * scale)
CENTER = "center"  # (3) subtracted from the scaled source mesh
WATERTIGHT_SOURCE = "watertight_source"  # bool: the repaired source was watertight as is
WATERTIGHT_METHOD = "watertight_method"  # source | manifold_union | grid_shell
VOLUME = "volume"  # m^3
MASS = "mass"  # kg
DENSITY = "density"  # kg/m^3
COM = "com"  # (3) centre of mass, object frame
INERTIA = "inertia"  # (3,3) about the COM, object-frame axes, kg m^2
BBOX_EXTENT = "bbox_extent"  # (3) of the centred source mesh, metres
SHELL_THICKNESS = "shell_thickness"  # m, half-width of the wall given to open sheets
SCHEMA_VERSION = "schema_version"
SEED = "seed"


def _check_collision(f: h5py.File, symbols: dict, path: Path) -> None:
    vo = np.asarray(f[COLLISION_PART_VERTEX_OFFSETS])
    fo = np.asarray(f[COLLISION_PART_FACE_OFFSETS])
    if len(vo) != len(fo) or len(vo) < 2:
        raise InputError(path, COLLISION_PART_VERTEX_OFFSETS, "P+1 >= 2 offsets matching part_face_offsets", len(vo))
    if vo[0] != 0 or vo[-1] != f[COLLISION_VERTICES].shape[0] or np.any(np.diff(vo) < 4):
        raise InputError(path, COLLISION_PART_VERTEX_OFFSETS, "increasing offsets from 0 to Vc, >= 4 vertices a part", vo.tolist())
    if fo[0] != 0 or fo[-1] != f[COLLISION_FACES].shape[0] or np.any(np.diff(fo) < 4):
        raise InputError(path, COLLISION_PART_FACE_OFFSETS, "increasing offsets from 0 to Fc, >= 4 faces a part", fo.tolist())
    faces = np.asarray(f[COLLISION_FACES])
    if faces.size and (faces.min() < 0 or faces.max() >= vo[-1]):
        raise InputError(path, COLLISION_FACES, f"indices in [0, {vo[-1]})", f"[{faces.min()}, {faces.max()}]")
    if COLLISION_METHOD not in f["collision"].attrs:
        raise InputError(path, "collision@method", "an attribute", "missing")


def _check_physical(f: h5py.File, symbols: dict, path: Path) -> None:
    for name in (VOLUME, MASS, DENSITY):
        v = float(np.asarray(f.attrs[name]))
        if not v > 0:
            raise InputError(path, name, "a positive value", v)


def _check_sdf(f: h5py.File, symbols: dict, path: Path) -> None:
    sp = float(np.asarray(f[SDF_VALUES].attrs[SDF_SPACING]))
    if not sp > 0:
        raise InputError(path, f"{SDF_VALUES}@{SDF_SPACING}", "a positive spacing", sp)
    if symbols.get("R", 0) < 2:
        raise InputError(path, SDF_VALUES, "a grid of at least 2 voxels a side", symbols.get("R"))


OBJECT_SCHEMA = FileSchema(
    name="object",
    groups=("sdf", "mesh", "watertight", "collision"),
    datasets=(
        DatasetSpec(POINTS, ("N", 3), "f", doc="surface points"),
        DatasetSpec(NORMALS, ("N", 3), "f", doc="outward unit normals"),
        DatasetSpec(
            SDF_VALUES,
            ("R", "R", "R"),
            "f",
            attrs=(AttrSpec(SDF_ORIGIN, (3,), "f"), AttrSpec(SDF_SPACING, (), "f")),
        ),
        DatasetSpec(MESH_VERTICES, ("V", 3), "f"),
        DatasetSpec(MESH_FACES, ("F", 3), "iu"),
        DatasetSpec(WATERTIGHT_VERTICES, ("Vw", 3), "f"),
        DatasetSpec(WATERTIGHT_FACES, ("Fw", 3), "iu"),
        DatasetSpec(COLLISION_VERTICES, ("Vc", 3), "f"),
        DatasetSpec(COLLISION_FACES, ("Fc", 3), "iu"),
        DatasetSpec(COLLISION_PART_VERTEX_OFFSETS, ("P1",), "iu"),
        DatasetSpec(COLLISION_PART_FACE_OFFSETS, ("P1",), "iu"),
    ),
    attrs=(
        AttrSpec(OBJECT_ID, kind="S"),
        AttrSpec(SOURCE_PATH, kind="S"),
        AttrSpec(UNIT, kind="S"),
        AttrSpec(SCALE),
        AttrSpec(UNIT_SCALE),
        AttrSpec(CENTER, (3,)),
        AttrSpec(WATERTIGHT_SOURCE, kind="b"),
        AttrSpec(WATERTIGHT_METHOD, kind="S"),
        AttrSpec(VOLUME),
        AttrSpec(MASS),
        AttrSpec(DENSITY),
        AttrSpec(COM, (3,)),
        AttrSpec(INERTIA, (3, 3)),
        AttrSpec(BBOX_EXTENT, (3,)),
        AttrSpec(SHELL_THICKNESS),
        AttrSpec(SCHEMA_VERSION, kind="iu"),
    ),
    extra_checks=(_check_sdf, _check_collision, _check_physical),
)

SCHEMAS: dict[str, FileSchema] = {"object": OBJECT_SCHEMA}


def validate_object_file(path: str | Path) -> dict[str, int]:
    """Check ``results/objects/{object}.h5`` against the contract; returns the sizes (N, R, ...)."""
    return OBJECT_SCHEMA.validate(path)


def validate_file(kind: str, path: str | Path) -> dict[str, int]:
    """Validate ``path`` against ``SCHEMAS[kind]``."""
    try:
        schema = SCHEMAS[kind]
    except KeyError:
        raise InputError(None, "kind", f"one of {sorted(SCHEMAS)}", kind) from None
    return schema.validate(path)
