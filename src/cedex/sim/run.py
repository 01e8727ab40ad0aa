"""One filter job: hand x object grasps -> ``results/filtered/{hand}/{object}.h5``.

Checks the inputs (joint names, object id, finite poses), measures each grasp's
initial penetration and the object points it touches, runs the six-direction
test under the reference and strict profiles in every engine of
``sim.engines`` (pybullet, and MuJoCo beside it), and writes the filtered file:
the pybullet results in the contract's datasets, MuJoCo's under ``mujoco/``,
``success`` / ``success_strict`` by ``sim.success_rule``; with ``sim.robustness``
also each held grasp's ``robustness`` (:mod:`.robustness`); with ``dexgraspbench`` in
``sim.protocols`` DexGraspBench's labels under ``dexgraspbench/`` (:mod:`.dexgraspbench`).
"""

from __future__ import annotations

import json
import logging
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io.filtered import write_filtered
from ..io.grasps import GraspFile, GraspKeys, read_grasps
from .dexgraspbench import BenchResults, DexGraspBenchConfig, simulate_dexgraspbench
from .dexgraspbench import failure_reasons as bench_reasons
from .hand_urdf import export_sim_urdfs
from .parallel import ProfileResults, simulate_grasps
from .penetration import initial_penetration, too_deep, touched_points
from .protocol import SimConfig
from .robustness import RobustnessConfig, grasp_robustness
from .six_direction import failure_reasons
from .world import HandAsset

log = logging.getLogger(__name__)


@dataclass
class FilterResult:
    """What a filter job computed (also written to its file)."""

    penetration_m: np.ndarray  # (G,)
    touched: np.ndarray  # (G, N) bool
    profiles: dict[str, ProfileResults]  # pybullet's, by profile
    seconds: float
    others: dict[str, dict[str, ProfileResults]] = field(default_factory=dict)  # engine -> profile -> results
    success_rule: str = "pybullet"
    dexgraspbench: BenchResults | None = None  # with dexgraspbench in sim.protocols

    def decided(self, profile: str) -> np.ndarray:
        """(G,) success of ``profile`` by the success rule (pybullet's, MuJoCo's, or held in both)."""
        pb = self.profiles[profile].success
        if self.success_rule == "pybullet":
            return pb
        mj = self.others["mujoco"][profile].success
        return mj if self.success_rule == "mujoco" else pb & mj

    @property
    def success(self) -> np.ndarray:
        return self.decided("reference")

    @property
    def success_strict(self) -> np.ndarray:
        return self.decided("strict")


def filter_grasps(model, record, grasps: GraspFile, config: SimConfig, urdf, workers: int = 1,
                  progress: bool = True, desc: str = "physics test", trajectory: bool = False) -> FilterResult:
    """Penetration, touched points and the six-direction test of every grasp (no file written).

    ``urdf``: the hand's URDF, or the list from :func:`.hand_urdf.export_sim_urdfs`.
    """
    t0 = time.perf_counter()
    quat = unit_quats(grasps)
    sdf = record.sdf(model.tensor_args)
    pen = initial_penetration(model, sdf, grasps.wrist_pos, quat, grasps.q)
    touched = touched_points(model, record.points, grasps.wrist_pos, quat, grasps.q, config.contact_distance)
    skip = too_deep(pen, config.max_penetration)
    hand = HandAsset.from_model(model, urdf, config)
    profiles = simulate_grasps(hand, record, grasps.wrist_pos, quat, grasps.q, config,
                               workers=workers, skip=skip, progress=progress, desc=desc, trajectory=trajectory)
    others = {e: simulate_grasps(hand, record, grasps.wrist_pos, quat, grasps.q, config, workers=workers, skip=skip,
                                 progress=progress, desc=f"{desc} [{e}]", engine=e)
              for e in config.engines if e != "pybullet"}
    bench = (simulate_dexgraspbench(hand, record, grasps.wrist_pos, quat, grasps.q, config, workers, progress=progress,
                                    desc=f"{desc} [dexgraspbench]") if "dexgraspbench" in config.protocols else None)
    return FilterResult(pen, touched, profiles, time.perf_counter() - t0, others, config.success_rule, bench)


def unit_quats(grasps: GraspFile) -> np.ndarray:
    """(G, 4) the grasps' wrist quaternions (w, x, y, z), normalised."""
    return grasps.wrist_quat_wxyz / np.linalg.norm(grasps.wrist_quat_wxyz, axis=1, keepdims=True)


def engine_extras(engine: str, profiles: dict[str, ProfileResults]) -> dict[str, np.ndarray]:
    """One engine's results as filtered-file datasets under ``{engine}/`` (both profiles)."""
    ref, strict = profiles["reference"], profiles["strict"]
    out = {}
    for prefix, r in (("", ref), ("strict_", strict)):
        out.update({
            f"{engine}/{prefix}displacement_m": r.displacement_m,
            f"{engine}/{prefix}failure_reason": np.asarray(r.failure_reason, dtype=str),
            f"{engine}/{prefix}q_after_close": r.q_after_close,
            f"{engine}/{prefix}close_displacement_m": r.close_displacement_m,
            f"{engine}/{prefix}contacts_after_close": r.contacts_after_close,
        })
    out[f"{engine}/success"] = ref.success
    out[f"{engine}/success_strict"] = strict.success
    return out


def engine_attrs(config: SimConfig) -> dict:
    """The filtered file's attributes naming the engines, the protocols and the success rule."""
    attrs = {"sim_engines": list(config.engines), "success_rule": config.success_rule,
             "sim_protocols": list(config.protocols)}
    if "dexgraspbench" in config.protocols:
        bench = DexGraspBenchConfig()
        attrs.update(dexgraspbench_config=bench.to_json(), dexgraspbench_failure_reasons=bench_reasons(bench))
    if "mujoco" in config.engines or "dexgraspbench" in config.protocols:
        import mujoco

        attrs["sim_engine_mujoco"] = f"mujoco {mujoco.__version__}"
    return attrs


def run_filter(hand: str | Path, grasps_path: str | Path, object_path: str | Path, out: str | Path,
               config: SimConfig | None = None, workers: int = 1, urdf=None,
               progress: bool = True, trajectory: bool = False,
               robustness: RobustnessConfig | None = None) -> FilterResult:
    """``cedex filter``: read, check, test, write ``out`` (atomically, deterministic bytes).

    ``urdf``: None exports the hand from its spec, one body per finger chain
    (:func:`.hand_urdf.export_sim_urdfs`); or a URDF path (one body; e.g. from
    ``cedex hands export-urdf``); or the list of URDFs of a split export.
    ``trajectory`` adds ``trajectory/{object_pos (G,T,3), object_quat_wxyz (G,T,4), q (G,T,D), time_s (T)}``
    of the reference profile (for audit recordings). ``robustness`` with perturbations adds
    ``robustness (G)`` (NaN where the reference test failed) and the ``robustness_config`` attribute.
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
        labels = None
        if robustness is not None and robustness.enabled:
            labels = grasp_robustness(HandAsset.from_model(model, urdf, config), record, grasps.wrist_pos,
                                      unit_quats(grasps), grasps.q, res.profiles["reference"].success, config,
                                      robustness, workers, progress)
    ref, strict = res.profiles["reference"], res.profiles["strict"]
    open_delta, close_delta = config.controller_deltas(model.spec)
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
    for engine, profiles in res.others.items():
        extras.update(engine_extras(engine, profiles))
    if config.success_rule != "pybullet":  # the contract's success is then not pybullet's: keep pybullet's too
        extras["pybullet/success"] = ref.success
        extras["pybullet/success_strict"] = strict.success
    if res.dexgraspbench is not None:
        extras.update(res.dexgraspbench.extras())
    if labels is not None:
        extras["robustness"] = labels
    if ref.trajectory is not None:
        extras.update({f"trajectory/{k}": v for k, v in ref.trajectory.items()})
        extras["trajectory/time_s"] = np.arange(ref.trajectory["object_pos"].shape[1]) * config.time_step
    write_filtered(
        out, grasps_path,
        success=res.success, success_strict=res.success_strict,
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
            "open_delta": open_delta, "close_delta": close_delta,
            "sim_engine": f"pybullet (API {pybullet.getAPIVersion()})",
            **engine_attrs(config),
            **({"robustness_config": json.dumps(robustness.to_dict(), sort_keys=True)} if labels is not None else {}),
        },
    )
    G = len(res.penetration_m)
    for engine, profiles in res.others.items():
        log.info("%s x %s: %s success %d/%d (strict %d/%d)", model.name, record.object_id, engine,
                 int(profiles["reference"].success.sum()), G, int(profiles["strict"].success.sum()), G)
    if res.dexgraspbench is not None:
        log.info("%s x %s: dexgraspbench success %d/%d", model.name, record.object_id,
                 int(res.dexgraspbench.success.sum()), G)
    log.info("%s x %s: %d grasps in %.1f s; pybullet success %d/%d (strict %d/%d) -> %s", model.name, record.object_id, G,
             res.seconds, int(ref.success.sum()), G, int(strict.success.sum()), G, out)
    return res
