"""Read an MJCF file (via MuJoCo's compiler) into a :class:`KinematicTree`.

MuJoCo places a hinge at ``jnt_pos`` inside its body; URDF rotates about the child
frame's origin. A joint off the body origin therefore becomes a pivot link at the
joint followed by a fixed joint back to the body frame, which reproduces MuJoCo's
kinematics exactly. Joint equality constraints (``<equality><joint>``) become
mimic couplings. pytorch-kinematics' own MJCF reader is not used (it fails on
hinge joints with MuJoCo 3+).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..errors import SpecError
from ..rotations import make_transform_np, quat_wxyz_to_matrix_np
from .tree import Geometry, Joint, KinematicTree, Link, Mimic, check_limits

# mjtJoint, mjtGeom and mjtEq values (stable across MuJoCo 2.x-4.x)
_FREE, _BALL, _SLIDE, _HINGE = 0, 1, 2, 3
_GEOM_PLANE, _GEOM_HFIELD, _GEOM_SPHERE, _GEOM_CAPSULE, _GEOM_ELLIPSOID, _GEOM_CYLINDER, _GEOM_BOX, _GEOM_MESH = (
    0, 1, 2, 3, 4, 5, 6, 7,
)
_EQ_JOINT = 2


def _pose(pos, quat) -> np.ndarray:
    return make_transform_np(quat_wxyz_to_matrix_np(np.asarray(quat, dtype=np.float64)), np.asarray(pos, dtype=np.float64))


def parse_mjcf(path: str | Path) -> KinematicTree:
    """Compile the MJCF with MuJoCo and convert bodies, joints and geoms."""
    import mujoco

    file = Path(path).resolve()
    if not file.exists():
        raise SpecError(file, None, "an existing MJCF file", "no such file")
    try:
        m = mujoco.MjModel.from_xml_path(str(file))
    except Exception as e:  # MuJoCo raises ValueError with its compiler message
        raise SpecError(file, None, "an MJCF file MuJoCo can compile", str(e).strip()) from None

    def name_of(objtype, i: int, prefix: str) -> str:
        n = mujoco.mj_id2name(m, objtype, i)
        return n if n else f"{prefix}{i}"

    body_names = [name_of(mujoco.mjtObj.mjOBJ_BODY, b, "body_") for b in range(m.nbody)]
    joint_names = [name_of(mujoco.mjtObj.mjOBJ_JOINT, j, "joint_") for j in range(m.njnt)]

    links: dict[str, Link] = {}
    joints: list[Joint] = []
    top = [b for b in range(1, m.nbody) if m.body_parentid[b] == 0]
    use_world = len(top) != 1
    if use_world:
        links["world"] = Link("world")

    for b in range(1, m.nbody):
        bname = body_names[b]
        links[bname] = Link(bname)
        parent = int(m.body_parentid[b])
        if parent == 0 and not use_world:
            # The single top body is the root; a free joint on it is the floating wrist.
            for k in range(m.body_jntnum[b]):
                jt = int(m.jnt_type[m.body_jntadr[b] + k])
                if jt != _FREE:
                    raise SpecError(
                        file, f"joint '{joint_names[m.body_jntadr[b] + k]}'",
                        "no joint on the root body other than a free joint", "a joint on the root body",
                    )
            continue
        parent_name = "world" if parent == 0 else body_names[parent]
        rel = _pose(m.body_pos[b], m.body_quat[b])
        jadr, jnum = int(m.body_jntadr[b]), int(m.body_jntnum[b])
        if jnum == 0:
            joints.append(Joint(f"{bname}__fixed", "fixed", parent_name, bname, rel))
            continue
        prev, pending = parent_name, rel
        for k in range(jnum):
            jid = jadr + k
            jname = joint_names[jid]
            jt = int(m.jnt_type[jid])
            if jt in (_FREE, _BALL):
                raise SpecError(file, f"joint '{jname}' type", "hinge or slide joints inside the hand", "free" if jt == _FREE else "ball")
            pivot = np.asarray(m.jnt_pos[jid], dtype=np.float64)
            axis = np.asarray(m.jnt_axis[jid], dtype=np.float64)
            limited = bool(m.jnt_limited[jid]) if hasattr(m, "jnt_limited") else True
            lo, hi = (float(m.jnt_range[jid][0]), float(m.jnt_range[jid][1]))
            kind = "revolute" if jt == _HINGE else "prismatic"
            if (lo, hi) != (0.0, 0.0):  # a range given (MuJoCo leaves an inverted one unlimited)
                check_limits(file, f"joint '{jname}' range", lo, hi, moved=False)
            if not limited:
                if jt == _HINGE:
                    kind, lo, hi = "continuous", -math.pi, math.pi
                else:
                    raise SpecError(file, f"joint '{jname}' range", "a limited slide joint", "unlimited")
            child = bname if (k == jnum - 1 and np.allclose(pivot, 0)) else f"{bname}__{jname}"
            origin = pending @ make_transform_np(np.eye(3), pivot)
            joints.append(Joint(jname, kind, prev, child, origin, axis, lo, hi))
            if child != bname:
                links[child] = Link(child)
            prev, pending = child, make_transform_np(np.eye(3), -pivot)
        if prev != bname:
            joints.append(Joint(f"{bname}__body", "fixed", prev, bname, pending))

    for g in range(m.ngeom):
        b = int(m.geom_bodyid[g])
        if b == 0:
            continue
        gt = int(m.geom_type[g])
        origin = _pose(m.geom_pos[g], m.geom_quat[g])
        size = m.geom_size[g]
        gname = name_of(mujoco.mjtObj.mjOBJ_GEOM, g, "geom_")
        if gt == _GEOM_SPHERE:
            geo = Geometry("sphere", origin, (float(size[0]),))
        elif gt == _GEOM_CAPSULE:
            geo = Geometry("capsule", origin, (float(size[0]), 2 * float(size[1])))
        elif gt == _GEOM_CYLINDER:
            geo = Geometry("cylinder", origin, (float(size[0]), 2 * float(size[1])))
        elif gt == _GEOM_BOX:
            geo = Geometry("box", origin, tuple(2 * float(s) for s in size[:3]))
        elif gt == _GEOM_MESH:
            mid = int(m.geom_dataid[g])
            va, vn = int(m.mesh_vertadr[mid]), int(m.mesh_vertnum[mid])
            fa, fn = int(m.mesh_faceadr[mid]), int(m.mesh_facenum[mid])
            geo = Geometry(
                "mesh", origin, (),
                vertices=np.asarray(m.mesh_vert[va:va + vn], dtype=np.float64).copy(),
                faces=np.asarray(m.mesh_face[fa:fa + fn], dtype=np.int64).copy(),
            )
        else:
            raise SpecError(
                file, f"geom '{gname}' type", "sphere, capsule, cylinder, box or mesh on a hand body",
                {_GEOM_PLANE: "plane", _GEOM_HFIELD: "hfield", _GEOM_ELLIPSOID: "ellipsoid"}.get(gt, str(gt)),
            )
        link = links[body_names[b]]
        visual_only = int(m.geom_contype[g]) == 0 and int(m.geom_conaffinity[g]) == 0
        link.visual.append(geo)
        if not visual_only:
            link.collision.append(geo)

    by_name = {j.name: j for j in joints}
    for e in range(m.neq):
        if int(m.eq_type[e]) != _EQ_JOINT:
            continue
        j1, j2 = int(m.eq_obj1id[e]), int(m.eq_obj2id[e])
        if j2 < 0:
            continue
        coef = np.asarray(m.eq_data[e][:5])
        if np.any(np.abs(coef[2:]) > 1e-12):
            raise SpecError(file, f"equality on joint '{joint_names[j1]}'", "a linear joint coupling", "a polynomial")
        follower = by_name.get(joint_names[j1])
        if follower is not None:
            follower.mimic = Mimic(joint_names[j2], float(coef[1]), float(coef[0]))

    tree = KinematicTree(file.stem, links, joints, str(file))
    tree.validate()
    return tree
