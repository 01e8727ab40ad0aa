"""``results/grasps/{hand}/{object}.h5``: the optimised grasps of one hand on one object.

Contract (DESIGN.md): ``wrist_pos (G,3)``, ``wrist_quat_wxyz (G,4)``, ``q (G,D)``,
``energy (G)``, ``energy_terms/{name} (G)``, ``contact_index (G)``, ``init_index (G)``;
attribute ``joint_names``. Also written: the aligned robot maps
``aligned/contact (K,N)`` and ``aligned/part (K,N,Bp)`` (attribute ``part_names``),
the initial poses ``init/wrist_pos (M,3)``, ``init/wrist_quat_wxyz (M,4)``,
``init/q (M,D)``, the energy curves ``history/energy_mean (I,K)`` and
``history/energy_min (I,K)``, ``all_energy (K,M)``, with ``selection: quality`` the
kept grasps' pre-simulation tests ``quality/penetration_m``, ``quality/links_in_contact``,
``quality/closure_margin`` and ``quality/force_closure`` (G), and attributes ``hand``,
``object_id``, ``seed``, ``config`` (JSON), ``cedex_version``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from ..errors import InputError
from .h5 import open_for_write, read_attr, write_attrs, write_dataset

GRASP_DATASETS = ("wrist_pos", "wrist_quat_wxyz", "q", "energy", "contact_index", "init_index")


@dataclass
class GraspFile:
    """The arrays of a grasps file (numpy) and its attributes."""

    wrist_pos: np.ndarray
    wrist_quat_wxyz: np.ndarray
    q: np.ndarray
    energy: np.ndarray
    energy_terms: dict[str, np.ndarray]
    contact_index: np.ndarray
    init_index: np.ndarray
    joint_names: list[str]
    attrs: dict
    groups: dict[str, dict[str, np.ndarray]]

    @property
    def count(self) -> int:
        return int(self.wrist_pos.shape[0])


def write_grasps(path: str | Path, result, *, hand: str, object_id: str, joint_names, part_names,
                 aligned_contact: np.ndarray, aligned_part: np.ndarray, config: dict, seed: int) -> Path:
    """Write a :class:`~cedex.optimize.optimizer.GraspResult` atomically, with deterministic bytes."""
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


def read_grasps(path: str | Path) -> GraspFile:
    """Read a grasps file, checking the contract's datasets and their shapes."""
    path = Path(path)
    if not path.exists():
        raise InputError(path, None, "an existing grasps file", "no such file")
    with h5py.File(path, "r") as f:
        for name in GRASP_DATASETS:
            if name not in f:
                raise InputError(path, name, "a dataset", "missing")
        if "joint_names" not in f.attrs:
            raise InputError(path, "joint_names", "an attribute", "missing")
        arrays = {n: np.asarray(f[n]) for n in GRASP_DATASETS}
        G = arrays["wrist_pos"].shape[0]
        joint_names = list(read_attr(f, "joint_names"))
        want = {"wrist_pos": (G, 3), "wrist_quat_wxyz": (G, 4), "q": (G, len(joint_names)), "energy": (G,),
                "contact_index": (G,), "init_index": (G,)}
        for n, shape in want.items():
            if arrays[n].shape != shape:
                raise InputError(path, n, f"shape {shape}", arrays[n].shape)
        terms = {k: np.asarray(v) for k, v in f["energy_terms"].items()} if "energy_terms" in f else {}
        groups = {}
        for g in ("aligned", "init", "history", "quality"):
            if g in f:
                groups[g] = {k: np.asarray(v) for k, v in f[g].items()}
                groups[g].update({f"@{k}": read_attr(f[g], k) for k in f[g].attrs})
        if "all_energy" in f:
            groups["all_energy"] = {"all_energy": np.asarray(f["all_energy"])}
        attrs = {k: read_attr(f, k) for k in f.attrs}
    return GraspFile(energy_terms=terms, joint_names=joint_names, attrs=attrs, groups=groups, **arrays)
