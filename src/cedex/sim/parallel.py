"""Grasps across worker processes; the results do not depend on how many.

Each worker holds one world of the engine asked for (:class:`~.world.SimWorld` or
:class:`~.mujoco_world.MujocoWorld`; URDF and object loaded once)
and every grasp restarts from that world's snapshot, so a grasp's outcome is a
function of the grasp alone: any split of the grasps over any number of
processes gives the same bits. ``workers=1`` runs in this process (no pool).
Workers are started with ``spawn`` (a fresh interpreter: safe beside torch's
threads; a script that calls this with ``workers > 1`` needs the usual
``if __name__ == "__main__":`` guard). Each worker costs a few seconds to start
(imports), so a pool pays off from a few dozen grasps on.
"""

from __future__ import annotations

import gc
import logging
import multiprocessing as mp
from dataclasses import dataclass

import numpy as np

from ..rotations import wxyz_to_xyzw
from .protocol import ENGINES, SimConfig
from .six_direction import PENETRATION, Outcome, empty_trajectory, run_six_direction
from .world import HandAsset, SimWorld

log = logging.getLogger(__name__)


@dataclass
class ProfileResults:
    """One profile's results for G grasps (K force directions, D actuated joints)."""

    success: np.ndarray  # (G,) bool
    failure_reason: list[str]  # (G,)
    displacement_m: np.ndarray  # (G, K)
    close_displacement_m: np.ndarray  # (G,)
    q_after_close: np.ndarray  # (G, D)
    contacts_after_close: np.ndarray  # (G,) int
    steps: np.ndarray  # (G,) physics steps run
    trajectory: dict[str, np.ndarray] | None = None  # object_pos (G,T,3), object_quat_wxyz (G,T,4), q (G,T,D)

    @classmethod
    def collect(cls, outcomes: list[Outcome], n_dir: int, dof: int, config: SimConfig | None = None) -> "ProfileResults":
        G = len(outcomes)
        traj = None
        if config is not None and any(o.trajectory is not None for o in outcomes):
            empty = empty_trajectory(config, dof)
            trajs = [o.trajectory if o.trajectory is not None else empty for o in outcomes]
            traj = {k: np.stack([getattr(t, k) for t in trajs]) for k in ("object_pos", "object_quat_wxyz", "q")}
        return cls(
            success=np.array([o.success for o in outcomes], dtype=bool),
            failure_reason=[o.failure_reason for o in outcomes],
            displacement_m=np.array([o.displacement_m for o in outcomes], dtype=np.float64).reshape(G, n_dir),
            close_displacement_m=np.array([o.close_displacement_m for o in outcomes], dtype=np.float64),
            q_after_close=np.array([o.q_after_close for o in outcomes], dtype=np.float64).reshape(G, dof),
            contacts_after_close=np.array([o.contacts_after_close for o in outcomes], dtype=np.int64),
            steps=np.array([o.steps for o in outcomes], dtype=np.int64),
            trajectory=traj,
        )


def make_world(engine: str, hand: HandAsset, record, config: SimConfig):
    """The world of ``engine`` (one of :data:`ENGINES`) for one hand x object."""
    if engine == "pybullet":
        return SimWorld(hand, record, config)
    if engine == "mujoco":
        from .mujoco_world import MujocoWorld

        return MujocoWorld(hand, record, config)
    raise ValueError(f"physics engine: expected one of {list(ENGINES)}, got {engine!r}")


# ----------------------------------------------------------------------------- worker side
_WORLD = None


def _init_worker(hand: HandAsset, record, config: SimConfig, engine: str = "pybullet") -> None:
    global _WORLD
    logging.getLogger("cedex").setLevel(logging.WARNING)
    _WORLD = make_world(engine, hand, record, config)


def selected_profiles(config: SimConfig, names: tuple[str, ...] | None) -> tuple:
    """The config's profiles named in ``names`` (all of them for None), in the config's order."""
    return tuple(p for p in config.profiles if names is None or p.name in names)


def _simulate(world, pos, quat_xyzw, q, trajectory: bool = False, names: tuple[str, ...] | None = None
              ) -> tuple[Outcome, ...]:
    """The profiles of one grasp (both, or those in ``names``; the reference one with its trajectory when
    asked); Python's cyclic GC paused meanwhile (pybullet's calls make many short-lived tuples, and
    collections cost a few % of the run; no cycles are made here)."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        return tuple(run_six_direction(world, pos, quat_xyzw, q, prof, trajectory=trajectory and k == 0)
                     for k, prof in enumerate(selected_profiles(world.config, names)))
    finally:
        if enabled:
            gc.enable()


def _grasp_task(task) -> tuple[int, tuple[Outcome, ...]]:
    i, pos, quat_xyzw, q, trajectory, names = task
    return i, _simulate(_WORLD, pos, quat_xyzw, q, trajectory, names)


# ----------------------------------------------------------------------------- caller side
def simulate_grasps(hand: HandAsset, record, wrist_pos: np.ndarray, wrist_quat_wxyz: np.ndarray, q: np.ndarray,
                    config: SimConfig, workers: int = 1, skip: np.ndarray | None = None,
                    progress: bool = True, desc: str = "physics test", trajectory: bool = False,
                    engine: str = "pybullet", profiles: tuple[str, ...] | None = None) -> dict[str, ProfileResults]:
    """Run the six-direction test of every grasp under both profiles in ``engine`` (pybullet or mujoco).

    wrist_pos (G,3), wrist_quat_wxyz (G,4), q (G,D) in the object frame; ``skip``
    (G,) marks grasps not to simulate (they fail with reason ``penetration``);
    ``trajectory`` records the reference profile's trajectories (NaN for skipped grasps).
    Returns ``{"reference": ..., "strict": ...}`` (only the profiles named in ``profiles``, when given).
    """
    from tqdm import tqdm

    G = len(wrist_pos)
    skip = np.zeros(G, dtype=bool) if skip is None else np.asarray(skip, dtype=bool)
    quat_xyzw = wxyz_to_xyzw(np.asarray(wrist_quat_wxyz, dtype=np.float64))
    tasks = [(i, np.asarray(wrist_pos[i], np.float64), quat_xyzw[i], np.asarray(q[i], np.float64), trajectory, profiles)
             for i in range(G) if not skip[i]]
    run = selected_profiles(config, profiles)
    n_dir, dof = len(config.directions), hand.dof
    outcomes: list[tuple[Outcome, ...] | None] = [None] * G
    for i in np.flatnonzero(skip):
        outcomes[i] = tuple(Outcome.not_simulated(PENETRATION, n_dir, dof) for _ in run)
    workers = max(1, min(int(workers), len(tasks))) if tasks else 1
    bar = tqdm(total=G, desc=desc, unit="grasp", disable=not progress, initial=int(skip.sum()))
    try:
        if workers == 1 or len(tasks) <= 1:
            with make_world(engine, hand, record, config) as world:
                for i, pos, qt, qq, tr, names in tasks:
                    outcomes[i] = _simulate(world, pos, qt, qq, tr, names)
                    bar.update(1)
        else:
            ctx = mp.get_context("spawn")
            log.info("physics test: %d grasps on %d worker processes", len(tasks), workers)
            with ctx.Pool(workers, initializer=_init_worker, initargs=(hand, record, config, engine)) as pool:
                for i, res in pool.imap_unordered(_grasp_task, tasks, chunksize=1):
                    outcomes[i] = res
                    bar.update(1)
    finally:
        bar.close()
    out = {}
    for k, prof in enumerate(run):
        out[prof.name] = ProfileResults.collect([o[k] for o in outcomes], n_dir, dof, config)
    return out
