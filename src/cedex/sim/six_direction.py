"""The six-direction test of one grasp under one profile.

Closing: the hand starts at q_open (opened from q by the open delta) and its drives pull
toward q_close (closed from q by the close delta; 1.0 is the closing limits) for
``close_duration``; the target is q_close from the first step, as in the reference
validator, and the drives' first-order response (:class:`.protocol.DriveConfig`)
makes the motion smooth.
Then a force of ``force_per_mass`` x mass N is applied at the object's centre
of mass along each of ``directions`` in turn (world = object frame axes),
``force_duration`` each, the drives still pulling. The default order is
docs/design.md's (+x, -x, +y, -y, +z, -z); the reference code runs +x, +y, +z, -x,
-y, -z (set ``directions`` to compare).

Displacement (what ``displacement_m[k]`` means): the distance the object frame's
origin has moved at the end of force phase k from where it was at the END OF
CLOSING. The reference validators compare against the position after closing
too, so an object the fingers nudge while closing, and then hold, is not
penalised. They measure once, after the six phases; the protocol's "stays under
2 cm" is checked here after every phase. Success: every phase's displacement is
under ``displacement_threshold`` (2 cm) and the simulation stayed finite. With
``stop_on_failure`` the phases after the first failed one are not simulated and
their displacements are NaN (success and failure reason are the same either way).
With ``stop_at_threshold`` as well, the failing phase itself ends at the first control
step whose displacement reaches the threshold (its displacement is that step's): a
failing grasp then costs a fraction of a phase instead of a whole one.

Failure reasons (``failure_reason``), first that applies:
  ``ok``           success;
  ``penetration``  the grasp starts deeper in the object than ``max_penetration``
                   (not simulated; decided by the caller, see :mod:`.parallel`);
  ``unstable``     the simulation blew up: non-finite object state, or a speed above
                   ``max_linear_speed`` / ``max_angular_speed``;
  ``no_contact``   after closing no hand link touches the object (it was never
                   reached, or was pushed out while closing) and the test failed;
  ``force_+x`` ... the first force phase after which the displacement reached
                   the threshold (the object left the hand in that phase).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from itertools import repeat
from typing import TYPE_CHECKING

import numpy as np

from .protocol import SimConfig, SimProfile, direction_vector

if TYPE_CHECKING:
    from .mujoco_world import MujocoWorld
    from .world import SimWorld

OK = "ok"
PENETRATION = "penetration"
UNSTABLE = "unstable"
NO_CONTACT = "no_contact"


def phase_reason(direction: str) -> str:
    return f"force_{direction}"


def failure_reasons(config: SimConfig) -> list[str]:
    """The vocabulary of ``failure_reason`` for a config."""
    return [OK, PENETRATION, UNSTABLE, NO_CONTACT] + [phase_reason(d) for d in config.directions]


@dataclass
class Trajectory:
    """The object and the fingers at every control step, t = 0 included: T = 1 + close_steps + K force_steps.
    Steps after the simulation stopped are NaN."""

    object_pos: np.ndarray  # (T, 3) object frame origin, m
    object_quat_wxyz: np.ndarray  # (T, 4)
    q: np.ndarray  # (T, D) actuated joints


@dataclass
class Outcome:
    """One grasp under one profile. K = number of force directions, D = actuated joints."""

    success: bool
    failure_reason: str
    displacement_m: np.ndarray  # (K,) NaN for phases not simulated
    close_displacement_m: float  # object motion during closing, from its start (NaN when not simulated)
    q_after_close: np.ndarray  # (D,) NaN when not simulated
    contacts_after_close: int
    steps: int  # physics steps run
    trajectory: Trajectory | None = None

    @classmethod
    def not_simulated(cls, reason: str, n_dir: int, dof: int) -> "Outcome":
        return cls(False, reason, np.full(n_dir, np.nan), float("nan"), np.full(dof, np.nan), 0, 0)


class Settling:
    """Has the grasp come to rest? Over the last ``window`` control steps the object's position moved less
    than ``tolerance`` (m), its orientation less than ``angle_tolerance`` (rad) and every revolute joint less
    than ``joint_tolerance`` (rad; None: ``tolerance``); the joints marked in ``prismatic`` (D,), whose
    positions are in m, are held to ``tolerance``. Window 0: never at rest. Plain floats: it runs every
    control step."""

    def __init__(self, window: int, tolerance: float, angle_tolerance: float | None = None,
                 joint_tolerance: float | None = None, prismatic=None):
        self.window, self.tolerance = window, tolerance
        self.angle_tolerance = tolerance if angle_tolerance is None else angle_tolerance
        self.joint_tolerance = tolerance if joint_tolerance is None else joint_tolerance
        # (D,) per joint when prismatic is given; else every joint has joint_tolerance
        self.joint_tolerances = (None if prismatic is None
                                 else [tolerance if p else self.joint_tolerance for p in prismatic])
        self.history: deque[list[float]] = deque()

    @classmethod
    def of(cls, config: SimConfig, prismatic=None) -> "Settling":
        """The rest check of ``config``'s settle settings; ``prismatic`` (D,) bool marks joints in m."""
        return cls(config.settle_steps, config.settle_tolerance, config.settle_angle_tolerance,
                   config.settle_joint_tolerance, prismatic)

    def settled(self, world) -> bool:
        if self.window <= 0:
            return False
        pos, quat = world.object_pose()
        state = pos.tolist() + quat.tolist() + world.actuated_positions().tolist()
        self.history.append(state)
        if len(self.history) <= self.window:
            return False
        then = self.history.popleft()
        tol = self.tolerance
        joint_tols = self.joint_tolerances or repeat(self.joint_tolerance)
        dot = abs(sum(a * b for a, b in zip(state[3:7], then[3:7])))
        angle = 2.0 * math.acos(min(1.0, dot))  # the rotation between the two orientations
        return (angle < self.angle_tolerance and all(abs(a - b) < tol for a, b in zip(state[:3], then[:3]))
                and all(abs(a - b) < jt for a, b, jt in zip(state[7:], then[7:], joint_tols)))


def _reached(p: np.ndarray, p0: np.ndarray, threshold: float) -> bool:
    """Has the object (3,) moved ``threshold`` m from p0 (3,)? Non-finite positions count (the phase's end check
    then reports the grasp unstable)."""
    d = float(np.linalg.norm(p - p0))
    return not d < threshold


def trajectory_length(config: SimConfig) -> int:
    return 1 + config.close_steps + len(config.directions) * config.force_steps


def empty_trajectory(config: SimConfig, dof: int) -> Trajectory:
    T = trajectory_length(config)
    return Trajectory(np.full((T, 3), np.nan), np.full((T, 4), np.nan), np.full((T, dof), np.nan))


def run_six_direction(world: "SimWorld | MujocoWorld", wrist_pos: np.ndarray, wrist_quat_xyzw: np.ndarray, q: np.ndarray,
                      profile: SimProfile, config: SimConfig | None = None, trajectory: bool = False) -> Outcome:
    """Simulate one grasp: wrist (3,), (4,) xyzw in the object frame, q (D,) in the hand's joint order,
    in either engine's world (:class:`.world.SimWorld`, :class:`.mujoco_world.MujocoWorld`).

    ``trajectory`` also records the object pose and the joints at every control step (for audits).
    """
    cfg = config or world.config
    hand = world.hand_asset
    q_open, q_close = hand.targets(q)
    world.reset(wrist_pos, wrist_quat_xyzw, hand.model_joint_values(q_open), hand.model_joint_values(q_close), profile)
    n_dir = len(cfg.directions)
    disp = np.full(n_dir, np.nan)
    traj = empty_trajectory(cfg, hand.dof) if trajectory else None
    t = 0
    steps = 0

    def record() -> None:
        if traj is not None:
            traj.object_pos[t], traj.object_quat_wxyz[t] = world.object_pose()
            traj.q[t] = world.actuated_positions()

    def hold(n: int) -> None:
        """The trajectory of ``n`` control steps skipped at rest: the last state repeated."""
        nonlocal t
        if traj is not None and n > 0:
            for a in (traj.object_pos, traj.object_quat_wxyz, traj.q):
                a[t + 1:t + 1 + n] = a[t]
        t += n

    def outcome(success, reason, close_disp=float("nan"), q_after=None, contacts=0) -> Outcome:
        return Outcome(success, reason, disp, close_disp, np.full(hand.dof, np.nan) if q_after is None else q_after,
                       contacts, steps, traj)

    start = world.object_position()
    record()
    for _ in range(cfg.close_steps):
        steps += world.step()
        t += 1
        record()
        if world.blown():
            return outcome(False, UNSTABLE)
    p0 = world.object_position()
    if not np.all(np.isfinite(p0)):
        return outcome(False, UNSTABLE)
    close_disp = float(np.linalg.norm(p0 - start))
    q_after = world.actuated_positions()
    contacts = world.contact_count()

    magnitude = profile.force_per_mass * world.mass
    prismatic = hand.prismatic_actuated
    failed_at = None
    early = cfg.stop_on_failure and cfg.stop_at_threshold
    for k, d in enumerate(cfg.directions):
        force = (magnitude * direction_vector(d)).tolist()
        rest = Settling.of(cfg, prismatic)
        for n in range(cfg.force_steps):
            steps += world.step(force)
            t += 1
            record()
            if world.blown():
                return outcome(False, UNSTABLE, close_disp, q_after, contacts)
            if early and _reached(world.object_position(), p0, cfg.displacement_threshold):
                break  # the phase has failed: its displacement is this step's (checked below)
            if rest.settled(world):
                hold(cfg.force_steps - 1 - n)  # at rest under this force: the rest of the phase changes nothing
                break
        pk = world.object_position()
        if not np.all(np.isfinite(pk)):
            return outcome(False, UNSTABLE, close_disp, q_after, contacts)
        disp[k] = float(np.linalg.norm(pk - p0))
        if failed_at is None and disp[k] >= cfg.displacement_threshold:
            failed_at = k
            if cfg.stop_on_failure:
                break
    if failed_at is None:
        return outcome(True, OK, close_disp, q_after, contacts)
    reason = NO_CONTACT if contacts == 0 else phase_reason(cfg.directions[failed_at])
    return outcome(False, reason, close_disp, q_after, contacts)
