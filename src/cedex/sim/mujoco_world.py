"""The MuJoCo world of one hand x object: the same test as :mod:`.world`, an independent engine.

Built with ``mujoco.MjSpec``: every URDF of the exported hand (:mod:`.hand_urdf`;
MuJoCo's URDF reader keeps collision geoms only, ``discardvisual``) is attached
under the world as a fixed-base tree; the object is a free body of the same
convex parts as the pybullet object (one mesh geom each), with the record's
mass, centre of mass and principal inertia given explicitly, its body frame
being the object frame (so ``xpos`` is the object frame's origin).

The same SimConfig drives it: physics step ``time_step / substeps``, gravity
off, every movable joint a position actuator with the reference PD (force =
stiffness x error - damping x velocity, the PhysX drive of the reference
validator that pybullet's velocity motor imitates) clamped to ``max_force``
(``max_force_prismatic`` on prismatic joints), the test's force in
``xfrc_applied`` (applied at the centre of mass, kept for the whole phase).
The implicit-in-velocity integrator keeps the stiff drives on 10 g links stable.
Differences that are MuJoCo's own: contact friction is the larger of the two
geoms' (pybullet multiplies them; with the profiles' equal values MuJoCo gets
3.0 / 1.0 as the reference PhysX validator does, pybullet 9.0 / 1.0), contacts are
soft (its default solref/solimp) with elliptic friction cones, made stiff against slip by
``mujoco_impratio`` (100: at MuJoCo's default 1, and at 10, the constructed Allegro and
Shadow pinches creep out under the squeeze), ``mujoco_condim`` 3 (sliding friction only:
torsional friction, 4, held fewer optimised sphere grasps and fewer shifted Shadow pinches),
a grasp that starts a few millimetres deep is pushed out harder than in pybullet, convex-convex contacts give several points
(``multiccd``, on by default in MuJoCo 4), its Newton solver ignores ``solver_iterations`` and
``friction_anchor`` (its friction is static within the constraint's softness).

Hand bodies collide with the object only (contype/conaffinity). MuJoCo turns a URDF
``<mimic>`` into an equality constraint; those are removed and every follower joint gets
its own drive toward its coupled target instead, as pybullet (which ignores mimic) does. A grasp moves
the hand's root bodies to the wrist pose in the model and resets the data:
MuJoCo keeps no contact history, so a grasp's result does not depend on the
grasps run before.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError
from .protocol import SimConfig, SimProfile
from .world import HandAsset, scaled_record

_HAND_TYPE, _OBJECT_AFFINITY = 2, 2  # hand geoms: contype 2, conaffinity 0; object: contype 0, conaffinity 2


def _hand_spec(urdf: str):
    """One exported URDF as an MjSpec; mesh files made absolute (MuJoCo resolves them against meshdir)."""
    import mujoco

    path = Path(urdf)
    if not path.exists():
        raise InputError(urdf, None, "an existing hand URDF", "no such file")
    spec = mujoco.MjSpec.from_file(str(path))
    for mesh in spec.meshes:
        f = Path(mesh.file)
        if not f.is_absolute():
            cand = [path.parent / f, path.parent / spec.meshdir / f.name] + list(path.parent.glob(f"*/{f.name}"))
            found = next((c for c in cand if c.exists()), None)
            if found is None:
                raise InputError(urdf, "mesh", "mesh files beside the URDF", str(f))
            mesh.file = str(found.resolve())
    return spec


def build_spec(hand: HandAsset, record, config: SimConfig):
    """The MjSpec of the hand (roots at the identity, moved per grasp) and the object at the identity."""
    import mujoco

    from ..objects.mass import principal_axes
    from ..rotations import matrix_to_quat_wxyz_np

    spec = mujoco.MjSpec()
    spec.option.timestep = config.dt
    spec.option.gravity = [0.0, 0.0, 0.0]
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = config.mujoco_impratio
    for k, urdf in enumerate(hand.urdfs):
        sub = _hand_spec(urdf)
        frame = spec.worldbody.add_frame()
        frame.attach_body(sub.worldbody.first_body(), f"h{k}/", "")
    for g in spec.geoms:
        g.contype, g.conaffinity, g.condim = _HAND_TYPE, 0, config.mujoco_condim
    for eq in list(spec.equalities):  # URDF <mimic>: followers get their own drives, as in pybullet
        spec.delete(eq)
    joints = {j.name.split("/", 1)[1]: j for j in spec.joints}
    missing = [n for n in hand.model_joint_names if n not in joints]
    if missing:
        raise InputError(hand.urdfs[0], "joints", f"the hand model's joints {list(hand.model_joint_names)}",
                         f"URDFs without {missing}")
    d = config.drive
    for r, name in enumerate(hand.model_joint_names):
        j = joints[name]
        j.armature = d.armature
        act = spec.add_actuator(name=f"drive/{name}", target=j.name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.set_to_position(kp=d.stiffness, kv=d.damping)
        limit = d.max_force_prismatic if hand.prismatic[r] else d.max_force
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = [-limit, limit]
    body = spec.worldbody.add_body(name="object")
    body.add_freejoint(name="object")
    moments, axes = principal_axes(record.inertia)
    body.explicitinertial = True
    body.mass = float(record.mass)
    body.ipos = [float(x) for x in record.com]
    body.iquat = [float(x) for x in matrix_to_quat_wxyz_np(axes)]
    body.inertia = [float(max(m, 1e-12)) for m in moments]
    parts = record.collision
    for i in range(parts.n_parts):
        p = parts.part(i)
        spec.add_mesh(name=f"part_{i:03d}", uservert=np.asarray(p.vertices, np.float64).ravel().tolist(),
                      userface=np.asarray(p.faces, np.int64).ravel().tolist())
        body.add_geom(name=f"object/part_{i:03d}", type=mujoco.mjtGeom.mjGEOM_MESH, meshname=f"part_{i:03d}",
                      contype=0, conaffinity=_OBJECT_AFFINITY, condim=config.mujoco_condim, density=0.0)
    return spec


class MujocoWorld:
    """One compiled MuJoCo model and its data; the interface of :class:`.world.SimWorld`
    that :func:`.six_direction.run_six_direction` uses."""

    def __init__(self, hand: HandAsset, record, config: SimConfig):
        import mujoco

        self.mj = mujoco
        self.hand_asset = hand
        self.config = config
        self.record = self._scaled(record)
        self.mass = float(self.record.mass)
        self.model = self._spec().compile()
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.obj = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "object")
        self._roots = [b for b in range(1, m.nbody) if m.body_parentid[b] == 0 and b != self.obj]
        jid = {m.joint(j).name.split("/", 1)[1]: j for j in range(m.njnt) if "/" in m.joint(j).name}
        self._qadr = np.array([m.jnt_qposadr[jid[n]] for n in hand.model_joint_names], dtype=np.int64)  # (J,)
        self._act_qadr = np.array([m.jnt_qposadr[jid[n]] for n in hand.joint_names], dtype=np.int64)  # (D,)
        fj = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "object")
        self._vadr = int(m.jnt_dofadr[fj])
        self._padr = int(m.jnt_qposadr[fj])
        self._hand_geoms = m.geom_bodyid != self.obj
        self._force = np.zeros(3)

    def _scaled(self, record):
        """The object record as simulated (mass and inertia at ``sim.density``); protocols may override."""
        return scaled_record(record, self.config.density)

    def _spec(self):
        """The MjSpec to compile (:func:`build_spec`); protocols with other settings override it."""
        return build_spec(self.hand_asset, self.record, self.config)

    def close(self) -> None:
        """Nothing to release (kept for the interface of :class:`.world.SimWorld`)."""

    def __enter__(self) -> "MujocoWorld":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def reset(self, wrist_pos: np.ndarray, wrist_quat_xyzw: np.ndarray, q_model: np.ndarray,
              q_target_model: np.ndarray, profile: SimProfile) -> None:
        """Hand roots at the wrist pose, joints (J,) at ``q_model`` driven toward ``q_target_model`` (J,),
        object at rest at the identity, the profile's friction."""
        m, d = self.model, self.data
        x, y, z, w = (float(v) for v in wrist_quat_xyzw)
        for b in self._roots:
            m.body_pos[b] = wrist_pos
            m.body_quat[b] = (w, x, y, z)
        m.geom_friction[self._hand_geoms, 0] = profile.hand_friction
        m.geom_friction[~self._hand_geoms, 0] = profile.object_friction
        self.mj.mj_resetData(m, d)
        d.qpos[self._qadr] = q_model
        d.ctrl[:] = q_target_model
        self._force = np.zeros(3)
        self.mj.mj_forward(m, d)

    def step(self, force: np.ndarray | None = None) -> int:
        """One control step: ``substeps`` physics steps with the world-frame force (N) at the COM; returns their
        number (``force_substeps`` and ``force_solver_iterations`` are pybullet's)."""
        xfrc = self.data.xfrc_applied[self.obj]
        xfrc[:] = 0.0
        if force is not None:
            xfrc[:3] = force
        self.mj.mj_step(self.model, self.data, nstep=self.config.substeps)
        return self.config.substeps

    def blown(self) -> bool:
        """Non-finite object velocity, or faster than the config's limits."""
        vx, vy, vz, wx, wy, wz = self.data.qvel[self._vadr:self._vadr + 6].tolist()  # plain floats: every step
        cfg = self.config
        # a NaN or infinite component makes its squared speed NaN or inf, and fails the comparison
        return not (vx * vx + vy * vy + vz * vz <= cfg.max_linear_speed ** 2
                    and wx * wx + wy * wy + wz * wz <= cfg.max_angular_speed ** 2)

    def object_position(self) -> np.ndarray:
        """The object frame's origin (3,) in the world (= the initial object frame): the free joint's
        position (``xpos`` is one step old after ``mj_step``, which integrates after the kinematics)."""
        return self.data.qpos[self._padr:self._padr + 3].copy()

    def object_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Object frame position (3,) and orientation (4,) wxyz."""
        return self.object_position(), self.data.qpos[self._padr + 3:self._padr + 7].copy()

    def actuated_positions(self) -> np.ndarray:
        """Joint positions (D,) in q order."""
        return self.data.qpos[self._act_qadr].copy()

    def contact_count(self) -> int:
        """Contact points now (all are hand x object: no other pair collides); the collision pass is
        rerun for the current state (``mj_step`` leaves the contacts of the state before it)."""
        self.mj.mj_forward(self.model, self.data)
        return int(self.data.ncon)
