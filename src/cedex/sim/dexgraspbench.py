"""DexGraspBench's force-closure test (BODex's benchmark) in MuJoCo: a third label set.

The protocol of DexGraspBench (github.com/JYChen18/DexGraspBench, ``main`` branch:
``src/task/eval_func/fc_mocap.py``, ``base.py``, ``src/util/hand_util.py``,
``config/task/eval.yaml``, the hand XMLs under ``assets/hand/``), re-implemented on
this project's hand export and object parts (the MuJoCo model of :mod:`.mujoco_world`
with the benchmark's settings, :class:`DexGraspBenchConfig`). For each of six
directions (-x, +x, -y, +y, -z, +z, its order) the grasp starts afresh: hand at the
pre-grasp pose, object at rest; the position targets move linearly pre-grasp -> grasp
(10 waypoints x 10 steps) and then grasp -> squeeze (the same), then a force of
10 x mass N (mass fixed at 0.1 kg) acts on the object along the direction for 2 s
(10 checks, 50 steps apart). Success: at every check the object lies within 5 cm and
15 degrees of its INITIAL pose (before the fingers moved, unlike the six-direction
test, which measures from the end of closing). A grasp whose pre-grasp pose
penetrates the object more than 1 cm fails without simulation.

This project's grasp as its poses: pre-grasp = the spec controller's open delta,
grasp = q, squeeze = the close delta (:meth:`.world.HandAsset.targets`); the wrist
stays at the grasp's pose in all three (the benchmark's mocap wrist then never
moves, so the hand is fixed-base here). Every closing is the same simulation (a
reset is a reset), so it is run once per grasp and the six directions restart from
its final state (``mj_setState``; the same bits as six resets, tested).

Failure reasons: ``ok``, ``penetration`` (pre-grasp deeper than ``max_penetration``),
``unstable`` (non-finite or too fast, the sim config's limits), ``no_contact`` (the
test failed and no hand geom touched the object after the squeeze), ``force_{dir}``
(the first direction whose check left the bounds).
"""

from __future__ import annotations

import gc
import json
import logging
import multiprocessing as mp
from dataclasses import asdict, dataclass, replace

import numpy as np

from ..rotations import wxyz_to_xyzw
from .mujoco_world import MujocoWorld, build_spec
from .protocol import SimConfig, SimProfile, direction_vector
from .world import HandAsset

log = logging.getLogger(__name__)

OK, PENETRATION, UNSTABLE, NO_CONTACT = "ok", "penetration", "unstable", "no_contact"


@dataclass(frozen=True)
class DexGraspBenchConfig:
    """DexGraspBench's published defaults (``main`` branch), each with its source.

    ``time_step`` 0.004 s, gravity off, ``implicitfast`` (hand_util.MjHO). ``object_mass``
    0.1 kg: the benchmark rescales every object's density to it (eval.yaml ``obj_mass``;
    the BODex paper's version used 0.03); None keeps the object file's mass.
    ``force_per_mass`` 10: the force is ``10 * direction * obj_mass`` N (fc_mocap.py).
    ``directions`` in its order (fc_mocap.py). ``waypoints`` x ``waypoint_steps``: the
    linear interpolation of each of pre-grasp -> grasp and grasp -> squeeze
    (``control_hand_with_interp``, step_outer = step_inner = 10). ``checks`` x
    ``check_steps``: the force phase, pose checked (and stopped early) every 50 steps,
    10 times (2 s). ``trans_threshold`` 0.05 m and ``angle_threshold_deg`` 15
    (eval.yaml ``simulation_metrics``). ``max_penetration`` 0.01 m (``max_pene``, checked at
    the pre-grasp pose). ``friction`` (sliding, torsional) 0.6, 0.02 on every geom
    (``miu_coef``), ``condim`` 4, elliptic cones, ``impratio`` 10, ``noslip_iterations`` 2
    (``MjHO._set_friction``). Hand geoms' ``hand_solref`` (0.005, 1) and ``hand_solimp``
    (0.5, 0.99, 0.0001) (``MjHO._add_hand``, from the Shadow XML); the object's stay
    MuJoCo's defaults, and MuJoCo mixes the two per contact. Finger drives: position
    actuators of ``kp`` 5 (allegro and shadow XMLs, kp raised from 1 in the ``main``
    branch), no actuator damping; ``joint_damping`` 0.1 (allegro; shadow 0.05);
    ``armature`` 2e-4 kg m^2 (shadow; allegro's links are heavier, ours need it to
    stay stable at kp 5 and 4 ms); ``max_force`` 3 N m (shadow's unified forcerange;
    allegro has none), on prismatic joints too (the benchmark has no prismatic hand).
    ``pregrasp_open_delta`` (this project's choice, not the benchmark's): the fraction of the way to the
    opening limits the pre-grasp pose takes; None: the spec controller's open delta (or ``sim.open_delta``),
    0: the pre-grasp is the grasp (see docs/physics_engines.md: the open pose of some thumbs swings
    into the object).
    """

    time_step: float = 0.004
    object_mass: float | None = 0.1
    force_per_mass: float = 10.0
    directions: tuple[str, ...] = ("-x", "+x", "-y", "+y", "-z", "+z")
    waypoints: int = 10
    waypoint_steps: int = 10
    checks: int = 10
    check_steps: int = 50
    trans_threshold: float = 0.05
    angle_threshold_deg: float = 15.0
    max_penetration: float = 0.01
    friction: tuple[float, float] = (0.6, 0.02)
    condim: int = 4
    impratio: float = 10.0
    noslip_iterations: int = 2
    hand_solref: tuple[float, float] = (0.005, 1.0)
    hand_solimp: tuple[float, float, float] = (0.5, 0.99, 0.0001)
    kp: float = 5.0
    joint_damping: float = 0.1
    armature: float = 2e-4
    max_force: float = 3.0
    pregrasp_open_delta: float | None = None

    @property
    def profile(self) -> SimProfile:
        """The friction (both geoms' sliding coefficient: MuJoCo takes the larger) and force as a profile."""
        mu = float(self.friction[0])
        return SimProfile("dexgraspbench", hand_friction=mu, object_friction=mu, force_per_mass=self.force_per_mass)

    def to_json(self) -> str:
        return json.dumps(asdict(self), sort_keys=True)


def failure_reasons(config: DexGraspBenchConfig) -> list[str]:
    """The vocabulary of ``dexgraspbench/failure_reason``."""
    return [OK, PENETRATION, UNSTABLE, NO_CONTACT] + [f"force_{d}" for d in config.directions]


class DexGraspBenchWorld(MujocoWorld):
    """The MuJoCo world of :mod:`.mujoco_world` with DexGraspBench's physics and drives."""

    def __init__(self, hand: HandAsset, record, config: SimConfig, bench: DexGraspBenchConfig | None = None):
        self.bench = bench or DexGraspBenchConfig()
        if self.bench.pregrasp_open_delta is not None:
            hand = replace(hand, open_delta=float(self.bench.pregrasp_open_delta))
        super().__init__(hand, record, config)
        import mujoco

        self._sig = mujoco.mjtState.mjSTATE_INTEGRATION
        self._state = np.empty(mujoco.mj_stateSize(self.model, self._sig))

    def _scaled(self, record):
        """The object at the benchmark's mass (inertia scaled with it: the density changes)."""
        m = self.bench.object_mass
        if m is None:
            return record
        k = float(m) / float(record.mass)
        return replace(record, mass=float(m), inertia=np.asarray(record.inertia) * k, density=float(record.density) * k)

    def _spec(self):
        import mujoco

        b = self.bench
        spec = build_spec(self.hand_asset, self.record, self.config)
        spec.option.timestep = b.time_step
        spec.option.impratio = b.impratio
        spec.option.noslip_iterations = b.noslip_iterations
        for g in spec.geoms:
            g.condim = b.condim
            g.friction = [float(b.friction[0]), float(b.friction[1]), float(g.friction[2])]
            if not g.name.startswith("object/"):
                g.solref = [float(x) for x in b.hand_solref]
                g.solimp = [float(x) for x in b.hand_solimp] + [float(x) for x in g.solimp[3:]]
        for j in spec.joints:
            if j.type != mujoco.mjtJoint.mjJNT_FREE:
                j.damping = [b.joint_damping, 0.0, 0.0]  # MuJoCo 4: linear term first
                j.armature = b.armature
        for a in spec.actuators:
            a.set_to_position(kp=b.kp, kv=0.0)
            a.forcerange = [-b.max_force, b.max_force]
        return spec

    def drive(self, start: np.ndarray, end: np.ndarray) -> None:
        """Targets (J,) moved linearly from ``start`` to ``end`` in ``waypoints`` steps (its first is past start)."""
        b = self.bench
        for target in np.linspace(start, end, b.waypoints + 1)[1:]:
            self.data.ctrl[:] = target
            self.mj.mj_step(self.model, self.data, b.waypoint_steps)

    def push(self, force: np.ndarray, steps: int) -> None:
        """``steps`` physics steps with the world-frame force (3,) N at the object's centre of mass."""
        self.data.xfrc_applied[self.obj, :3] = force
        self.data.xfrc_applied[self.obj, 3:] = 0.0
        self.mj.mj_step(self.model, self.data, steps)

    def penetration(self) -> float:
        """The deepest hand-object contact now (m, >= 0; every contact is hand x object)."""
        self.mj.mj_forward(self.model, self.data)
        n = int(self.data.ncon)
        return max(0.0, -float(np.min(self.data.contact.dist[:n]))) if n else 0.0

    def save(self) -> None:
        self.mj.mj_getState(self.model, self.data, self._state, self._sig)

    def restore(self) -> None:
        self.mj.mj_setState(self.model, self.data, self._state, self._sig)


def pose_error(pos: np.ndarray, quat_wxyz: np.ndarray) -> tuple[float, float]:
    """Distance (m) and rotation angle (degrees) of an object pose from the identity (its start)."""
    w = min(1.0, abs(float(quat_wxyz[0])) / float(np.linalg.norm(quat_wxyz)))
    return float(np.linalg.norm(pos)), float(np.degrees(2.0 * np.arccos(w)))


@dataclass
class BenchOutcome:
    """One grasp under the benchmark. K = its directions."""

    success: bool
    failure_reason: str
    displacement_m: np.ndarray  # (K,) from the initial pose, at the direction's last check; NaN: not run
    rotation_deg: np.ndarray  # (K,)
    close_displacement_m: float  # after the squeeze, from the initial pose (NaN: not simulated)
    close_rotation_deg: float
    contacts_after_close: int
    pregrasp_penetration_m: float


def run_dexgraspbench(world: DexGraspBenchWorld, wrist_pos: np.ndarray, wrist_quat_xyzw: np.ndarray,
                      q: np.ndarray, stop_on_failure: bool = True) -> BenchOutcome:
    """The benchmark's test of one grasp: wrist (3,), (4,) xyzw in the object frame, q (D,)."""
    b, hand = world.bench, world.hand_asset
    K = len(b.directions)
    disp, rot = np.full(K, np.nan), np.full(K, np.nan)
    q_open, q_close = hand.targets(q)
    pre, grasp, squeeze = (hand.model_joint_values(x) for x in (q_open, np.clip(q, hand.lower, hand.upper), q_close))
    world.reset(wrist_pos, wrist_quat_xyzw, pre, pre, b.profile)
    pen = world.penetration()

    def out(success, reason, close=(float("nan"), float("nan")), contacts=0):
        return BenchOutcome(success, reason, disp, rot, close[0], close[1], contacts, pen)

    if pen > b.max_penetration:
        return out(False, PENETRATION)
    world.drive(pre, grasp)
    world.drive(grasp, squeeze)  # two stages: the benchmark's pre -> grasp -> squeeze is piecewise linear
    if world.blown():
        return out(False, UNSTABLE)
    close = pose_error(*world.object_pose())
    contacts = world.contact_count()
    world.save()
    failed = None
    for k, d in enumerate(b.directions):
        if k:
            world.restore()
        force = b.force_per_mass * world.mass * direction_vector(d)
        for _ in range(b.checks):
            world.push(force, b.check_steps)
            if world.blown():
                return out(False, UNSTABLE, close, contacts)
            disp[k], rot[k] = pose_error(*world.object_pose())
            if not (disp[k] < b.trans_threshold and rot[k] < b.angle_threshold_deg):
                break
        if failed is None and not (disp[k] < b.trans_threshold and rot[k] < b.angle_threshold_deg):
            failed = k
            if stop_on_failure:
                break
    if failed is None:
        return out(True, OK, close, contacts)
    return out(False, NO_CONTACT if contacts == 0 else f"force_{b.directions[failed]}", close, contacts)


@dataclass
class BenchResults:
    """The benchmark's results for G grasps (K directions)."""

    success: np.ndarray  # (G,) bool
    failure_reason: list[str]  # (G,)
    displacement_m: np.ndarray  # (G, K)
    rotation_deg: np.ndarray  # (G, K)
    close_displacement_m: np.ndarray  # (G,)
    close_rotation_deg: np.ndarray  # (G,)
    contacts_after_close: np.ndarray  # (G,) int
    pregrasp_penetration_m: np.ndarray  # (G,)

    @classmethod
    def collect(cls, outcomes: list[BenchOutcome], K: int) -> "BenchResults":
        G = len(outcomes)
        col = lambda name, dt: np.array([getattr(o, name) for o in outcomes], dtype=dt)  # noqa: E731
        return cls(col("success", bool), [o.failure_reason for o in outcomes],
                   col("displacement_m", np.float64).reshape(G, K), col("rotation_deg", np.float64).reshape(G, K),
                   col("close_displacement_m", np.float64), col("close_rotation_deg", np.float64),
                   col("contacts_after_close", np.int64), col("pregrasp_penetration_m", np.float64))

    def extras(self) -> dict[str, np.ndarray]:
        """The filtered file's ``dexgraspbench/*`` datasets."""
        out = {f"dexgraspbench/{k}": v for k, v in vars(self).items() if k != "failure_reason"}
        out["dexgraspbench/failure_reason"] = np.asarray(self.failure_reason, dtype=str)
        return out


# ----------------------------------------------------------------------------- workers
_WORLD: DexGraspBenchWorld | None = None


def _init_worker(hand: HandAsset, record, config: SimConfig, bench: DexGraspBenchConfig) -> None:
    global _WORLD
    logging.getLogger("cedex").setLevel(logging.WARNING)
    _WORLD = DexGraspBenchWorld(hand, record, config, bench)


def _run(world: DexGraspBenchWorld, task) -> tuple[int, BenchOutcome]:
    """One grasp task (row, wrist, quat xyzw, q) with Python's cyclic GC paused (no cycles are made here)."""
    i, pos, quat, q = task
    enabled = gc.isenabled()
    gc.disable()
    try:
        return i, run_dexgraspbench(world, pos, quat, q, world.config.stop_on_failure)
    finally:
        if enabled:
            gc.enable()


def _task(task) -> tuple[int, BenchOutcome]:
    return _run(_WORLD, task)


def simulate_dexgraspbench(hand: HandAsset, record, wrist_pos: np.ndarray, wrist_quat_wxyz: np.ndarray, q: np.ndarray,
                           config: SimConfig, workers: int = 1, bench: DexGraspBenchConfig | None = None,
                           progress: bool = True, desc: str = "dexgraspbench") -> BenchResults:
    """Every grasp's benchmark test: wrist_pos (G,3), wrist_quat_wxyz (G,4), q (G,D) in the object frame.

    Each grasp resets the world, so the results do not depend on order or ``workers``
    (spawned processes, one world each; ``workers=1`` runs here).
    """
    from tqdm import tqdm

    bench = bench or DexGraspBenchConfig()
    quat = wxyz_to_xyzw(np.asarray(wrist_quat_wxyz, dtype=np.float64))
    tasks = [(i, np.asarray(wrist_pos[i], np.float64), quat[i], np.asarray(q[i], np.float64))
             for i in range(len(wrist_pos))]
    outcomes: list[BenchOutcome | None] = [None] * len(tasks)
    workers = max(1, min(int(workers), len(tasks)))
    with tqdm(total=len(tasks), desc=desc, unit="grasp", disable=not progress) as bar:
        if workers == 1:
            world = DexGraspBenchWorld(hand, record, config, bench)
            for t in tasks:
                i, outcomes[i] = _run(world, t)
                bar.update(1)
        else:
            ctx = mp.get_context("spawn")
            with ctx.Pool(workers, initializer=_init_worker, initargs=(hand, record, config, bench)) as pool:
                for i, res in pool.imap_unordered(_task, tasks, chunksize=1):
                    outcomes[i] = res
                    bar.update(1)
    return BenchResults.collect(outcomes, len(bench.directions))
