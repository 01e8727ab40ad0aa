"""The corpus of bad inputs: each case derives one bad input from the valid files and names the
command that reads it, the file its message must name and the field (or phrase) it must name.

A case's verdict (:func:`verdict`) is one of ``accepted`` (exit 0: the bad input went through),
``traceback`` (an exception escaped the command), ``unnamed`` (refused, but the message lacks the
file or the field) and ``good``.
"""

from __future__ import annotations

import contextlib
import functools
import io
import logging
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import h5py
import numpy as np
import yaml

from .valid import GRIPPER2, REPO, Valid

FAST_OPTIMIZE = ["--set", "iterations=1", "--set", "n_init=1", "--set", "top_k=1", "--set", "penetration_iterations=1",
                 "--no-progress"]
FAST_FILTER = ["--no-progress", "--set", "close_duration=0.1", "--set", "force_duration=0.05"]
NOT_HDF5 = "not a readable HDF5 file"


@dataclass(frozen=True)
class Bad:
    """What a case built: the command (``cedex`` arguments, or a full command line with ``snakemake``)
    and the strings its message must contain (the file, then the field or phrase)."""

    argv: list[str]
    file: str
    field: str
    snakemake: bool = False


@dataclass(frozen=True)
class Case:
    category: str
    name: str
    build: Callable[[Path, Valid], Bad]

    @property
    def id(self) -> str:
        return f"{self.category}-{self.name}"


# ----------------------------------------------------------------------------- helpers
def copy_h5(src: Path, dst: Path, edit: Callable[[h5py.File], None]) -> Path:
    """``dst``: a copy of ``src`` with ``edit`` applied to it (opened read-write)."""
    shutil.copy2(src, dst)
    with h5py.File(dst, "r+") as f:
        edit(f)
    return dst


def replace(f: h5py.File, name: str, value) -> None:
    """Replace dataset ``name`` by ``value`` (any shape or dtype)."""
    attrs = dict(f[name].attrs)
    del f[name]
    f.create_dataset(name, data=value)
    for k, v in attrs.items():
        f[name].attrs[k] = v


def modify(name: str, fn: Callable[[np.ndarray], np.ndarray]) -> Callable[[h5py.File], None]:
    return lambda f: replace(f, name, fn(np.array(f[name])))


def set_item(name: str, index, value) -> Callable[[h5py.File], None]:
    def fn(a):
        a = a.astype(np.float32) if a.dtype.kind == "f" else a
        a[index] = value
        return a

    return modify(name, fn)


def set_attr(name: str, value) -> Callable[[h5py.File], None]:
    def edit(f):
        f.attrs[name] = value

    return edit


def del_item(name: str) -> Callable[[h5py.File], None]:
    def edit(f):
        if name in f:
            del f[name]
        else:
            del f.attrs[name]

    return edit


def truncated(src: Path, dst: Path) -> Path:
    data = src.read_bytes()
    dst.write_bytes(data[: len(data) // 2])
    return dst


def text_file(dst: Path) -> Path:
    dst.write_text("object_id\tpath\n")
    return dst


# ----------------------------------------------------------------------------- the stages' commands
def optimize_argv(v: Valid, obj: Path | None = None, contacts: Path | None = None, tmp: Path | None = None,
                  extra: list[str] | None = None) -> list[str]:
    return ["optimize", "--hand", str(v.hand), "--object", str(obj or v.object), "--contacts",
            str(contacts or v.contacts), "--out", str((tmp or v.root) / "out_grasps.h5"), *FAST_OPTIMIZE, *(extra or [])]


def filter_argv(v: Valid, grasps: Path | None = None, tmp: Path | None = None, hand: str | None = None,
                obj: Path | None = None, extra: list[str] | None = None) -> list[str]:
    return ["filter", "--hand", hand or str(v.hand), "--grasps", str(grasps or v.grasps), "--object", str(obj or v.object),
            "--out", str((tmp or v.root) / "out_filtered.h5"), *FAST_FILTER, *(extra or [])]


def stats_argv(filtered: Path, tmp: Path, hand: str = "gripper2") -> list[str]:
    return ["stats", "hand", "--hand", hand, "--out", str(tmp / "stats.json"), str(filtered)]


def h5_cases(category: str, source: str, argv: Callable[[Valid, Path, Path], list[str]],
             edits: dict[str, tuple[Callable[[h5py.File], None], str]]) -> list[Case]:
    """Truncated, not HDF5 and one case per ``edits`` entry (name -> (edit, field)) of the valid file ``source``."""
    def trunc(tmp, v):
        p = truncated(getattr(v, source), tmp / f"{source}.h5")
        return Bad(argv(v, p, tmp), str(p), NOT_HDF5)

    def text(tmp, v):
        p = text_file(tmp / f"{source}.h5")
        return Bad(argv(v, p, tmp), str(p), NOT_HDF5)

    def empty(tmp, v):
        p = tmp / f"{source}.h5"
        p.write_bytes(b"")
        return Bad(argv(v, p, tmp), str(p), NOT_HDF5)

    def edited(edit, field):
        def b(tmp, v):
            p = copy_h5(getattr(v, source), tmp / f"{source}.h5", edit)
            return Bad(argv(v, p, tmp), str(p), field)
        return b

    cases = [Case(category, "truncated", trunc), Case(category, "not-hdf5", text), Case(category, "empty", empty)]
    cases += [Case(category, name, edited(e, field)) for name, (e, field) in edits.items()]
    return cases


OBJECT_EDITS = {
    "no-points": (del_item("points"), "points"),
    "nan-points": (set_item("points", (3, 1), np.nan), "points"),
    "inf-normals": (set_item("normals", (0, 0), np.inf), "normals"),
    "points-2d": (modify("points", lambda a: a[:, :2]), "points"),
    "nan-sdf": (set_item("sdf/values", (1, 1, 1), np.nan), "sdf/values"),
    "no-mass": (del_item("mass"), "mass"),
    "negative-mass": (set_attr("mass", -1.0), "mass"),
}
CONTACT_EDITS = {
    "no-contact": (del_item("contact"), "contact"),
    "wrong-n": (modify("contact", lambda a: a[:, :-1]), "contact"),
    "nan-contact": (set_item("contact", (0, 5), np.nan), "contact"),
    "above-one": (set_item("contact", (1, 5), 1.5), "contact"),
    "negative": (set_item("contact", (1, 5), -0.5), "contact"),
    "nan-part": (set_item("part", (0, 5, 0), np.nan), "part"),
    "negative-part": (set_item("part", (0, 5, 0), -1.0), "part"),
    "part-shape": (modify("part", lambda a: a[..., :5]), "part"),
    "all-zero-map": (set_item("contact", 1, 0.0), "contact"),
    "no-maps": (lambda f: (replace(f, "contact", np.zeros((0, f["contact"].shape[1]), np.float32)),
                           replace(f, "part", np.zeros((0,) + f["part"].shape[1:], np.float32))), "contact"),
    "other-object": (set_attr("object_id", "sphere_m"), "object_id"),
    "unknown-part-name": (lambda f: f.attrs.__setitem__("part_names", np.array(["palm", "claw"] + ["index_distal"] * 14,
                                                                                  dtype=h5py.string_dtype())), "part_names"),
    "index-out-of-range": (lambda f: replace(f, "part", np.full(f["contact"].shape, 99, np.int64)), "part"),
    "string-contact": (lambda f: replace(f, "contact", np.array([["a"] * f["contact"].shape[1]] * 2, dtype="S1")), "contact"),
}
HUMAN_EDITS = {
    "format": (set_attr("format", "something.else"), "format"),
    "nan-contact": (set_item("contact", (0, 3), np.nan), "contact"),
    "above-one": (set_item("contact", (0, 3), 2.0), "contact"),
    "part-index": (set_item("part", (0, 3), 40), "part"),
    "points-2d": (modify("points", lambda a: a[:, :2]), "points"),
    "nan-points": (set_item("points", (0, 0), np.nan), "points"),
    "normals-not-unit": (modify("normals", lambda a: a * 3.0), "normals"),
    "no-part-names": (del_item("part_names"), "part_names"),
    "wrong-n": (modify("contact", lambda a: a[:, :-2]), "contact"),
    "all-zero-map": (set_item("contact", 0, 0.0), "contact"),
}
GRASP_EDITS = {
    "no-q": (del_item("q"), "q"),
    "q-width": (modify("q", lambda a: np.concatenate([a, a[:, :1]], 1)), "q"),
    "nan-wrist": (set_item("wrist_pos", (0, 0), np.nan), "wrist_pos"),
    "inf-q": (set_item("q", (1, 0), np.inf), "q"),
    "zero-quat": (set_item("wrist_quat_wxyz", 0, 0.0), "wrist_quat_wxyz"),
    "nan-energy": (set_item("energy", 0, np.nan), "energy"),
    "other-hand": (set_attr("hand", "allegro"), "hand"),
    "other-object": (set_attr("object_id", "sphere_m"), "object_id"),
    "joint-names": (set_attr("joint_names", np.array(["a", "b", "c"], dtype=h5py.string_dtype())), "joint_names"),
    "contact-index": (set_item("contact_index", 0, 7), "contact_index"),
    "aligned-parts": (modify("aligned/part", lambda a: a[..., :2]), "aligned/part"),
}
FILTERED_EDITS = {
    "no-success": (del_item("success"), "success"),
    "success-length": (modify("success", lambda a: a[:1]), "success"),
    "nan-penetration": (set_item("penetration_m", 0, np.nan), "penetration_m"),
    "reasons-length": (modify("failure_reason", lambda a: a[:1]), "failure_reason"),
    "nan-q": (set_item("q", (0, 0), np.nan), "q"),
    "displacement-cols": (modify("displacement_m", lambda a: a[:, :3]), "displacement_m"),
}


def _other_hand_filtered(tmp: Path, v: Valid) -> Bad:
    """Two filtered files given to one hand's stats, the second of another hand."""
    first = shutil.copy2(v.filtered, tmp / "a_filtered.h5")
    def other(f):
        f.attrs.update({"hand": "allegro", "object_id": "cube_m", "filter_object_id": "cube_m"})

    p = copy_h5(v.filtered, tmp / "b_other.h5", other)
    argv = stats_argv(Path(first), tmp)
    return Bad([*argv, str(p)], str(p), "hand")


def _stage_cases() -> list[Case]:
    cases = h5_cases("object", "object", lambda v, p, t: optimize_argv(v, obj=p, tmp=t), OBJECT_EDITS)
    cases += h5_cases("contacts", "contacts", lambda v, p, t: optimize_argv(v, contacts=p, tmp=t), CONTACT_EDITS)
    cases += h5_cases("human", "human", lambda v, p, t: ["human", "evaluate", str(p)], HUMAN_EDITS)
    cases += h5_cases("grasps", "grasps", lambda v, p, t: filter_argv(v, grasps=p, tmp=t), GRASP_EDITS)
    cases += h5_cases("filtered", "filtered", lambda v, p, t: stats_argv(p, t), FILTERED_EDITS)
    cases.append(Case("filtered", "other-hand", _other_hand_filtered))
    return cases


# ----------------------------------------------------------------------------- hand specs and models
def _gripper() -> dict:
    return yaml.safe_load(GRIPPER2.read_text())


def _spec_case(name: str, change: Callable[[dict], None], field: str) -> Case:
    def b(tmp, v):
        data = _gripper()
        change(data)
        p = tmp / "hand.yaml"
        p.write_text(yaml.safe_dump(data, sort_keys=False))
        return Bad(["hands", "check", str(p)], str(p), field)
    return Case("hand-spec", name, b)


def _set(path: str, value) -> Callable[[dict], None]:
    def change(d):
        node = d
        keys = [int(k) if k.isdigit() else k for k in path.split(".")]
        for k in keys[:-1]:
            node = node[k]
        node[keys[-1]] = value
    return change


def _text_case(category: str, filename: str, command: tuple[str, ...], name: str, text: str, field: str) -> Case:
    """A bad text file ``filename`` given as the last argument of ``cedex command``."""
    def b(tmp, v):
        p = tmp / filename
        p.write_text(text)
        return Bad([*command, str(p)], str(p), field)
    return Case(category, name, b)


_spec_text_case = functools.partial(_text_case, "hand-spec", "hand.yaml", ("hands", "check"))


URDF = """<?xml version="1.0"?>
<robot name="r">
  <link name="base"><collision><geometry><box size="0.05 0.05 0.02"/></geometry></collision>{visual}</link>
  <link name="f1"><collision><geometry><box size="0.01 0.01 0.04"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="f1"/><axis xyz="{axis}"/>
    <limit lower="{lower}" upper="{upper}" effort="1" velocity="1"/></joint>
</robot>
"""
URDF_SPEC = {"name": "r", "model": {"urdf": "r.urdf"}, "wrist_link": "base",
             "palm": {"center": [0, 0, 0.01], "approach": [0, 0, 1]},
             "parts": [{"name": "palm", "links": ["base"], "human": ["palm"]},
                       {"name": "finger", "links": ["f1"], "human": ["index_distal"]}]}


def _urdf_case(name: str, field: str, text: str | None = None, **kw) -> Case:
    def b(tmp, v):
        fmt = {"visual": "", "axis": "0 1 0", "lower": "0", "upper": "1", **kw}
        urdf = tmp / "r.urdf"
        urdf.write_text(text if text is not None else URDF.format(**fmt))
        spec = tmp / "r.yaml"
        spec.write_text(yaml.safe_dump(URDF_SPEC))
        return Bad(["hands", "check", str(spec)], str(urdf), field)
    return Case("urdf", name, b)


MJCF = """<mujoco model="m"><worldbody><body name="palm"><geom type="box" size="0.04 0.015 0.01"/>
<body name="f1" pos="0 0 0.02"><joint name="j1" type="hinge" axis="0 1 0" range="{range}"/>
<geom type="capsule" fromto="0 0 0 0 0 0.04" size="0.009"/></body></body></worldbody></mujoco>"""
MJCF_SPEC = {"name": "m", "model": {"mjcf": "m.xml"}, "wrist_link": "palm",
             "palm": {"center": [0, 0, 0.01], "approach": [0, 0, 1]},
             "parts": [{"name": "palm", "links": ["palm"], "human": ["palm"]},
                       {"name": "f1", "links": ["f1"], "human": ["index_distal"]}]}


def _mjcf_case(name: str, field: str, text: str | None = None, range: str = "0 1") -> Case:
    def b(tmp, v):
        xml = tmp / "m.xml"
        xml.write_text(text if text is not None else MJCF.format(range=range))
        spec = tmp / "m.yaml"
        spec.write_text(yaml.safe_dump(MJCF_SPEC))
        return Bad(["hands", "check", str(spec)], str(xml), field)
    return Case("mjcf", name, b)


def _hand_cases() -> list[Case]:
    builtin_joint = "model.builtin.joints.0"
    cases = [
        _spec_case("misspelt-part-link", _set("parts.1.links.1", "left_distl"), "parts[1].links[1]"),
        _spec_case("wrist-link", _set("wrist_link", "plam"), "wrist_link"),
        _spec_case("unknown-key", _set("colour", "red"), "colour"),
        _spec_case("spacing-type", _set("surface.spacing", "fine"), "surface.spacing"),
        _spec_case("spacing-negative", _set("surface.spacing", -0.01), "surface.spacing"),
        _spec_case("limit-inverted", _set(f"{builtin_joint}.limit", [1.2, -0.5]), "joints[0].limit"),
        _spec_case("limit-nan", _set(f"{builtin_joint}.limit", [float("nan"), 1.0]), "joints[0].limit"),
        _spec_case("limit-degenerate", _set(f"{builtin_joint}.limit", [0.5, 0.5]), "joint 'left_base' limit"),
        _spec_case("human-part", _set("parts.0.human", ["pinky_tip"]), "parts[0].human"),
        _spec_case("approach-zero", _set("palm.approach", [0, 0, 0]), "palm.approach"),
        _spec_text_case("yaml-syntax", "name: x\nmodel: [a, b\nparts: 3\n", "line"),
        _spec_text_case("not-a-mapping", "- a\n- b\n", "a mapping"),
        _urdf_case("limit-inverted", "j1", lower="1", upper="0"),
        _urdf_case("limit-nan", "j1", lower="nan", upper="1"),
        _urdf_case("limit-degenerate", "j1", lower="0.3", upper="0.3"),
        _urdf_case("limit-text", "j1", lower="abc"),
        _urdf_case("axis-zero", "j1", axis="0 0 0"),
        _urdf_case("malformed-xml", "XML", text="<robot><link name='a'></robot>"),
        _urdf_case("root-element", "root element", text="<mujoco/>"),
        _urdf_case("missing-collision-mesh", "collision[0] mesh",
                   text=URDF.format(visual="", axis="0 1 0", lower="0", upper="1").replace(
                       '<box size="0.05 0.05 0.02"/>', '<mesh filename="meshes/none.stl"/>', 1)),
        _mjcf_case("range-inverted", "j1", range="1 0"),
        _mjcf_case("range-text", "range", range="a b"),
        _mjcf_case("malformed-xml", "XML", text="<mujoco><worldbody></mujoco>"),
    ]
    return cases


# ----------------------------------------------------------------------------- meshes and object lists
def _mesh_case(name: str, filename: str, content: bytes | None, field: str, extra: list[str] | None = None) -> Case:
    def b(tmp, v):
        p = tmp / filename
        if content is not None:
            p.write_bytes(content)
        return Bad(["objects", "prepare", str(p), str(tmp / "o.h5"), *(extra or [])], str(p), field)
    return Case("mesh", name, b)


def _mesh_cases() -> list[Case]:
    tri = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n"
    return [
        _mesh_case("empty-obj", "m.obj", b"", "mesh"),
        _mesh_case("garbage-stl", "m.stl", b"\x00\x01garbage" * 5, "mesh"),
        _mesh_case("unknown-format", "m.xyz", tri, "format"),
        _mesh_case("missing", "none.obj", None, "mesh"),
        _mesh_case("nan-vertex", "m.obj", tri.replace(b"v 1 0 0", b"v nan 0 0"), "vertices"),
        _mesh_case("points-only", "m.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\n", "faces"),
        _mesh_case("zero-scale", "m.obj", tri, "scale", ["--scale", "0"]),
    ]


HEADER = "object_id\tpath\tunit\tsplit\n"


_list_case = functools.partial(_text_case, "object-list", "objects.tsv", ("objects", "check-list"))


def _list_cases() -> list[Case]:
    return [
        _list_case("header-only", HEADER, "rows"),
        _list_case("empty", "", "header"),
        _list_case("missing-column", "object_id\tpath\tunit\ncube\tbuiltin:cube_s\tm\n", "split"),
        _list_case("bad-unit", HEADER + "cube\tbuiltin:cube_s\tinch\ttrain\n", "unit"),
        _list_case("bad-split", HEADER + "cube\tbuiltin:cube_s\tm\tval\n", "split"),
        _list_case("duplicate-id", HEADER + "cube\tbuiltin:cube_s\tm\ttrain\ncube\tbuiltin:cube_m\tm\ttest\n", "object_id"),
        _list_case("missing-mesh", HEADER + "mug\tmeshes/mug.obj\tm\ttest\n", "meshes/mug.obj"),
        _list_case("bad-scale", "object_id\tpath\tunit\tsplit\tscale\ncube\tbuiltin:cube_s\tm\ttrain\tbig\n", "scale"),
        _list_case("two-bad-rows", HEADER + "a\tbuiltin:cube_s\tinch\ttrain\nb\tbuiltin:cube_s\tm\tok\n", "row 3"),
    ]


# ----------------------------------------------------------------------------- configs and overrides
def _config_case(name: str, stage: str, text: str, field: str) -> Case:
    def b(tmp, v):
        p = tmp / "cfg.yaml"
        p.write_text(text)
        argv = optimize_argv(v, tmp=tmp, extra=["--config", str(p)]) if stage == "optimize" else \
            filter_argv(v, tmp=tmp, extra=["--config", str(p)])
        return Bad(argv, str(p), field)
    return Case("config", name, b)


def _snakemake_config_case(name: str, change: Callable[[Path], None], field: str) -> Case:
    def b(tmp, v):
        (tmp / "config").mkdir(exist_ok=True)
        cfg = tmp / "config" / "tiny.yaml"
        shutil.copy2(REPO / "config" / "tiny.yaml", cfg)
        shutil.copy2(REPO / "config" / "tiny_objects.tsv", tmp / "config" / "tiny_objects.tsv")
        change(cfg)
        argv = [sys.executable, "-m", "snakemake", "-s", str(REPO / "Snakefile"), "--directory", str(tmp),
                "--configfile", str(cfg), "-n", "all"]
        named = tmp / "config" / "config.yaml" if (tmp / "config" / "config.yaml").exists() else cfg
        return Bad(argv, str(named) if named == cfg else "config/config.yaml", field, snakemake=True)
    return Case("config", name, b)


TINY_HANDS = "hands:\n  - barrett\n  - allegro\n"


def _dag_hand_case(name: str, model: str, field: str, onboard: bool = False, **kw) -> Case:
    """The tiny workflow's dry run with one hand given by a bad URDF (through a spec, or onboarded):
    refused when the DAG is built, before any job, naming the URDF and the field."""
    def b(tmp, v):
        urdf = tmp / "r.urdf"
        urdf.write_text(model.format(**{"visual": "", "axis": "0 1 0", "lower": "0", "upper": "1", **kw}))
        spec = tmp / "r.yaml"
        spec.write_text(yaml.safe_dump(URDF_SPEC))
        hand = urdf if onboard else spec

        def change(cfg):
            text = cfg.read_text()
            assert TINY_HANDS in text
            cfg.write_text(text.replace(TINY_HANDS, f"hands:\n  r: {hand}\n"))
        bad = _snakemake_config_case(name, change, field).build(tmp, v)
        return Bad(bad.argv, str(urdf), field, snakemake=True)
    return Case("workflow-dag", name, b)


FIXED_URDF = URDF.replace('type="revolute"', 'type="fixed"')
MISSING_MESH_URDF = URDF.replace('<box size="0.05 0.05 0.02"/>', '<mesh filename="meshes/none.stl"/>', 1)


def _dag_cases() -> list[Case]:
    def top_k(cfg):
        cfg.write_text(cfg.read_text().replace("top_k: 2", "top_k: 9"))
    cross = _snakemake_config_case("cross-field", top_k, "optimize.top_k")
    return [
        Case("workflow-dag", "cross-field-top-k", cross.build),
        _dag_hand_case("spec-missing-mesh", MISSING_MESH_URDF, "collision[0] mesh"),
        _dag_hand_case("spec-limit-degenerate", URDF, "joint 'j1' limit", lower="0.3", upper="0.3"),
        _dag_hand_case("spec-limit-inverted", URDF, "j1", lower="1", upper="0"),
        _dag_hand_case("onboard-missing-mesh", MISSING_MESH_URDF, "collision[0] mesh", onboard=True),
        _dag_hand_case("onboard-no-movable-joint", FIXED_URDF, "movable joint", onboard=True),
    ]


def _override_case(name: str, stage: str, item: str, field: str) -> Case:
    def b(tmp, v):
        argv = optimize_argv(v, tmp=tmp, extra=["--set", item]) if stage == "optimize" else \
            filter_argv(v, tmp=tmp, extra=["--set", item])
        return Bad(argv, "--set", field)
    return Case("override", name, b)


def _config_cases() -> list[Case]:
    return [
        _config_case("yaml-syntax", "optimize", "optimize:\n  iterations: [1, 2\n  n_init: 3\n", "line"),
        _config_case("unknown-key", "optimize", "optimize:\n  iteratons: 3\n", "optimize.iteratons"),
        _config_case("wrong-type", "optimize", "optimize:\n  n_init: many\n", "n_init"),
        _config_case("not-a-mapping", "optimize", "- 1\n- 2\n", "optimize"),
        _config_case("sim-yaml-syntax", "filter", "sim: {friction: [1\n", "line"),
        _config_case("sim-range", "filter", "sim:\n  solver_iterations: -3\n", "solver_iterations"),
        _text_case("config", "run.yaml", ("config", "check", "--no-default"), "configfile-cross-field",
                   "seed: 0\nobjects: o.tsv\nhands: [barrett]\noptimize:\n  n_init: 2\n  top_k: 5\n", "optimize.top_k"),
        _text_case("config", "run.yaml", ("config", "check", "--no-default"), "configfile-yaml-syntax",
                   "seed: 0\noptimize: {n_init: [4\n", "line 3"),
        _text_case("config", "run.yaml", ("config", "check", "--no-default"), "configfile-schema",
                   "seed: 0\nobjects: o.tsv\nhands: [barrett]\noptimize:\n  iterations: -5\n", "iterations"),
        _snakemake_config_case("snakemake-yaml-syntax", lambda p: (p.parent / "config.yaml").write_text("seed: [1, 2\n"),
                               "line 2"),
        _snakemake_config_case("snakemake-schema", lambda p: p.write_text(p.read_text().replace("seed: 0", "seed: -1")),
                               "seed"),
    ]


OVERRIDES = (  # (case, stage, --set item, the field its message names)
    ("iterations-negative", "optimize", "iterations=-5", "iterations"),
    ("n-init-zero", "optimize", "n_init=0", "n_init"),
    ("weight-negative", "optimize", "weights.spf=-1", "weights.spf"),
    ("unknown-key", "optimize", "iteratons=5", "iteratons"),
    ("lr-text", "optimize", "lr_position=abc", "lr_position"),
    ("no-equals", "optimize", "iterations", "KEY=VALUE"),
    ("alignment", "optimize", "alignment=sideways", "alignment"),
    ("sim-negative", "filter", "solver_iterations=-1", "solver_iterations"),
    ("sim-unknown", "filter", "frcition=1", "frcition"),
)


def all_cases() -> list[Case]:
    return [*_stage_cases(), *_hand_cases(), *_mesh_cases(), *_list_cases(), *_config_cases(), *_dag_cases(), *(_override_case(*row) for row in OVERRIDES)]


# ----------------------------------------------------------------------------- running and judging
@dataclass(frozen=True)
class Outcome:
    code: int | None  # None: an exception escaped
    output: str


def run(bad: Bad, cwd: Path) -> Outcome:
    """Run the command in this process (``cedex``) or as a subprocess (``snakemake``)."""
    if bad.snakemake:
        from ..workflow.conftest import snakemake_env

        p = subprocess.run(bad.argv, cwd=cwd, env=snakemake_env(), capture_output=True, text=True, timeout=300)
        return Outcome(p.returncode, p.stdout + p.stderr)
    from cedex.cli import main

    buf = io.StringIO()
    handler = logging.StreamHandler(buf)
    root = logging.getLogger()
    root.addHandler(handler)
    try:
        with contextlib.redirect_stderr(buf), contextlib.redirect_stdout(buf), contextlib.chdir(cwd):
            try:
                code = main(bad.argv)
            except SystemExit as e:  # argparse
                code = e.code if isinstance(e.code, int) else 1
            except Exception as e:  # noqa: BLE001 - a traceback is what the verdict records
                return Outcome(None, f"{buf.getvalue()}\nTraceback (most recent call last): {type(e).__name__}: {e}")
    finally:
        root.removeHandler(handler)
    return Outcome(code, buf.getvalue())


def verdict(bad: Bad, out: Outcome) -> str:
    if out.code is None or "Traceback (most recent call last)" in out.output:
        return "traceback"
    if out.code == 0:
        return "accepted"
    if bad.file not in out.output or bad.field not in out.output:
        return "unnamed"
    return "good"
