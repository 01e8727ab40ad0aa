"""The physics test's parameters: frozen dataclasses with the reference defaults.

docs/design.md, "The physics test" (after DRO-Grasp's and CEDex's Isaac Gym validator):
gravity off, wrist fixed, fingers position-driven from q opened by the hand's open
delta toward q closed by its close delta for 1 s, then 0.5 x mass newtons at the
object's centre of mass along +x, -x, +y, -y, +z, -z for 1 s each; success while the
displacement stays under 2 cm. Friction 3.0 on hand and object, density 500 kg/m^3, 1/100 s steps with
2 substeps. A strict profile (friction 1.0, 0.5 g x mass) runs beside it.

Everything here is configuration: ``SimConfig.from_dict`` / ``from_yaml`` take a
mapping (or a YAML file with a ``sim:`` mapping) and reject unknown keys with an
:class:`~cedex.errors.InputError` that names the field.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..closed_config import field_names, reject_unknown_keys
from ..errors import InputError

G = 9.81  # m/s^2, for the strict profile's force
DIRECTIONS = ("+x", "-x", "+y", "-y", "+z", "-z")
ENGINES = ("pybullet", "mujoco")
SUCCESS_RULES = ("pybullet", "mujoco", "both")
PROTOCOLS = ("six_direction", "dexgraspbench")
_AXIS = {"x": 0, "y": 1, "z": 2}


def direction_vector(name: str) -> np.ndarray:
    """``"+x"`` -> (1, 0, 0); ``"-z"`` -> (0, 0, -1)."""
    v = np.zeros(3)
    v[_AXIS[name[1]]] = 1.0 if name[0] == "+" else -1.0
    return v


@dataclass(frozen=True)
class SimProfile:
    """What differs between the reference and the strict test.

    ``force_per_mass`` is the external force divided by the object's mass
    (N/kg = m/s^2): 0.5 for the reference (0.5 x mass N), 0.5 g for the strict one.
    """

    name: str
    hand_friction: float
    object_friction: float
    force_per_mass: float


REFERENCE = SimProfile("reference", hand_friction=3.0, object_friction=3.0, force_per_mass=0.5)
STRICT = SimProfile("strict", hand_friction=1.0, object_friction=1.0, force_per_mass=0.5 * G)


@dataclass(frozen=True)
class DriveConfig:
    """Finger joint position drives.

    The reference validator uses a PhysX PD drive of stiffness 1000 and damping
    200: on light finger links that is a first-order approach to the target at
    rate stiffness / damping (5 /s). pybullet's position motor is a velocity
    constraint, v = position_gain * error / dt, so ``position_gain = dt *
    stiffness / damping`` reproduces that rate (checked: a free finger closes
    with time constant 0.2 s). Blocked by the object, a motor pushes with at
    most ``max_force`` (N m; ``max_force_prismatic`` N for prismatic joints).
    The limit is low on purpose: pybullet's iterative solver converges to the
    motor limit only slowly when a light object is squeezed between fingers, and
    below that limit the squeeze is whatever the iterations reached, which
    drifts, lets the object creep, and changes with tiny pose changes. At 0.1 N m
    the motors saturate, the grip is that torque (about 2-5 N at a fingertip,
    10-100 times the test's forces on 0.01-1 kg objects) and a constructed pinch
    holds under 0.5 mm pose perturbations, where 0.5 N m or more does not
    (see tests/sim).

    ``armature`` (kg m^2, MuJoCo only): rotor inertia added to every finger joint.
    MuJoCo integrates a saturated drive explicitly: on a 1e-6 kg m^2 link, 0.1 N m
    changes the joint speed by 50 rad/s a step and the finger chatters. With 1e-3
    the step is 0.5 rad/s and a free finger follows the first-order approach above
    (within 0.02 rad over the 1 s close); pybullet's velocity motor needs none.
    """

    stiffness: float = 1000.0
    damping: float = 200.0
    max_force: float = 0.1
    max_force_prismatic: float = 5.0
    velocity_gain: float = 1.0
    armature: float = 1e-3

    def position_gain(self, dt: float) -> float:
        """pybullet's positionGain for physics step ``dt`` (s), capped at 1 (reach the target in one step)."""
        return min(1.0, dt * self.stiffness / self.damping)


@dataclass(frozen=True)
class SimConfig:
    """Every parameter of the six-direction test and of the filter stage.

    Times in s, lengths in m. ``time_step`` is the control step; each is
    ``substeps`` physics steps of ``time_step / substeps`` (the external force is
    applied before every physics step: pybullet clears it after each).
    ``open_delta`` / ``close_delta`` of None take the hand spec's controller values.
    ``solver_iterations``: pybullet's PGS iterations a physics step (its default,
    50). The reference PhysX validator uses 8 TGS position iterations; PGS needs
    several times more: on optimised Shadow grasps, 20 iterations keep 95 % of the
    reference profile's outcomes of 100 but lose a quarter of the strict
    successes, 50 keep 97 % and 80 %. ``force_substeps`` / ``force_solver_iterations``
    (pybullet only; None: the closing's ``substeps`` / ``solver_iterations``) give the
    force phases a coarser physics step or fewer iterations than the closing (cheaper;
    they change outcomes as much as any change of the physics: docs/physics_engines.md,
    "Speed of the pybullet test"). ``friction_anchor`` turns on pybullet's positional friction correction (static
    friction that holds without creeping, like PhysX's anchored patch friction of
    the reference validator; without it a pinched object drifts under a constant
    force). ``density`` of None keeps the object file's mass (which already uses 500 kg/m^3);
    a value rescales mass and inertia to it. Grasps whose initial penetration exceeds
    ``max_penetration`` are not simulated (failure ``penetration``; None: simulate all).
    ``stop_on_failure`` ends a grasp's simulation after the first force phase whose
    displacement reaches the threshold; the later phases' displacements are NaN
    (success is the same either way). ``stop_at_threshold`` (with ``stop_on_failure``)
    ends that phase too at the first control step whose displacement reaches the
    threshold; its ``displacement_m`` is then the displacement at that step.
    ``settle_steps`` > 0 ends a force phase early once the grasp is at rest under its
    force: over the last ``settle_steps`` control steps the object's position moved less than
    ``settle_tolerance`` (m), its orientation less than ``settle_angle_tolerance`` (rad) and
    every revolute joint less than ``settle_joint_tolerance`` (rad; None: ``settle_tolerance``;
    a joint creeping that much under its drive has about twice as far left to go; prismatic
    joints, in m, are held to ``settle_tolerance``); its displacement
    is then the one at that step, and the next phase starts from there (a trajectory
    repeats the resting state over the skipped steps). ``contact_distance`` is the filter stage's
    touch distance for surface coverage. ``engines``: the simulators that run the test
    (pybullet always, the reference; ``mujoco`` beside it, :mod:`.mujoco_world`; default both,
    so every grasp carries a second opinion);
    ``success_rule`` says which decides ``success`` (``both``: held in both).
    ``protocols``: the label sets; ``six_direction`` (always: the contract's) and
    ``dexgraspbench`` (BODex's benchmark in MuJoCo, :mod:`.dexgraspbench`, its own fixed
    parameters). ``mujoco_impratio`` and ``mujoco_condim``: the
    MuJoCo world's friction-to-normal impedance ratio and contact dimension (see
    :mod:`.mujoco_world`).
    """

    time_step: float = 0.01
    substeps: int = 2
    close_duration: float = 1.0
    force_duration: float = 1.0
    directions: tuple[str, ...] = DIRECTIONS
    displacement_threshold: float = 0.02
    drive: DriveConfig = field(default_factory=DriveConfig)
    solver_iterations: int = 50
    force_substeps: int | None = None
    force_solver_iterations: int | None = None
    friction_anchor: bool = True
    open_delta: float | None = None
    close_delta: float | None = None
    density: float | None = None
    max_penetration: float | None = 0.01
    max_linear_speed: float = 20.0
    max_angular_speed: float = 1000.0
    stop_on_failure: bool = True
    stop_at_threshold: bool = True
    settle_steps: int = 10
    settle_tolerance: float = 3e-5
    settle_angle_tolerance: float | None = 1e-3
    settle_joint_tolerance: float | None = 1e-2
    contact_distance: float = 0.005
    engines: tuple[str, ...] = ("pybullet", "mujoco")
    success_rule: str = "pybullet"
    protocols: tuple[str, ...] = ("six_direction",)
    mujoco_impratio: float = 100.0
    mujoco_condim: int = 3
    reference: SimProfile = REFERENCE
    strict: SimProfile = STRICT

    def __post_init__(self):
        def bad(name, expected, got):
            raise InputError(None, f"sim.{name}", expected, got)

        for name in ("time_step", "close_duration", "force_duration", "displacement_threshold",
                     "max_linear_speed", "max_angular_speed", "contact_distance"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                bad(name, "a positive number", v)
        if not (isinstance(self.substeps, int) and self.substeps >= 1):
            bad("substeps", "an integer >= 1", self.substeps)
        if (not self.engines or any(e not in ENGINES for e in self.engines) or "pybullet" not in self.engines
                or len(set(self.engines)) != len(self.engines)):
            bad("engines", f"a list of distinct engines from {list(ENGINES)} that includes pybullet (the reference)",
                list(self.engines))
        if self.success_rule not in SUCCESS_RULES:
            bad("success_rule", f"one of {list(SUCCESS_RULES)}", self.success_rule)
        if self.success_rule in ("mujoco", "both") and "mujoco" not in self.engines:
            bad("success_rule", f"a rule whose engines run (sim.engines is {list(self.engines)})", self.success_rule)
        if (not self.protocols or any(p not in PROTOCOLS for p in self.protocols) or "six_direction" not in self.protocols
                or len(set(self.protocols)) != len(self.protocols)):
            bad("protocols", f"a list of distinct protocols from {list(PROTOCOLS)} that includes six_direction",
                list(self.protocols))
        if not (isinstance(self.mujoco_impratio, (int, float)) and self.mujoco_impratio >= 1):
            bad("mujoco_impratio", "a number >= 1", self.mujoco_impratio)
        if self.mujoco_condim not in (3, 4, 6):
            bad("mujoco_condim", "3, 4 or 6", self.mujoco_condim)
        if not (isinstance(self.settle_steps, int) and not isinstance(self.settle_steps, bool) and self.settle_steps >= 0):
            bad("settle_steps", "an integer >= 0 (0: every phase runs its full duration)", self.settle_steps)
        if not (isinstance(self.settle_tolerance, (int, float)) and self.settle_tolerance > 0):
            bad("settle_tolerance", "a positive distance in m", self.settle_tolerance)
        for name, what in (("settle_angle_tolerance", "the object's turn"),
                           ("settle_joint_tolerance", "a revolute joint's move")):
            v = getattr(self, name)
            if v is not None and not (isinstance(v, (int, float)) and not isinstance(v, bool) and v > 0):
                bad(name, f"a positive angle in rad ({what} over settle_steps), or null (settle_tolerance)", v)
        for name in ("force_substeps", "force_solver_iterations"):
            v = getattr(self, name)
            if v is not None and not (isinstance(v, int) and not isinstance(v, bool) and v >= 1):
                bad(name, "an integer >= 1 or null (the closing's value)", v)
        if not (isinstance(self.solver_iterations, int) and self.solver_iterations >= 1):
            bad("solver_iterations", "an integer >= 1", self.solver_iterations)
        if not self.directions or any(d not in DIRECTIONS for d in self.directions):
            bad("directions", f"a non-empty list of {list(DIRECTIONS)}", list(self.directions))
        for name in ("open_delta", "close_delta"):
            v = getattr(self, name)
            if v is not None and not (0.0 <= v <= 1.0):
                bad(name, "a fraction in [0, 1] or null (the hand spec's value)", v)
        if self.density is not None and not self.density > 0:
            bad("density", "a positive density in kg/m^3 or null", self.density)
        if self.max_penetration is not None and not self.max_penetration > 0:
            bad("max_penetration", "a positive depth in m or null", self.max_penetration)
        for p in (self.reference, self.strict):
            for k in ("hand_friction", "object_friction", "force_per_mass"):
                if not getattr(p, k) >= 0:
                    bad(f"{p.name}.{k}", "a non-negative number", getattr(p, k))
        d = self.drive
        for k in ("stiffness", "damping", "max_force", "max_force_prismatic"):
            if not getattr(d, k) > 0:
                bad(f"drive.{k}", "a positive number", getattr(d, k))
        if not d.armature >= 0:
            bad("drive.armature", "a non-negative number", d.armature)

    # ------------------------------------------------------------------ derived
    @property
    def dt(self) -> float:
        """Physics step (s)."""
        return self.time_step / self.substeps

    @property
    def force_step_count(self) -> int:
        """Physics steps of a control step in the force phases."""
        return self.substeps if self.force_substeps is None else self.force_substeps

    @property
    def force_dt(self) -> float:
        """Physics step (s) of the force phases."""
        return self.time_step / self.force_step_count

    @property
    def force_iterations(self) -> int:
        """pybullet's solver iterations in the force phases."""
        return self.solver_iterations if self.force_solver_iterations is None else self.force_solver_iterations

    def controller_deltas(self, spec) -> tuple[float, float]:
        """The (open, close) deltas the test drives a hand with: ``open_delta`` / ``close_delta`` where
        set, else the hand spec's ``controller`` values (``spec``: a :class:`~cedex.hands.spec.HandSpec`)."""
        return (float(spec.controller_open if self.open_delta is None else self.open_delta),
                float(spec.controller_close if self.close_delta is None else self.close_delta))

    @property
    def close_steps(self) -> int:
        """Control steps of the closing phase."""
        return max(1, int(round(self.close_duration / self.time_step)))

    @property
    def force_steps(self) -> int:
        """Control steps of each force phase."""
        return max(1, int(round(self.force_duration / self.time_step)))

    @property
    def profiles(self) -> tuple[SimProfile, SimProfile]:
        return (self.reference, self.strict)

    # ------------------------------------------------------------------ building
    @classmethod
    def from_dict(cls, data: Any, file: str | Path | None = None) -> "SimConfig":
        """Build from a mapping; nested ``drive``, ``reference`` and ``strict`` mappings override fields."""
        if data is None:
            data = {}
        if not isinstance(data, dict):
            raise InputError(file, "sim", "a mapping of settings", type(data).__name__)
        data = dict(data)
        reject_unknown_keys(data, field_names(cls), "sim", file)
        if "drive" in data:
            data["drive"] = _sub(DriveConfig, DriveConfig(), data["drive"], "sim.drive", file)
        for name, base in (("reference", REFERENCE), ("strict", STRICT)):
            if name in data:
                data[name] = _sub(SimProfile, base, data[name], f"sim.{name}", file, fixed=("name",))
        for name, vocab in (("directions", DIRECTIONS), ("engines", ENGINES), ("protocols", PROTOCOLS)):
            if name in data:
                if not isinstance(data[name], (list, tuple)):
                    raise InputError(file, f"sim.{name}", f"a list of {list(vocab)}", data[name])
                data[name] = tuple(str(d) for d in data[name])
        try:
            return cls(**data)
        except InputError as e:
            raise InputError(file, e.field, e.expected, e.got) from None

    @classmethod
    def from_yaml(cls, path: str | Path) -> "SimConfig":
        """A YAML file holding a ``sim:`` mapping (or the mapping itself)."""
        from ..settings import section_of

        return cls.from_dict(section_of(path, "sim"), path)

    def to_dict(self) -> dict:
        d = asdict(self)
        d["directions"] = list(self.directions)
        d["engines"] = list(self.engines)
        d["protocols"] = list(self.protocols)
        return d

    def with_(self, **kw) -> "SimConfig":
        return replace(self, **kw)


def _sub(cls, base, data, where: str, file, fixed: tuple[str, ...] = ()):
    if not isinstance(data, dict):
        raise InputError(file, where, "a mapping", type(data).__name__)
    reject_unknown_keys(data, field_names(cls) - set(fixed), where, file)
    for k, v in data.items():
        if not isinstance(v, (int, float)) or isinstance(v, bool):
            raise InputError(file, f"{where}.{k}", "a number", v)
    return replace(base, **{k: float(v) for k, v in data.items()})


def controller_targets(q: np.ndarray, lower: np.ndarray, upper: np.ndarray, closing: np.ndarray,
                       open_delta: float, close_delta: float) -> tuple[np.ndarray, np.ndarray]:
    """The grasp controller's start and target: q (..., D) -> (q_open, q_close), both (..., D).

    ``closing`` (D,) is +1 where closing moves a joint toward its upper limit, -1
    toward its lower limit, 0 where the controller leaves it at q. Each joint moves
    the fraction ``open_delta`` of its way to the opening limit, and ``close_delta``
    of its way to the closing limit: q_open = q + open (opening_limit - q),
    q_close = q + close (closing_limit - q). q is clamped to the limits first.
    """
    q = np.clip(np.asarray(q, dtype=np.float64), lower, upper)
    closing = np.asarray(closing, dtype=np.float64)
    close_lim = np.where(closing > 0, upper, lower)
    open_lim = np.where(closing > 0, lower, upper)
    moved = closing != 0
    q_open = np.where(moved, q + open_delta * (open_lim - q), q)
    q_close = np.where(moved, q + close_delta * (close_lim - q), q)
    return q_open, q_close
