"""The embedded default object set: needs no download.

Primitives in ContactDB's spirit (cubes, boxes, cylinders, tori, pyramids,
spheres, an ellipsoid) at small, medium and large graspable sizes, generated
deterministically by trimesh (``builtin:NAME``), plus meshes that ship inside
the installed ``pybullet_data`` package (``pybullet_data:REL/PATH.obj``).

pybullet_data's meshes come in arbitrary units; the factors below are the ones
their own URDFs use (duck_vhacd.urdf: 0.05, teddy_vhacd.urdf: 0.1,
random_urdfs/*/*.urdf: 0.015; mug.obj is in metres). bunny.obj has no URDF
there; 0.06 makes it about 12 cm tall. All land at 5-20 cm.
"""

from __future__ import annotations

import hashlib
import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from ..errors import MeshError

log = logging.getLogger(__name__)


# name -> (kind, parameters in metres)
PRIMITIVES: dict[str, tuple[str, dict]] = {
    "cube_s": ("box", {"extents": (0.04, 0.04, 0.04)}),
    "cube_m": ("box", {"extents": (0.06, 0.06, 0.06)}),
    "cube_l": ("box", {"extents": (0.08, 0.08, 0.08)}),
    "box_m": ("box", {"extents": (0.05, 0.08, 0.03)}),
    "box_l": ("box", {"extents": (0.06, 0.12, 0.04)}),
    "cylinder_s": ("cylinder", {"radius": 0.02, "height": 0.06}),
    "cylinder_m": ("cylinder", {"radius": 0.025, "height": 0.09}),
    "cylinder_l": ("cylinder", {"radius": 0.035, "height": 0.12}),
    "torus_s": ("torus", {"major_radius": 0.03, "minor_radius": 0.01}),
    "torus_m": ("torus", {"major_radius": 0.04, "minor_radius": 0.012}),
    "torus_l": ("torus", {"major_radius": 0.05, "minor_radius": 0.015}),
    "pyramid_s": ("pyramid", {"base": 0.05, "height": 0.05}),
    "pyramid_m": ("pyramid", {"base": 0.07, "height": 0.07}),
    "pyramid_l": ("pyramid", {"base": 0.09, "height": 0.09}),
    "sphere_s": ("sphere", {"radius": 0.02}),
    "sphere_m": ("sphere", {"radius": 0.03}),
    "sphere_l": ("sphere", {"radius": 0.04}),
    "ellipsoid_m": ("ellipsoid", {"radii": (0.025, 0.035, 0.05)}),
}


@dataclass(frozen=True)
class DefaultObject:
    object_id: str
    path: str  # builtin:NAME or pybullet_data:REL
    unit: str
    scale: float
    note: str


PYBULLET_OBJECTS: tuple[DefaultObject, ...] = (
    DefaultObject("pb_duck", "pybullet_data:duck.obj", "m", 0.05, "duck_vhacd.urdf scale"),
    DefaultObject("pb_teddy", "pybullet_data:teddy2_VHACD_CHs.obj", "m", 0.1, "teddy_vhacd.urdf scale"),
    DefaultObject("pb_bunny", "pybullet_data:bunny.obj", "m", 0.06, "no URDF; ~12 cm tall"),
    DefaultObject("pb_mug", "pybullet_data:objects/mug.obj", "m", 1.0, "objects/mug.urdf, metres"),
) + tuple(
    DefaultObject(f"pb_random_{i}", f"pybullet_data:random_urdfs/{i}/{i}.obj", "m", 0.015, f"random_urdfs/{i}/{i}.urdf scale")
    for i in ("000", "003", "008", "010", "012", "100")
)


# kind -> its parameters, in the order ``builtin:KIND(v1,v2,...)`` gives them (metres)
PARAMETRIC: dict[str, tuple[str, ...]] = {
    "box": ("extents",) * 3,
    "cylinder": ("radius", "height"),
    "capsule": ("radius", "height"),
    "torus": ("major_radius", "minor_radius"),
    "pyramid": ("base", "height"),
    "cone": ("radius", "height"),
    "sphere": ("radius",),
    "ellipsoid": ("radii",) * 3,
}
PRIMITIVE_FORMS = f"a builtin primitive ({', '.join(PRIMITIVES)}) or KIND(v1,...) in metres, KIND one of " + ", ".join(
    f"{k}({','.join(dict.fromkeys(v))})" for k, v in PARAMETRIC.items())


def parse_primitive(name: str) -> tuple[str, dict] | None:
    """``NAME`` of :data:`PRIMITIVES` or ``KIND(v1,v2,...)`` (positive metres) -> (kind, parameters);
    None when it is neither (the caller names the file and field)."""
    if name in PRIMITIVES:
        return PRIMITIVES[name]
    kind, sep, rest = name.partition("(")
    if not sep or not rest.endswith(")") or kind not in PARAMETRIC:
        return None
    try:
        vals = [float(v) for v in rest[:-1].split(",")]
    except ValueError:
        return None
    fields = PARAMETRIC[kind]
    if len(vals) != len(fields) or not all(0 < v < 10 for v in vals):
        return None
    prm: dict = {}
    for f, v in zip(fields, vals):
        prm.setdefault(f, []).append(v)
    prm = {f: (tuple(v) if len(v) > 1 else v[0]) for f, v in prm.items()}
    if kind == "torus" and not prm["minor_radius"] < prm["major_radius"]:
        return None
    return kind, prm


def builtin_mesh(name: str, file=None) -> trimesh.Trimesh:
    """The primitive ``name`` (a :data:`PRIMITIVES` name or ``KIND(v1,...)``), in metres, centred at the origin."""
    parsed = parse_primitive(name)
    if parsed is None:
        raise MeshError(file or f"builtin:{name}", "path", PRIMITIVE_FORMS, name)
    kind, prm = parsed
    if kind == "box":
        m = trimesh.creation.box(extents=prm["extents"])
    elif kind == "cylinder":
        m = trimesh.creation.cylinder(radius=prm["radius"], height=prm["height"], sections=48)
    elif kind == "torus":
        m = trimesh.creation.torus(prm["major_radius"], prm["minor_radius"], major_sections=48, minor_sections=24)
    elif kind == "pyramid":
        # a square pyramid: a 4-sided cone whose base square has side ``base``
        m = trimesh.creation.cone(radius=prm["base"] / np.sqrt(2), height=prm["height"], sections=4)
        m.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 4, [0, 0, 1]))
    elif kind == "capsule":  # height: the cylinder between the two hemispheres
        m = trimesh.creation.capsule(height=prm["height"], radius=prm["radius"], count=[48, 24])
        m.apply_translation(-m.bounds.mean(axis=0))
    elif kind == "cone":  # centred on its bounding box (trimesh puts the base at z = 0)
        m = trimesh.creation.cone(radius=prm["radius"], height=prm["height"], sections=48)
        m.apply_translation(-m.bounds.mean(axis=0))
    elif kind == "sphere":
        m = trimesh.creation.icosphere(subdivisions=3, radius=prm["radius"])
    elif kind == "ellipsoid":
        m = trimesh.creation.icosphere(subdivisions=3, radius=1.0)
        m.apply_scale(prm["radii"])
    else:  # pragma: no cover - table typo
        raise ValueError(kind)
    return trimesh.Trimesh(np.asarray(m.vertices, np.float64), np.asarray(m.faces, np.int64), process=False)


def default_objects() -> list[DefaultObject]:
    """Every default object: the primitives, then the pybullet_data meshes."""
    prims = [DefaultObject(name, f"builtin:{name}", "m", 1.0, f"{kind} {prm}") for name, (kind, prm) in PRIMITIVES.items()]
    return prims + list(PYBULLET_OBJECTS)


def default_split(object_ids: list[str], test_fraction: float = 0.25) -> dict[str, str]:
    """A deterministic train/test split by object: order by a hash of the id, the first quarter is test."""
    order = sorted(object_ids, key=lambda o: hashlib.sha256(o.encode()).hexdigest())
    n_test = int(round(len(order) * test_fraction))
    return {o: ("test" if i < n_test else "train") for i, o in enumerate(order)}


def default_list_text() -> str:
    objs = default_objects()
    split = default_split([o.object_id for o in objs])
    lines = ["object_id\tpath\tunit\tsplit\tscale\tnote"]
    for o in objs:
        lines.append(f"{o.object_id}\t{o.path}\t{o.unit}\t{split[o.object_id]}\t{o.scale:g}\t{o.note}")
    return "\n".join(lines) + "\n"


def write_default_object_list(path: str | Path) -> Path:
    """Write the default object list TSV (atomically) and return its path."""
    from ..io.atomic import write_text_atomic

    path = Path(path)
    write_text_atomic(path, default_list_text())
    return path
