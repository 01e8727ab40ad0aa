"""Every column of every dataset config, described once.

A :class:`Column` names its dtype, its shape (fixed sizes and symbols such as ``D``,
bound per config), its unit, its frame and what it means. The parquet schema, the
Hugging Face ``Features`` (fixed-size ``List``\\ s, so shapes are part of the
schema) and the card's structure tables are all built from these lists, and
``cedex card check`` compares the card's tables with the parquet files.

Config kinds:

- ``grasps`` -- one config per hand, one row per grasp (docs/design.md's dataset columns,
  plus ``grasp_index``, ``init_index``, ``failure_reason`` and one ``energy_{term}``
  column per energy term the optimiser recorded);
- ``objects`` -- one row per object: its point cloud, normals, scale, centre, source;
- ``contacts`` -- one row per (object, human contact map): the human contact and
  part maps, and for every hand the aligned robot maps.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..human_parts import HUMAN_PARTS
from ..io.filtered import FEATURES, FilteredFile, engine_flags

GRASPS, OBJECTS, CONTACTS = "grasps", "objects", "contacts"
RESERVED_CONFIGS = (OBJECTS, CONTACTS)
DTYPES = ("float32", "float64", "int64", "bool", "string")

#: the physics test's default force phases, in the order of ``displacement_m`` (files record theirs: ``directions``)
FORCE_PHASES = ("+x", "-x", "+y", "-y", "+z", "-z")


@dataclass(frozen=True)
class Column:
    """One column: ``shape`` is ``()`` for a scalar, else sizes (int) and symbols (str)."""

    name: str
    dtype: str
    shape: tuple = ()
    unit: str = ""
    frame: str = ""
    doc: str = ""

    def __post_init__(self):
        if self.dtype not in DTYPES:
            raise ValueError(f"column {self.name}: dtype {self.dtype!r} not in {DTYPES}")

    def resolve(self, sizes: dict[str, int]) -> tuple[int, ...]:
        """The concrete shape, symbols looked up in ``sizes``."""
        return tuple(s if isinstance(s, int) else int(sizes[s]) for s in self.shape)

    def feature(self, sizes: dict[str, int]):
        """The Hugging Face feature: nested fixed-size ``List``\\ s around a ``Value``."""
        from datasets import List, Value

        f = Value(self.dtype)
        for n in reversed(self.resolve(sizes)):
            f = List(f, length=n)
        return f

    @property
    def shape_text(self) -> str:
        """``[]`` for a scalar, else ``[3]``, ``[D]``, ``[N, 3]`` ..."""
        return "[" + ", ".join(str(s) for s in self.shape) + "]"


def parse_shape_text(text: str) -> tuple | None:
    """Inverse of :attr:`Column.shape_text` (``None`` when it does not parse)."""
    t = text.strip().strip("`").strip()
    if not (t.startswith("[") and t.endswith("]")):
        return None
    inner = t[1:-1].strip()
    if not inner:
        return ()
    out = []
    for tok in inner.split(","):
        tok = tok.strip()
        if not tok:
            return None
        out.append(int(tok) if tok.isdigit() else tok)
    return tuple(out)


# ----------------------------------------------------------------------------- grasps

ENERGY_TERM_DOCS = {
    "contact": ("m", "contact loss L_c: the aligned map's weighted mean of |SDF_b(o_k)| (unweighted term)"),
    "spf": ("m^0.5", "surface pulling force SPF: sum of sqrt(d) over hand points near the surface / (|S| + eta)"),
    "erf": ("m", "external repulsion ERF: mean over robot parts of the deepest penetration into the object"),
    "srf": ("m", "self repulsion SRF: overlap of self-collision keypoint spheres, mean over parts"),
    "joint_limit": ("rad", "how far the joints are beyond their limits, summed"),
}


def energy_column(term: str) -> Column:
    unit, doc = ENERGY_TERM_DOCS.get(term, ("", f"energy term '{term}' as recorded by the optimiser (unweighted)"))
    return Column(f"energy_{term}", "float32", (), unit, "", doc)


#: the optional grasp columns, by the filtered-file feature that brings them (:func:`optional_grasp_columns`)
OPTIONAL_FEATURES = tuple(FEATURES)  # the filtered file's optional results
MUJOCO, ROBUSTNESS, DEXGRASPBENCH = OPTIONAL_FEATURES


def optional_grasp_columns(features: Sequence[str]) -> list[Column]:
    """Columns present only where a hand's filtered files have them: ``mujoco`` (the ``mujoco/`` group: the
    MuJoCo replay of the six-direction test), ``robustness`` (the perturbation label) and ``dexgraspbench``
    (the ``dexgraspbench/`` group: BODex's benchmark protocol in MuJoCo)."""
    cols = []
    if MUJOCO in features:
        cols += [
            Column("success_mujoco", "bool", (), "", "",
                   "passed the six-direction test replayed in MuJoCo (reference profile, same protocol and settings)"),
            Column("success_strict_mujoco", "bool", (), "", "", "passed the strict profile in MuJoCo"),
            Column("engines_agree", "bool", (), "", "",
                   "pybullet's and MuJoCo's reference-profile flags are equal (both hold or both fail)"),
            Column("engines_agree_strict", "bool", (), "", "",
                   "pybullet's and MuJoCo's strict-profile flags are equal"),
        ]
    if ROBUSTNESS in features:
        cols.append(Column("robustness", "float32", (), "[0, 1]", "",
                           "share of the seeded small perturbations (wrist shift, object mass) under which the grasp "
                           "still passes pybullet's reference test; NaN where not computed (grasps that fail the "
                           "unperturbed test)"))
    if DEXGRASPBENCH in features:
        cols.append(Column("success_dexgraspbench", "bool", (), "", "",
                           "passed DexGraspBench's force-closure test (BODex's benchmark protocol, in MuJoCo: "
                           "0.1 kg object, 10 x mass N along six axes for 2 s each, friction 0.6, under 5 cm and "
                           "15 degrees from the initial pose)"))
    return cols


def optional_grasp_values(ff: FilteredFile) -> dict[str, np.ndarray]:
    """The values of :func:`optional_grasp_columns` that filtered file ``ff`` has, (G,) each."""
    out: dict[str, np.ndarray] = {}
    flags = engine_flags(ff.success, ff.success_strict, ff.extras)
    if flags is not None:
        out.update(success_mujoco=flags["mujoco"], success_strict_mujoco=flags["mujoco_strict"],
                   engines_agree=flags["pybullet"] == flags["mujoco"],
                   engines_agree_strict=flags["pybullet_strict"] == flags["mujoco_strict"])
    if "robustness" in ff.extras:
        out["robustness"] = np.asarray(ff.extras["robustness"], np.float32)
    if "dexgraspbench/success" in ff.extras:
        out["success_dexgraspbench"] = np.asarray(ff.extras["dexgraspbench/success"], bool)
    return out


def grasp_columns(energy_terms: Sequence[str] = (), features: Sequence[str] = ()) -> list[Column]:
    """The columns of a hand's config; ``D`` is the hand's number of actuated joints, ``K`` of force phases;
    ``features``: the optional columns' groups its filtered files have (:data:`OPTIONAL_FEATURES`)."""
    obj = "object frame"
    cols = [
        Column("object_id", "string", (), "", "", "the object (joins the `objects` and `contacts` configs)"),
        Column("split", "string", (), "", "", "`train` or `test`: the object's split in the object list"),
        Column("hand", "string", (), "", "", "the hand's name (this config's name)"),
        Column("grasp_index", "int64", (), "", "", "row of the grasp in `results/filtered/{hand}/{object}.h5`"),
        Column("joint_names", "string", ("D",), "", "", "the hand's actuated joints, in the order of `q`"),
        Column("wrist_pos", "float32", (3,), "m", obj,
               "position of the wrist frame (the hand model's root link) in the object frame"),
        Column("wrist_quat_wxyz", "float32", (4,), "", obj,
               "orientation of the wrist frame in the object frame, unit quaternion (w, x, y, z)"),
        Column("q", "float32", ("D",), "rad (m for prismatic joints)", "joint space",
               "the grasp's joint values (optimised), in `joint_names` order"),
        Column("q_after_close", "float32", ("D",), "rad (m for prismatic joints)", "joint space",
               "joint values measured in the simulator after the closing phase"),
        Column("energy", "float32", (), "", "", "total weighted energy of the grasp after optimisation (lower is better)"),
        *[energy_column(t) for t in energy_terms],
        Column("contact_index", "int64", (), "", "",
               "the human contact map the grasp was optimised for (`map_index` in the `contacts` config)"),
        Column("init_index", "int64", (), "", "", "the initial wrist pose the optimisation started from"),
        Column("success", "bool", (), "", "", "passed the physics test (object displacement under the threshold in every force phase)"),
        Column("success_strict", "bool", (), "", "", "passed the strict profile of the physics test (lower friction, larger force)"),
        Column("displacement_m", "float32", ("K",), "m", "",
               "how far the object moved in each force phase of the physics test (phases in the card's order, "
               "by default " + ", ".join(FORCE_PHASES) + "); NaN for phases not simulated (the test stops at the "
               "first failing phase, and grasps that penetrate too deeply are not simulated)"),
        Column("penetration_m", "float32", (), "m", "", "deepest penetration of the hand into the object at the grasp pose, before simulation"),
        Column("failure_reason", "string", (), "", "", "why the physics test failed (empty when it succeeded)"),
        *optional_grasp_columns(features),
    ]
    return cols


# ----------------------------------------------------------------------------- objects


def object_columns() -> list[Column]:
    """The ``objects`` config; ``N`` is the number of surface points per object."""
    return [
        Column("object_id", "string", (), "", "", "the object"),
        Column("split", "string", (), "", "", "`train` or `test`"),
        Column("source_path", "string", (), "", "", "the source mesh as written in the object list"),
        Column("unit_scale", "float64", (), "m per source unit", "",
               "factor that turned the source mesh's units into metres (unit factor x scale)"),
        Column("center", "float64", (3,), "m", "scaled source frame",
               "point subtracted from the scaled source mesh: object frame = source x unit_scale - center"),
        Column("points", "float32", ("N", 3), "m", "object frame", "surface points (farthest-point sampled)"),
        Column("normals", "float32", ("N", 3), "", "object frame", "outward unit normals at `points`"),
        Column("mass", "float64", (), "kg", "", "mass used by the simulator (volume x density)"),
        Column("volume", "float64", (), "m^3", "", "volume of the watertight mesh"),
        Column("bbox_extent", "float64", (3,), "m", "object frame", "extent of the axis-aligned bounding box"),
    ]


# ----------------------------------------------------------------------------- contacts


def contact_columns(hands: Sequence[str]) -> list[Column]:
    """The ``contacts`` config; ``N`` points, ``B_{hand}`` the hand's robot parts."""
    cols = [
        Column("object_id", "string", (), "", "", "the object"),
        Column("split", "string", (), "", "", "`train` or `test`"),
        Column("map_index", "int64", (), "", "", "index of the human contact map (grasps' `contact_index`)"),
        Column("contact", "float32", ("N",), "[0, 1]", "per object point",
               "human-like contact map C^h sampled from the contact model, at the object's `points`"),
        Column("part", "float32", ("N", len(HUMAN_PARTS)), "probability", "per object point",
               "human part map P^h: a distribution over the 16 human hand parts (order in the card) at each point"),
    ]
    for h in hands:
        cols.append(Column(f"aligned_contact_{h}", "float32", ("N",), "[0, 1]", "per object point",
                           f"robot contact map C^r of `{h}` after topological merging of map `map_index`"))
        cols.append(Column(f"aligned_part_{h}", "float32", ("N", f"B_{h}"), "weight", "per object point",
                           f"robot part map P^r of `{h}` over its robot parts (order in the card)"))
    return cols


def columns_for(kind: str, *, energy_terms: Sequence[str] = (), hands: Sequence[str] = (),
                features: Sequence[str] = ()) -> list[Column]:
    if kind == GRASPS:
        return grasp_columns(energy_terms, features)
    if kind == OBJECTS:
        return object_columns()
    if kind == CONTACTS:
        return contact_columns(hands)
    raise ValueError(kind)


def features_for(columns: Sequence[Column], sizes: dict[str, int]):
    """``datasets.Features`` of a config, in column order."""
    from datasets import Features

    return Features({c.name: c.feature(sizes) for c in columns})


def arrow_leaf_and_shape(arrow_type) -> tuple[str, tuple[int, ...]]:
    """``fixed_size_list<fixed_size_list<float>[3]>[N]`` -> (``float32``, (N, 3)); variable lists give -1."""
    import pyarrow as pa

    shape = []
    t = arrow_type
    while pa.types.is_list(t) or pa.types.is_fixed_size_list(t) or pa.types.is_large_list(t):
        shape.append(t.list_size if pa.types.is_fixed_size_list(t) else -1)
        t = t.value_type
    names = {
        pa.float32(): "float32", pa.float64(): "float64", pa.int64(): "int64", pa.bool_(): "bool",
        pa.string(): "string", pa.large_string(): "string", pa.int32(): "int32", pa.float16(): "float16",
    }
    return names.get(t, str(t)), tuple(shape)
