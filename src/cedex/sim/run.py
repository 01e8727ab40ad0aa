"""One filter job: hand x object grasps -> ``results/filtered/{hand}/{object}.h5``.

Checks the inputs (joint names, object id, finite poses), measures each grasp's
initial penetration and the object points it touches, runs the six-direction
test under the reference and strict profiles, and writes the filtered file.
"""

from __future__ import annotations

import json
import logging
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io.filtered import write_filtered
from ..io.grasps import GraspFile, GraspKeys, read_grasps
from .hand_urdf import export_sim_urdfs
from .parallel import ProfileResults, simulate_grasps
from .penetration import initial_penetration, touched_points
from .protocol import SimConfig
from .six_direction import failure_reasons
from .world import HandAsset

log = logging.getLogger(__name__)


@dataclass
class FilterResult:
    """What a filter job computed (also written to its file)."""

    penetration_m: np.ndarray  # (G,)
    touched: np.ndarray  # (G, N) bool
    profiles: dict[str, ProfileResults]
    seconds: float

    @property
    def success(self) -> np.ndarray:
        return self.profiles["reference"].success

    @property
    def success_strict(self) -> np.ndarray:
        return self.profiles["strict"].success


def filter_grasps(model, record, grasps: GraspFile, config: SimConfig, urdf, workers: int = 1,
                  progress: bool = True, desc: str = "physics test", trajectory: bool = False) -> FilterResult:
    """Penetration, touched points and the six-direction test of every grasp (no file written).

    ``urdf``: the hand's URDF, or the list from :func:`.hand_urdf.export_sim_urdfs`.
    """
    t0 = time.perf_counter()
    quat = grasps.wrist_quat_wxyz / np.linalg.norm(grasps.wrist_quat_wxyz, axis=1, keepdims=True)
    sdf = record.sdf(model.tensor_args)
    pen = initial_penetration(model, sdf, grasps.wrist_pos, quat, grasps.q)
    touched = touched_points(model, record.points, grasps.wrist_pos, quat, grasps.q, config.contact_distance)
    skip = pen > config.max_penetration if config.max_penetration is not None else np.zeros(len(pen), dtype=bool)
    hand = HandAsset.from_model(model, urdf, config)
    profiles = simulate_grasps(hand, record, grasps.wrist_pos, quat, grasps.q, config,
                               workers=workers, skip=skip, progress=progress, desc=desc, trajectory=trajectory)
    return FilterResult(pen, touched, profiles, time.perf_counter() - t0)


def run_filter(hand: str | Path, grasps_path: str | Path, object_path: str | Path, out: str | Path,
               config: SimConfig | None = None, workers: int = 1, urdf=None,
               progress: bool = True, trajectory: bool = False) -> FilterResult:
    """``cedex filter``: read, check, test, write ``out`` (atomically, deterministic bytes).

    ``urdf``: None exports the hand from its spec, one body per finger chain
    (:func:`.hand_urdf.export_sim_urdfs`); or a URDF path (one body; e.g. from
    ``cedex hands export-urdf``); or the list of URDFs of a split export.
    ``trajectory`` adds ``trajectory/{object_pos (G,T,3), object_quat_wxyz (G,T,4), q (G,T,D), time_s (T)}``
    of the reference profile (for audit recordings).
    """
    from ..hands.model import HandModel
    from ..objects.record import ObjectRecord

    config = config or SimConfig()
    model = HandModel.load(hand)
    record = ObjectRecord.load(object_path)
    grasps = read_grasps(grasps_path, GraspKeys.of(model, record.object_id))
    desc = f"filter {model.name} x {record.object_id}"
    with tempfile.TemporaryDirectory(prefix="cedex-sim-") as tmp:
        if urdf is None:
            urdf = export_sim_urdfs(model.tree, tmp, model.name, split=True)
        else:
            urdf = [urdf] if isinstance(urdf, (str, Path)) else list(urdf)
            for u in urdf:
                if not Path(u).exists():
                    raise InputError(u, None, "an existing hand URDF (from cedex hands export-urdf)", "no such file")
        res = filter_grasps(model, record, grasps, config, urdf, workers, progress, desc, trajectory)
    ref, strict = res.profiles["reference"], res.profiles["strict"]
    import pybullet

    extras = {
        "close_displacement_m": ref.close_displacement_m,
        "contacts_after_close": ref.contacts_after_close,
        "touched": res.touched,
        "strict/displacement_m": strict.displacement_m,
        "strict/q_after_close": strict.q_after_close,
        "strict/failure_reason": np.asarray(strict.failure_reason, dtype=str),
        "strict/close_displacement_m": strict.close_displacement_m,
    }
    if ref.trajectory is not None:
        extras.update({f"trajectory/{k}": v for k, v in ref.trajectory.items()})
        extras["trajectory/time_s"] = np.arange(ref.trajectory["object_pos"].shape[1]) * config.time_step
    write_filtered(
        out, grasps_path,
        success=ref.success, success_strict=strict.success,
        displacement_m=ref.displacement_m, q_after_close=ref.q_after_close,
        penetration_m=res.penetration_m, failure_reason=ref.failure_reason,
        extras=extras,
        attrs={
            "filter_hand": model.name,
            "filter_object_id": record.object_id,
            "directions": list(config.directions),
            "displacement_threshold": float(config.displacement_threshold),
            "contact_distance": float(config.contact_distance),
            "failure_reasons": failure_reasons(config),
            "sim_config": json.dumps(config.to_dict(), sort_keys=True),
            "sim_engine": f"pybullet (API {pybullet.getAPIVersion()})",
        },
    )
    G = len(res.penetration_m)
    log.info("%s x %s: %d grasps in %.1f s; success %d/%d (strict %d/%d) -> %s", model.name, record.object_id, G,
             res.seconds, int(ref.success.sum()), G, int(strict.success.sum()), G, out)
    return res
