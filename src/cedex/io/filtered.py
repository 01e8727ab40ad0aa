"""``results/filtered/{hand}/{object}.h5``: the grasps file plus the physics test's results.

Contract (docs/design.md): every dataset (and attribute) of the grasps file, plus
``success (G)`` and ``success_strict (G)`` (bool), ``displacement_m (G,K)``
(K = 6 force phases), ``q_after_close (G,D)``, ``penetration_m (G)`` and
``failure_reason (G)`` (UTF-8 strings) — all of the reference profile except
``success_strict``. Also written: ``strict/displacement_m``,
``strict/q_after_close``, ``strict/failure_reason``, ``close_displacement_m (G)``
and ``strict/close_displacement_m`` (object motion while closing),
``contacts_after_close (G)``, optionally ``trajectory/object_pos (G,T,3)``,
``trajectory/object_quat_wxyz (G,T,4)``, ``trajectory/q (G,T,D)`` and
``trajectory/time_s (T)`` (the reference run, every control step; NaN after it
stopped), ``touched (G,N)`` (object points within
``contact_distance`` of the hand at the grasp pose, for surface coverage), and
attributes ``directions``, ``displacement_threshold``, ``contact_distance``,
``failure_reasons`` (the vocabulary), ``sim_config`` (JSON), ``open_delta`` and ``close_delta``
(the controller's deltas the test used: the hand spec's unless ``sim`` set them), ``sim_engine``.

With ``sim.engines`` naming MuJoCo (attributes ``sim_engines``, ``success_rule``,
``sim_engine_mujoco``): ``mujoco/success``, ``mujoco/success_strict`` (G) and, per
profile (prefix ``strict_`` for the strict one), ``mujoco/displacement_m (G,K)``,
``mujoco/failure_reason (G)``, ``mujoco/q_after_close (G,D)``,
``mujoco/close_displacement_m (G)``, ``mujoco/contacts_after_close (G)``. The
contract's ``success`` / ``success_strict`` follow ``success_rule`` (pybullet's by
default); under another rule ``pybullet/success`` and ``pybullet/success_strict``
keep pybullet's.

With ``dexgraspbench`` in ``sim.protocols`` (:mod:`cedex.sim.dexgraspbench`; attributes
``sim_protocols``, ``dexgraspbench_config`` (JSON), ``dexgraspbench_failure_reasons``):
``dexgraspbench/success (G)`` bool, ``dexgraspbench/failure_reason (G)``,
``dexgraspbench/displacement_m (G,K)`` and ``dexgraspbench/rotation_deg (G,K)`` (K = its 6
directions, -x +x -y +y -z +z: the object's distance and rotation from its initial pose at
the direction's last check; NaN for directions not run), ``dexgraspbench/close_displacement_m``
and ``dexgraspbench/close_rotation_deg (G)`` (after the squeeze), ``dexgraspbench/contacts_after_close
(G)`` int, ``dexgraspbench/pregrasp_penetration_m (G)``.

With ``sim.robustness.perturbations`` > 0 (:mod:`cedex.sim.robustness`; attribute
``robustness_config``, JSON): ``robustness (G)`` float32, the share of the seeded
perturbations under which the grasp still passes pybullet's reference test, in
[0, 1]; NaN for grasps that fail the unperturbed reference test (not perturbed).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from ..errors import InputError
from .grasps import GraspFile, GraspKeys, read_grasps
from .h5 import create_group, open_for_write, read_attr, write_attrs, write_dataset
from .h5read import check_finite, open_h5, read_array

FILTERED_DATASETS = ("success", "success_strict", "displacement_m", "q_after_close", "penetration_m", "failure_reason")
DEFAULT_DIRECTIONS = ("+x", "-x", "+y", "-y", "+z", "-z")
#: the optional results a filtered file may have, by name, and the dataset that marks each
FEATURES = {"mujoco": "mujoco/success", "robustness": "robustness", "dexgraspbench": "dexgraspbench/success"}
#: groups kept whole in ``extras`` as ``{group}/{name}``
EXTRA_GROUPS = ("strict", "trajectory", "mujoco", "pybullet", "dexgraspbench")


@dataclass
class FilteredFile:
    """A filtered file read back: the grasps (``grasps``) and the test's arrays."""

    grasps: GraspFile
    success: np.ndarray  # (G,) bool
    success_strict: np.ndarray  # (G,) bool
    displacement_m: np.ndarray  # (G, K)
    q_after_close: np.ndarray  # (G, D)
    penetration_m: np.ndarray  # (G,)
    failure_reason: list[str]  # (G,)
    extras: dict[str, np.ndarray]  # strict/*, close_displacement_m, touched, ...
    attrs: dict

    @property
    def count(self) -> int:
        return int(self.success.shape[0])

    @property
    def directions(self) -> list[str]:
        """The force phases, in the order of ``displacement_m``'s columns."""
        d = self.attrs.get("directions")
        if d is None:
            return list(DEFAULT_DIRECTIONS[: self.displacement_m.shape[1]])
        return [str(x) for x in (d if isinstance(d, list) else [d])]

    @property
    def features(self) -> list[str]:
        """The optional results (:data:`FEATURES`) this file has."""
        return [n for n, ds in FEATURES.items() if ds in self.extras]

    def group(self, name: str) -> dict:
        """One of the file's groups as ``{dataset: array}`` (with ``@attr`` entries for the grasps file's groups):
        ``aligned``, ``init``, ``history``, ``quality`` from the grasps part, ``strict``, ``trajectory``, ...
        from the test's; ``{}`` where the file has none."""
        if name in self.grasps.groups:
            return dict(self.grasps.groups[name])
        prefix = f"{name}/"
        return {k[len(prefix):]: v for k, v in self.extras.items() if k.startswith(prefix)}


def pybullet_flags(success: np.ndarray, success_strict: np.ndarray, extras: dict) -> tuple[np.ndarray, np.ndarray]:
    """pybullet's reference and strict flags (G,) bool: the contract's ``success`` / ``success_strict``, or
    ``pybullet/success*`` where ``success_rule`` made those another engine's."""
    return (np.asarray(extras.get("pybullet/success", success), bool),
            np.asarray(extras.get("pybullet/success_strict", success_strict), bool))


def engine_flags(success: np.ndarray, success_strict: np.ndarray, extras: dict) -> dict[str, np.ndarray] | None:
    """Both engines' flags of a filtered file with the ``mujoco/`` group (None without it): ``pybullet``,
    ``pybullet_strict``, ``mujoco``, ``mujoco_strict``, (G,) bool each. pybullet's are the contract's
    ``success`` / ``success_strict``, or ``pybullet/success*`` where ``success_rule`` made those another engine's."""
    if "mujoco/success" not in extras:
        return None
    pb, pb_strict = pybullet_flags(success, success_strict, extras)
    return {"pybullet": pb, "pybullet_strict": pb_strict,
            "mujoco": np.asarray(extras["mujoco/success"], bool),
            "mujoco_strict": np.asarray(extras["mujoco/success_strict"], bool)}


def _copy(src: h5py.Group, dst: h5py.Group, skip: set[str]) -> None:
    """Copy every dataset, group and attribute of ``src`` (deterministic bytes via cedex.io.h5)."""
    write_attrs(dst, {k: read_attr(src, k) for k in src.attrs})
    for name in src:
        obj = src[name]
        if obj.name.lstrip("/") in skip:
            continue
        if isinstance(obj, h5py.Group):
            _copy(obj, create_group(dst, name), skip)
        else:
            arr = np.asarray(obj)
            if h5py.check_string_dtype(obj.dtype) is not None:
                arr = np.array([x.decode() if isinstance(x, bytes) else x for x in arr.reshape(-1)], dtype=object)
                arr = arr.reshape(obj.shape).astype(str)
            write_dataset(dst, name, arr, attrs={k: read_attr(obj, k) for k in obj.attrs})


def write_filtered(path: str | Path, grasps_path: str | Path, *, success: np.ndarray, success_strict: np.ndarray,
                   displacement_m: np.ndarray, q_after_close: np.ndarray, penetration_m: np.ndarray,
                   failure_reason, extras: dict[str, np.ndarray] | None = None, attrs: dict | None = None) -> Path:
    """Copy ``grasps_path`` and add the test's datasets; atomic, identical inputs give identical bytes."""
    G = np.asarray(success).shape[0]
    reasons = [str(r) for r in failure_reason]
    arrays = {
        "success": np.asarray(success, dtype=bool),
        "success_strict": np.asarray(success_strict, dtype=bool),
        "displacement_m": np.asarray(displacement_m, dtype=np.float32),
        "q_after_close": np.asarray(q_after_close, dtype=np.float32),
        "penetration_m": np.asarray(penetration_m, dtype=np.float32),
        "failure_reason": np.asarray(reasons, dtype=str) if reasons else np.zeros(0, dtype="U1"),
    }
    for name, a in arrays.items():
        if a.shape[:1] != (G,):
            raise ValueError(f"{name}: expected {G} rows, got shape {a.shape}")
    extras = {k: np.asarray(v) for k, v in (extras or {}).items()}
    with open_h5(grasps_path, "grasps") as src, open_for_write(path) as f:
        _copy(src, f, skip=set(arrays) | set(extras))
        for name, a in arrays.items():
            write_dataset(f, name, a)
        for name, a in extras.items():
            if a.dtype.kind == "f":
                a = a.astype(np.float32)
            write_dataset(f, name, a)
        if attrs:
            write_attrs(f, attrs)
    return Path(path)


def filtered_header(path: str | Path) -> dict:
    """Cheap facts of a filtered file (no array read): ``G``, ``K``, ``directions``, ``energy_terms``,
    ``joint_names`` (None where missing), ``features`` (its optional results, :data:`FEATURES`)."""
    path = Path(path)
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
            "features": [n for n, ds in FEATURES.items() if ds in f],
        }


def read_filtered(path: str | Path, keys: GraspKeys | None = None) -> FilteredFile:
    """Read a filtered file, checking the contract's datasets, shapes and values, and ``keys`` (the hand
    and object it must belong to). Displacements after a failed phase are NaN; every other value is finite."""
    path = Path(path)
    grasps = read_grasps(path, keys)  # the grasps part (checks its own datasets, shapes and keys)
    G, D = grasps.count, len(grasps.joint_names)
    with open_h5(path, "filtered") as f:
        kinds = {"success": "b", "success_strict": "b", "failure_reason": "S"}
        arr = {n: read_array(path, f, n, kinds.get(n, "f")) for n in FILTERED_DATASETS}
        K = arr["displacement_m"].shape[1] if arr["displacement_m"].ndim == 2 else -1
        want = {"success": (G,), "success_strict": (G,), "displacement_m": (G, K), "q_after_close": (G, D),
                "penetration_m": (G,), "failure_reason": (G,)}
        for n, shape in want.items():
            if arr[n].shape != shape or K < 1:
                raise InputError(path, n, f"shape {shape} (G={G} grasps, D={D} joints)", arr[n].shape)
        check_finite(path, "penetration_m", arr["penetration_m"], "grasp")  # q_after_close is NaN where not run
        attrs = {k: read_attr(f, k) for k in f.attrs}
        extras = {}
        for name in ("close_displacement_m", "contacts_after_close", "touched", "robustness"):
            if name in f:
                extras[name] = np.asarray(f[name])
        for group in EXTRA_GROUPS:
            if group in f:
                for k, v in f[group].items():
                    extras[f"{group}/{k}"] = np.asarray(v)
    reasons = [x.decode() if isinstance(x, bytes) else str(x) for x in arr["failure_reason"].tolist()]
    for name in ("strict/failure_reason", "mujoco/failure_reason", "mujoco/strict_failure_reason",
                 "dexgraspbench/failure_reason"):
        if name in extras:
            extras[name] = np.asarray([x.decode() if isinstance(x, bytes) else str(x) for x in extras[name].tolist()])
    if "robustness" in extras:
        r = extras["robustness"]
        if r.shape != (G,) or r.dtype.kind != "f" or np.any((r < 0) | (r > 1)):
            raise InputError(path, "robustness", f"shape ({G},) floats in [0, 1] or NaN", f"{r.dtype} {r.shape}")
    if "directions" in attrs and len(attrs["directions"]) != K:
        raise InputError(path, "displacement_m", f"one column per direction {attrs['directions']}", K)
    return FilteredFile(
        grasps=grasps,
        success=arr["success"].astype(bool),
        success_strict=arr["success_strict"].astype(bool),
        displacement_m=arr["displacement_m"].astype(np.float64),
        q_after_close=arr["q_after_close"].astype(np.float64),
        penetration_m=arr["penetration_m"].astype(np.float64),
        failure_reason=reasons,
        extras=extras,
        attrs=attrs,
    )
