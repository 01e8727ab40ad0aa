"""``results/grasps/{hand}/{object}.h5``: the optimised grasps of one hand on one object.

Contract (docs/design.md): ``wrist_pos (G,3)``, ``wrist_quat_wxyz (G,4)``, ``q (G,D)``,
``energy (G)``, ``energy_terms/{name} (G)``, ``contact_index (G)``, ``init_index (G)``;
attribute ``joint_names``. Also written: the aligned robot maps
``aligned/contact (K,N)`` and ``aligned/part (K,N,Bp)`` (attribute ``part_names``),
the initial poses ``init/wrist_pos (M,3)``, ``init/wrist_quat_wxyz (M,4)``,
``init/q (M,D)``, the energy curves ``history/energy_mean (I,K)`` and
``history/energy_min (I,K)``, ``all_energy (K,M)``, with ``selection: quality`` the
kept grasps' pre-simulation tests ``quality/penetration_m``, ``quality/links_in_contact`` (rigid bodies),
``quality/closure_margin``, ``quality/force_closure`` and ``quality/untouched_parts`` (G; mapped
parts away from the object), ``quality/rejected_per_map`` (K; candidates the mapped-part rule
rejected), and attributes ``hand``,
``object_id``, ``seed``, ``config`` (JSON), ``cedex_version``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from .h5 import open_for_write, read_attr, write_attrs, write_dataset
from .h5read import check_finite, check_key, open_h5, read_array

GRASP_DATASETS = ("wrist_pos", "wrist_quat_wxyz", "q", "energy", "contact_index", "init_index")


@dataclass
class Grasps:
    """The grasp record of docs/design.md's contract: G grasps in the object frame, numpy arrays.

    The one description of these fields: the optimiser's result (:class:`cedex.optimize.optimizer.GraspResult`)
    and a grasps file read back (:class:`GraspFile`, inside :class:`cedex.io.filtered.FilteredFile` too) extend it.
    """

    wrist_pos: np.ndarray  # (G, 3)
    wrist_quat_wxyz: np.ndarray  # (G, 4)
    q: np.ndarray  # (G, D), the hand spec's joint order
    energy: np.ndarray  # (G,)
    energy_terms: dict[str, np.ndarray]  # name -> (G,), unweighted
    contact_index: np.ndarray  # (G,) the contact map of each grasp
    init_index: np.ndarray  # (G,) its initial pose

    @property
    def count(self) -> int:
        return int(self.wrist_pos.shape[0])


@dataclass
class GraspFile(Grasps):
    """A grasps file read back: the record, its joints, attributes and groups (``aligned``, ``init``,
    ``history``, ``quality``, ``all_energy``; ``@name`` entries hold a group's attributes)."""

    joint_names: list[str]
    attrs: dict
    groups: dict[str, dict[str, np.ndarray]]


def write_grasps(path: str | Path, result, *, hand: str, object_id: str, joint_names, part_names,
                 aligned_contact: np.ndarray, aligned_part: np.ndarray, config: dict, seed: int) -> Path:
    """Write a :class:`~cedex.optimize.optimizer.GraspResult` (a :class:`Grasps` with the optimiser's initial
    poses, energy curves and quality tests) atomically, with deterministic bytes."""
    from .. import __version__

    f32, i64 = np.float32, np.int64
    with open_for_write(path) as f:
        write_dataset(f, "wrist_pos", result.wrist_pos.astype(f32))
        write_dataset(f, "wrist_quat_wxyz", result.wrist_quat_wxyz.astype(f32))
        write_dataset(f, "q", result.q.astype(f32))
        write_dataset(f, "energy", result.energy.astype(f32))
        for name, v in result.energy_terms.items():
            write_dataset(f, f"energy_terms/{name}", v.astype(f32))
        write_dataset(f, "contact_index", result.contact_index.astype(i64))
        write_dataset(f, "init_index", result.init_index.astype(i64))
        write_dataset(f, "aligned/contact", aligned_contact.astype(f32))
        write_dataset(f, "aligned/part", aligned_part.astype(f32))
        write_attrs(f["aligned"], {"part_names": list(part_names)})
        write_dataset(f, "init/wrist_pos", result.init_wrist_pos.astype(f32))
        write_dataset(f, "init/wrist_quat_wxyz", result.init_wrist_quat_wxyz.astype(f32))
        write_dataset(f, "init/q", result.init_q.astype(f32))
        write_dataset(f, "history/energy_mean", result.energy_history.astype(f32))
        write_dataset(f, "history/energy_min", result.energy_history_min.astype(f32))
        write_dataset(f, "all_energy", result.all_energy.astype(f32))
        for name, v in (getattr(result, "extra", None) or {}).get("quality", {}).items():
            write_dataset(f, f"quality/{name}", v.astype(f32) if v.dtype.kind == "f" else v)
        write_attrs(f, {
            "joint_names": list(joint_names),
            "hand": hand,
            "object_id": object_id,
            "seed": int(seed),
            "config": json.dumps(config, sort_keys=True),
            "cedex_version": __version__,
        })
    return Path(path)


@dataclass(frozen=True)
class GraspKeys:
    """What a grasps file must fit: the hand (name, joints in order, parts) and the object given."""

    hand: str | None = None
    joint_names: tuple[str, ...] | None = None
    n_parts: int | None = None
    object_id: str | None = None
    given: str = "the hand given"  # where the hand comes from, for messages

    @classmethod
    def of(cls, model, object_id: str | None = None) -> "GraspKeys":
        """The keys of a :class:`~cedex.hands.model.HandModel` (and an object id)."""
        return cls(model.name, tuple(model.joint_names), len(model.part_names), object_id)


def _check_keys(path: Path, keys: GraspKeys, joint_names: list[str], attrs: dict, groups: dict) -> None:
    check_key(path, "hand", attrs.get("hand"), keys.hand, keys.given)
    check_key(path, "object_id", attrs.get("object_id"), keys.object_id, "the object file's id")
    if keys.joint_names is not None and tuple(joint_names) != tuple(keys.joint_names):
        raise InputError(path, "joint_names", f"the joints of hand '{keys.hand}' in its order {list(keys.joint_names)}",
                         joint_names)
    aligned = groups.get("aligned", {}).get("part")
    if keys.n_parts is not None and aligned is not None and (aligned.ndim != 3 or aligned.shape[2] != keys.n_parts):
        raise InputError(path, "aligned/part", f"shape (K, N, {keys.n_parts}): one column per part of hand "
                         f"'{keys.hand}'", aligned.shape)


def _check_values(path: Path, arrays: dict, terms: dict, groups: dict) -> None:
    """Finite poses and energies, unit quaternions, indices into the maps and initial poses."""
    for n in ("wrist_pos", "wrist_quat_wxyz", "q", "energy"):
        check_finite(path, n, arrays[n], "grasp")
    for n, v in terms.items():
        check_finite(path, f"energy_terms/{n}", v, "grasp")
    norms = np.linalg.norm(arrays["wrist_quat_wxyz"].astype(np.float64), axis=1)
    if norms.size and np.max(np.abs(norms - 1.0)) > 1e-3:
        g = int(np.argmax(np.abs(norms - 1.0)))
        raise InputError(path, "wrist_quat_wxyz", "unit quaternions (w, x, y, z)", f"norm {norms[g]:.4g} in grasp {g}")
    for n, group, rows in (("contact_index", "aligned", "contact"), ("init_index", "init", "q")):
        ref = groups.get(group, {}).get(rows)
        idx = arrays[n]
        if idx.dtype.kind not in "iu":
            raise InputError(path, n, "integer indices", str(idx.dtype))
        hi = ref.shape[0] if ref is not None else None
        if idx.size and (idx.min() < 0 or (hi is not None and idx.max() >= hi)):
            raise InputError(path, n, f"indices in [0, {hi}) (rows of {group}/{rows})", f"[{idx.min()}, {idx.max()}]")
    aligned = groups.get("aligned", {})
    for n in ("contact", "part"):
        if n in aligned:
            check_finite(path, f"aligned/{n}", aligned[n])


def read_grasps(path: str | Path, keys: GraspKeys | None = None) -> GraspFile:
    """Read a grasps file, checking the contract: datasets, shapes, finite values, and ``keys`` (the hand
    and object it must belong to). Zero grasps (G = 0) is a valid file."""
    path = Path(path)
    with open_h5(path, "grasps") as f:
        if "joint_names" not in f.attrs:
            raise InputError(path, "joint_names", "an attribute", "missing")
        arrays = {n: read_array(path, f, n) for n in GRASP_DATASETS}
        G = arrays["wrist_pos"].shape[0] if arrays["wrist_pos"].ndim else -1
        joint_names = list(read_attr(f, "joint_names"))
        want = {"wrist_pos": (G, 3), "wrist_quat_wxyz": (G, 4), "q": (G, len(joint_names)), "energy": (G,),
                "contact_index": (G,), "init_index": (G,)}
        for n, shape in want.items():
            if arrays[n].shape != shape:
                raise InputError(path, n, f"shape {shape} (G = {G} grasps, D = {len(joint_names)} joint_names)",
                                 arrays[n].shape)
        terms = {k: read_array(path, f["energy_terms"], k) for k in f["energy_terms"]} if "energy_terms" in f else {}
        groups = {}
        for g in ("aligned", "init", "history", "quality"):
            if g in f:
                groups[g] = {k: read_array(path, f[g], k, "fbiuSO") for k in f[g]}
                groups[g].update({f"@{k}": read_attr(f[g], k) for k in f[g].attrs})
        if "all_energy" in f:
            groups["all_energy"] = {"all_energy": read_array(path, f, "all_energy")}
        attrs = {k: read_attr(f, k) for k in f.attrs}
    _check_values(path, arrays, terms, groups)
    _check_keys(path, keys or GraspKeys(), joint_names, attrs, groups)
    return GraspFile(energy_terms=terms, joint_names=joint_names, attrs=attrs, groups=groups, **arrays)
