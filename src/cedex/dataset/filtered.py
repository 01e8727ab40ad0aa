"""Reading ``results/filtered/{hand}/{object}.h5`` for the dataset and the audit.

The file's checks and arrays come from :func:`cedex.io.filtered.read_filtered` (the
physics test's own reader). This module flattens them into one record with the
contract's names (docs/design.md: the grasps file's ``wrist_pos``, ``wrist_quat_wxyz``,
``q``, ``energy``, ``energy_terms/*``, ``contact_index``, ``init_index``,
``joint_names``, plus ``success``, ``success_strict``, ``displacement_m (G,K)``,
``q_after_close``, ``penetration_m``, ``failure_reason``), and adds the optional
groups the audit shows: ``aligned/``, ``history/``, ``init/`` (copied from the grasps
file), ``strict/`` and ``trajectory/`` (an object trajectory, when the physics test
records one: ``trajectory/object_pos (G,T,3)``, ``trajectory/time_s (T)``).

Optional columns (:func:`FilteredGrasps.optional_columns`): a file with the ``mujoco/``
group gives ``success_mujoco``, ``success_strict_mujoco`` and the agreement of the two
engines per profile (pybullet's flags are the contract's ``success`` / ``success_strict``,
or ``pybullet/success*`` where ``success_rule`` is not pybullet); a file with
``robustness (G)`` gives ``robustness``; one with the ``dexgraspbench/`` group gives
``success_dexgraspbench``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

from ..errors import InputError
from ..io.h5 import read_attr
from ..io.h5read import open_h5
from .columns import DEXGRASPBENCH, MUJOCO, ROBUSTNESS

OPTIONAL_GROUPS = ("aligned", "history", "init", "strict", "trajectory")
DEFAULT_DIRECTIONS = ("+x", "-x", "+y", "-y", "+z", "-z")


@dataclass
class FilteredGrasps:
    """One filtered file: the contract's arrays (numpy), attributes and optional groups."""

    path: Path
    wrist_pos: np.ndarray  # (G, 3) float32
    wrist_quat_wxyz: np.ndarray  # (G, 4)
    q: np.ndarray  # (G, D)
    energy: np.ndarray  # (G,)
    energy_terms: dict[str, np.ndarray]  # sorted by name
    contact_index: np.ndarray  # (G,) int64
    init_index: np.ndarray  # (G,) int64
    joint_names: list[str]
    success: np.ndarray  # (G,) bool
    success_strict: np.ndarray  # (G,) bool
    displacement_m: np.ndarray  # (G, K) float32; NaN for phases not simulated
    q_after_close: np.ndarray  # (G, D)
    penetration_m: np.ndarray  # (G,)
    failure_reason: list[str]
    attrs: dict = field(default_factory=dict)
    groups: dict[str, dict] = field(default_factory=dict)
    extras: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def count(self) -> int:
        return int(self.wrist_pos.shape[0])

    @property
    def directions(self) -> list[str]:
        """The force phases, in the order of ``displacement_m``'s columns."""
        d = self.attrs.get("directions")
        if d is None:
            return list(DEFAULT_DIRECTIONS[: self.displacement_m.shape[1]])
        return [str(x) for x in (d if isinstance(d, list) else [d])]

    def optional_columns(self) -> dict[str, np.ndarray]:
        """The optional dataset columns this file has (see :func:`.columns.optional_grasp_columns`), (G,) each."""
        from ..io.filtered import engine_flags

        out: dict[str, np.ndarray] = {}
        flags = engine_flags(self.success, self.success_strict, self.extras)
        if flags is not None:
            out.update(success_mujoco=flags["mujoco"], success_strict_mujoco=flags["mujoco_strict"],
                       engines_agree=flags["pybullet"] == flags["mujoco"],
                       engines_agree_strict=flags["pybullet_strict"] == flags["mujoco_strict"])
        if "robustness" in self.extras:
            out["robustness"] = np.asarray(self.extras["robustness"], np.float32)
        if "dexgraspbench/success" in self.extras:
            out["success_dexgraspbench"] = np.asarray(self.extras["dexgraspbench/success"], bool)
        return out


def file_features(f: h5py.File) -> list[str]:
    """The optional column groups (:data:`.columns.OPTIONAL_FEATURES`) an open filtered file has."""
    return [n for n, ds in ((MUJOCO, "mujoco/success"), (ROBUSTNESS, "robustness"),
                            (DEXGRASPBENCH, "dexgraspbench/success")) if ds in f]


def _strings(ds: h5py.Dataset) -> list[str]:
    arr = np.asarray(ds)
    return [x.decode() if isinstance(x, bytes) else str(x) for x in arr.reshape(-1).tolist()]


def _group(g: h5py.Group) -> dict:
    out: dict = {}
    for k, v in g.items():
        if isinstance(v, h5py.Dataset):
            out[k] = _strings(v) if h5py.check_string_dtype(v.dtype) is not None else np.asarray(v)
        else:
            out[k] = _group(v)
    out.update({f"@{k}": read_attr(g, k) for k in g.attrs})
    return out


def filtered_header(path: str | Path) -> dict:
    """Cheap facts of a filtered file (no array read): ``G``, ``K``, ``directions``, ``energy_terms``, ``joint_names``,
    ``features`` (its optional column groups)."""
    path = Path(path)
    if not path.exists():
        raise InputError(path, None, "an existing filtered grasps file", "no such file")
    with open_h5(path, "filtered") as f:
        for name in ("success", "displacement_m"):
            if name not in f:
                raise InputError(path, name, "a dataset (the filtered file contract)", "missing")
        shape = f["displacement_m"].shape
        if len(shape) != 2:
            raise InputError(path, "displacement_m", "shape (G, K)", shape)
        dirs = read_attr(f, "directions") if "directions" in f.attrs else list(DEFAULT_DIRECTIONS[: shape[1]])
        return {
            "G": int(f["success"].shape[0]),
            "K": int(shape[1]),
            "directions": [str(d) for d in (dirs if isinstance(dirs, list) else [dirs])],
            "energy_terms": sorted(f["energy_terms"].keys()) if "energy_terms" in f else [],
            "joint_names": [str(j) for j in read_attr(f, "joint_names")] if "joint_names" in f.attrs else None,
            "features": file_features(f),
        }


def read_filtered(path: str | Path, groups: bool = True) -> FilteredGrasps:
    """Read and check a filtered file; errors name the file, the field and what was expected."""
    from ..io.filtered import read_filtered as read_io

    path = Path(path)
    if not path.exists():
        raise InputError(path, None, "an existing filtered grasps file", "no such file")
    ff = read_io(path)
    g = ff.grasps
    grp: dict = {}
    if groups:
        with open_h5(path, "filtered") as f:
            grp = {n: _group(f[n]) for n in OPTIONAL_GROUPS if n in f and isinstance(f[n], h5py.Group)}
    f32, i64 = np.float32, np.int64
    return FilteredGrasps(
        path=path,
        wrist_pos=np.asarray(g.wrist_pos, f32),
        wrist_quat_wxyz=np.asarray(g.wrist_quat_wxyz, f32),
        q=np.asarray(g.q, f32),
        energy=np.asarray(g.energy, f32),
        energy_terms={k: np.asarray(v, f32) for k, v in sorted(g.energy_terms.items())},
        contact_index=np.asarray(g.contact_index, i64),
        init_index=np.asarray(g.init_index, i64),
        joint_names=[str(j) for j in g.joint_names],
        success=np.asarray(ff.success, bool),
        success_strict=np.asarray(ff.success_strict, bool),
        displacement_m=np.asarray(ff.displacement_m, f32),
        q_after_close=np.asarray(ff.q_after_close, f32),
        penetration_m=np.asarray(ff.penetration_m, f32),
        failure_reason=[str(r) for r in ff.failure_reason],
        attrs=dict(ff.attrs),
        groups=grp,
        extras=dict(ff.extras),
    )
