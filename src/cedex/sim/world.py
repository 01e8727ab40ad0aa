"""The pybullet world of one hand x object: DIRECT mode, gravity off, the object frame is the world frame.

The hand's bodies (see :mod:`.hand_urdf`: the whole hand, or its palm group and
one body per finger chain; each body's base pose is the wrist pose) have fixed
bases at the grasp's wrist pose; the object is a dynamic body of its convex
parts (:func:`cedex.objects.collision.load_into_pybullet`) at the identity
pose, so grasps (stored in the object frame) need no transform. Collision
filter groups let hand bodies touch the object and never each other: the hand's
self-collision is not simulated (the optimiser's self-penetration energy keeps
fingers apart), and the chains of a split hand overlap at their joints.

The URDFs and the object are loaded once per world (reloading them costs 30-60
ms a grasp). Every grasp starts from a ``saveState`` snapshot taken right after
loading, after deleting every contact pair of the previous grasp (``restoreState``
keeps them, and their stale contact points, warm-start impulses and friction
anchors changed the next grasp's result), with pybullet's overlapping pairs
sorted (``deterministicOverlappingPairs``): a grasp's result does not depend on
which grasps the world ran before (the tests check the same bits in any order,
in a fresh world, and with any number of worker processes).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..errors import InputError
from .protocol import SimConfig, SimProfile, controller_targets

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class HandAsset:
    """What the simulator needs of a hand; plain numpy, so it pickles to worker processes.

    ``coupling_matrix`` (J, D) and ``coupling_offset`` (J,) map actuated q (D) to
    every movable joint of the URDF (J, followers of coupled joints included):
    pybullet ignores ``<mimic>``, so followers get their own drive targets.
    """

    name: str
    urdfs: tuple[str, ...]  # one URDF, or [palm group, chain 1, ...] (see .hand_urdf)
    joint_names: tuple[str, ...]  # actuated, the order of q
    model_joint_names: tuple[str, ...]
    coupling_matrix: np.ndarray  # (J, D)
    coupling_offset: np.ndarray  # (J,)
    prismatic: np.ndarray  # (J,) bool: the drive's force limit is in N there, N m elsewhere
    lower: np.ndarray  # (D,)
    upper: np.ndarray  # (D,)
    closing_direction: np.ndarray  # (D,)
    open_delta: float
    close_delta: float

    @classmethod
    def from_model(cls, model, urdfs, config: SimConfig | None = None) -> "HandAsset":
        """From a :class:`~cedex.hands.model.HandModel` and the URDF(s) of it (a path or a list:
        :func:`.hand_urdf.export_sim_urdfs`); deltas from the spec unless ``config`` overrides."""
        if isinstance(urdfs, (str, Path)):
            urdfs = [urdfs]
        cfg = config or SimConfig()
        np64 = lambda t: t.detach().cpu().double().numpy()  # noqa: E731
        # the model's float64 couplings and limits when it has them (its tensors are in its own dtype):
        # the drive targets then do not depend on the dtype the model was loaded in
        A, b = model.coupling_np
        lo, hi = model.limits_np
        kinds = {j.name: j.kind for j in model.tree.joints}
        open_delta, close_delta = cfg.controller_deltas(model.spec)
        return cls(
            name=model.name,
            urdfs=tuple(str(Path(u).resolve()) for u in urdfs),
            joint_names=tuple(model.joint_names),
            model_joint_names=tuple(model.model_joint_names),
            coupling_matrix=np.asarray(A, dtype=np.float64),
            coupling_offset=np.asarray(b, dtype=np.float64),
            prismatic=np.array([kinds[n] == "prismatic" for n in model.model_joint_names], dtype=bool),
            lower=np.asarray(lo, dtype=np.float64),
            upper=np.asarray(hi, dtype=np.float64),
            closing_direction=np64(model.closing_direction),
            open_delta=open_delta,
            close_delta=close_delta,
        )

    @property
    def dof(self) -> int:
        return len(self.joint_names)

    @property
    def prismatic_actuated(self) -> np.ndarray:
        """(D,) bool: the actuated joints that are prismatic (their positions are in m), in q order."""
        kind = dict(zip(self.model_joint_names, self.prismatic))
        return np.array([bool(kind[n]) for n in self.joint_names], dtype=bool)

    def model_joint_values(self, q: np.ndarray) -> np.ndarray:
        """Actuated (..., D) -> every movable URDF joint (..., J)."""
        return np.asarray(q, dtype=np.float64) @ self.coupling_matrix.T + self.coupling_offset

    def targets(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(q_open, q_close), each (..., D): the controller's start and drive target."""
        return controller_targets(q, self.lower, self.upper, self.closing_direction, self.open_delta, self.close_delta)


def scaled_record(record, density: float | None):
    """``record`` with mass and inertia rescaled to ``density`` (kg/m^3); itself when None."""
    if density is None or density == record.density:
        return record
    k = float(density) / float(record.density)
    return replace(record, mass=record.mass * k, inertia=np.asarray(record.inertia) * k, density=float(density))


class SimWorld:
    """One pybullet DIRECT client holding the hand and the object.

    Call :meth:`reset` before each grasp, then step with :meth:`step`.
    """

    def __init__(self, hand: HandAsset, record, config: SimConfig):
        import pybullet as p

        self.p = p
        self.hand_asset = hand
        self.config = config
        self.record = scaled_record(record, config.density)
        self.client = p.connect(p.DIRECT)
        try:
            self._build()
        except Exception:
            p.disconnect(self.client)
            raise

    # ------------------------------------------------------------------ set-up
    def _build(self) -> None:
        p, cid, cfg = self.p, self.client, self.config
        from ..objects.collision import load_into_pybullet

        p.resetSimulation(physicsClientId=cid)
        p.setGravity(0.0, 0.0, 0.0, physicsClientId=cid)
        p.setPhysicsEngineParameter(
            fixedTimeStep=cfg.dt,
            numSubSteps=0,  # we step each physics step ourselves (the force must be re-applied before each)
            numSolverIterations=cfg.solver_iterations,
            deterministicOverlappingPairs=1,  # sorted contact pairs: results independent of history
            physicsClientId=cid,
        )
        self.bodies: list[int] = []
        where: dict[str, tuple[int, int]] = {}  # joint name -> (body, pybullet joint index)
        self.body_links: list[tuple[int, int]] = []  # every (body, link) of the hand, base = -1
        for urdf in self.hand_asset.urdfs:
            if not Path(urdf).exists():
                raise InputError(urdf, None, "an existing hand URDF", "no such file")
            body = p.loadURDF(urdf, [0, 0, 0], [0, 0, 0, 1], useFixedBase=True, physicsClientId=cid)
            self.bodies.append(body)
            self.body_links.append((body, -1))
            for i in range(p.getNumJoints(body, physicsClientId=cid)):
                info = p.getJointInfo(body, i, physicsClientId=cid)
                where[info[1].decode()] = (body, i)
                self.body_links.append((body, i))
        missing = [n for n in self.hand_asset.model_joint_names if n not in where]
        if missing:
            raise InputError(self.hand_asset.urdfs[0], "joints",
                             f"the hand model's joints {list(self.hand_asset.model_joint_names)}", f"a URDF without {missing}")
        # per body: the model joints (indices into model_joint_names) and their pybullet indices
        self._drives = []
        for body in self.bodies:
            rows = [r for r, n in enumerate(self.hand_asset.model_joint_names) if where[n][0] == body]
            if rows:
                self._drives.append((body, rows, [where[self.hand_asset.model_joint_names[r]][1] for r in rows]))
        self._actuated = [where[n] for n in self.hand_asset.joint_names]  # (D,) (body, joint)
        # read per body (one getJointStates call each: the settling check reads the joints every control step)
        self._actuated_by_body = [(b, [j for bb, j in self._actuated if bb == b]) for b in self.bodies
                                  if any(bb == b for bb, _ in self._actuated)]
        read = [(b, j) for b, joints in self._actuated_by_body for j in joints]
        self._actuated_order = np.array([read.index(bj) for bj in self._actuated], dtype=np.int64)  # read -> q order
        self.obj = load_into_pybullet(self.record, cid)
        info = p.getDynamicsInfo(self.obj, -1, physicsClientId=cid)
        self._com_local = np.asarray(info[3], dtype=np.float64)
        self._com_orn_local = np.asarray(info[4], dtype=np.float64)
        self._com_inverse = p.invertTransform(info[3], info[4])
        # dynamics that every grasp shares; friction is set per profile in reset()
        anchor = 1 if cfg.friction_anchor else 0
        # the hand's bodies touch the object, never each other (no self-collision; chains of one hand overlap at joints)
        # nothing may fall asleep: a held object at rest would stop responding to the test's forces
        awake = p.ACTIVATION_STATE_WAKE_UP | p.ACTIVATION_STATE_DISABLE_SLEEPING
        for body, link in self.body_links:
            p.changeDynamics(body, link, restitution=0.0, frictionAnchor=anchor, physicsClientId=cid)
            p.setCollisionFilterGroupMask(body, link, 1, 2, physicsClientId=cid)
        for body in self.bodies:
            p.changeDynamics(body, -1, activationState=awake, physicsClientId=cid)
        p.changeDynamics(self.obj, -1, restitution=0.0, linearDamping=0.0, angularDamping=0.0,
                         frictionAnchor=anchor, activationState=awake, physicsClientId=cid)
        p.setCollisionFilterGroupMask(self.obj, -1, 2, 1, physicsClientId=cid)
        self._state = p.saveState(physicsClientId=cid)
        self._forcing = False  # the force phases' solver settings are on (see _begin_force_phases)
        self.mass = float(self.record.mass)

    def close(self) -> None:
        if self.client is not None:
            try:
                self.p.disconnect(self.client)
            except Exception:  # pragma: no cover - already gone
                pass
            self.client = None

    def __enter__(self) -> "SimWorld":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self):  # pragma: no cover - best effort
        try:
            self.close()
        except Exception:
            pass

    # ------------------------------------------------------------------ one grasp
    def reset(self, wrist_pos: np.ndarray, wrist_quat_xyzw: np.ndarray, q_model: np.ndarray,
              q_target_model: np.ndarray, profile: SimProfile) -> None:
        """Restore the snapshot (object at rest at the identity pose), place the hand at the wrist pose with joints at ``q_model`` (J,),
        drive every joint toward ``q_target_model`` (J,), set the profile's friction."""
        p, cid, cfg = self.p, self.client, self.config
        self._flush_contacts()
        p.restoreState(self._state, physicsClientId=cid)
        pos = [float(x) for x in wrist_pos]
        orn = [float(x) for x in wrist_quat_xyzw]
        for body in self.bodies:
            p.resetBasePositionAndOrientation(body, pos, orn, physicsClientId=cid)
        for body, link in self.body_links:
            p.changeDynamics(body, link, lateralFriction=profile.hand_friction, physicsClientId=cid)
        p.changeDynamics(self.obj, -1, lateralFriction=profile.object_friction, physicsClientId=cid)
        for body, rows, joints in self._drives:
            for r, j in zip(rows, joints):
                p.resetJointState(body, j, float(q_model[r]), 0.0, physicsClientId=cid)
        self._target = np.asarray(q_target_model, dtype=np.float64)
        if self._forcing:  # the previous grasp ended in its force phases: the closing's step and iterations again
            self._set_solver(cfg.dt, cfg.solver_iterations)
        self._forcing = False
        self._drive(cfg.dt)

    def _drive(self, dt: float) -> None:
        """Every joint's position motor toward the grasp's target, its gain for physics step ``dt`` (s)."""
        p, cid, cfg = self.p, self.client, self.config
        gain = cfg.drive.position_gain(dt)
        for body, rows, joints in self._drives:
            n = len(joints)
            p.setJointMotorControlArray(
                body, joints, p.POSITION_CONTROL,
                targetPositions=[float(self._target[r]) for r in rows],
                targetVelocities=[0.0] * n,
                forces=[cfg.drive.max_force_prismatic if self.hand_asset.prismatic[r] else cfg.drive.max_force
                        for r in rows],
                positionGains=[gain] * n,
                velocityGains=[cfg.drive.velocity_gain] * n,
                physicsClientId=cid,
            )

    def _set_solver(self, dt: float, iterations: int) -> None:
        self.p.setPhysicsEngineParameter(fixedTimeStep=dt, numSolverIterations=iterations, physicsClientId=self.client)

    def _begin_force_phases(self) -> None:
        """The force phases' physics step and solver iterations (``force_substeps``, ``force_solver_iterations``),
        where they differ from the closing's; the drives' gains follow the step."""
        cfg = self.config
        self._forcing = True
        if (cfg.force_dt, cfg.force_iterations) != (cfg.dt, cfg.solver_iterations):
            self._set_solver(cfg.force_dt, cfg.force_iterations)
            if cfg.force_dt != cfg.dt:
                self._drive(cfg.force_dt)

    def _flush_contacts(self) -> None:
        """Forget the previous grasp's contacts. ``restoreState`` resets the bodies but not the
        broadphase pairs and their contact manifolds (points, warm-start impulses, friction
        anchors), which a new grasp near the same spot would reuse, and the broadphase drops stale
        pairs only a few per step. Taking the object out of every collision group and running one
        collision pass deletes every pair with it at once (all contacts of this world involve the
        object), so each grasp starts with no contact history."""
        p, cid = self.p, self.client
        p.setCollisionFilterGroupMask(self.obj, -1, 0, 0, physicsClientId=cid)
        p.performCollisionDetection(physicsClientId=cid)
        p.setCollisionFilterGroupMask(self.obj, -1, 2, 1, physicsClientId=cid)

    def step(self, force: np.ndarray | None = None) -> int:
        """One control step: physics steps (``substeps`` while closing, ``force_substeps`` under a force), the
        world-frame force (N) applied at the COM before each. Returns the number of physics steps."""
        p, cid = self.p, self.client
        if force is None:
            n = self.config.substeps
        else:
            if not self._forcing:
                self._begin_force_phases()
            n = self.config.force_step_count
        for _ in range(n):
            if force is not None:
                com, _ = p.getBasePositionAndOrientation(self.obj, physicsClientId=cid)
                p.applyExternalForce(self.obj, -1, force, com, p.WORLD_FRAME, physicsClientId=cid)
            p.stepSimulation(physicsClientId=cid)
        return n

    def blown(self) -> bool:
        """Non-finite object velocity, or faster than the config's limits (plain floats: called every control step)."""
        lin, ang = self.p.getBaseVelocity(self.obj, physicsClientId=self.client)
        v2 = lin[0] * lin[0] + lin[1] * lin[1] + lin[2] * lin[2]
        w2 = ang[0] * ang[0] + ang[1] * ang[1] + ang[2] * ang[2]
        if not (math.isfinite(v2) and math.isfinite(w2)):
            return True
        return v2 > self.config.max_linear_speed ** 2 or w2 > self.config.max_angular_speed ** 2

    # ------------------------------------------------------------------ read-outs
    def object_position(self) -> np.ndarray:
        """The object frame's origin in the world (= the initial object frame), (3,)."""
        p, cid = self.p, self.client
        pos, orn = p.getBasePositionAndOrientation(self.obj, physicsClientId=cid)
        R = np.asarray(p.getMatrixFromQuaternion(orn), dtype=np.float64).reshape(3, 3)
        Rl = np.asarray(p.getMatrixFromQuaternion(self._com_orn_local.tolist()), dtype=np.float64).reshape(3, 3)
        # world_T_com = world_T_obj @ obj_T_com  =>  obj origin = com_pos - R_obj @ com_local, R_obj = R @ Rl^T
        return np.asarray(pos, dtype=np.float64) - (R @ Rl.T) @ self._com_local

    def object_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Object frame position (3,) and orientation (4,) wxyz in the world."""
        p, cid = self.p, self.client
        pos_c, orn_c = p.getBasePositionAndOrientation(self.obj, physicsClientId=cid)
        # as cedex.objects.collision.object_pose, the inverse of the inertial offset kept (read every control step)
        pos, (x, y, z, w) = p.multiplyTransforms(pos_c, orn_c, *self._com_inverse)
        return np.asarray(pos, dtype=np.float64), np.array([w, x, y, z], dtype=np.float64)

    def object_velocity(self) -> tuple[np.ndarray, np.ndarray]:
        lin, ang = self.p.getBaseVelocity(self.obj, physicsClientId=self.client)
        return np.asarray(lin, dtype=np.float64), np.asarray(ang, dtype=np.float64)

    def actuated_positions(self) -> np.ndarray:
        """Joint positions (D,) in q order."""
        p, cid = self.p, self.client
        q = [st[0] for b, joints in self._actuated_by_body for st in p.getJointStates(b, joints, physicsClientId=cid)]
        return np.asarray(q, dtype=np.float64)[self._actuated_order]

    def contact_count(self) -> int:
        p, cid = self.p, self.client
        return sum(len(p.getContactPoints(b, self.obj, physicsClientId=cid)) for b in self.bodies)
