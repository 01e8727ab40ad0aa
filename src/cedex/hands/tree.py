"""A robot hand's kinematic tree: links with geometry, joints with origins, axes, limits.

Every model source (URDF, MJCF, a spec's built-in description) is turned into this
one structure; pruning, re-rooting and joint locking happen here, and the cleaned
tree is written back out as URDF (for pytorch-kinematics and for the simulator).
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable, Iterable

import numpy as np

from ..errors import SpecError
from ..rotations import matrix_to_rpy_np

GEOMETRY_KINDS = ("box", "sphere", "capsule", "cylinder", "mesh")
JOINT_KINDS = ("revolute", "continuous", "prismatic", "fixed")


@dataclass(frozen=True)
class Geometry:
    """One collision or visual shape in its link's frame.

    ``size``: box (sx, sy, sz) full extents; sphere (r,); capsule (r, length of the
    cylindrical part, along local z); cylinder (r, length along local z); mesh ().
    A mesh is either a file (``mesh_file``, scaled by ``mesh_scale``) or arrays
    (``vertices (V, 3)``, ``faces (F, 3)``) already in the geometry frame.
    """

    kind: str
    origin: np.ndarray = field(default_factory=lambda: np.eye(4))
    size: tuple[float, ...] = ()
    mesh_file: str | None = None
    mesh_scale: tuple[float, float, float] = (1.0, 1.0, 1.0)
    vertices: np.ndarray | None = None
    faces: np.ndarray | None = None


@dataclass
class Link:
    name: str
    collision: list[Geometry] = field(default_factory=list)
    visual: list[Geometry] = field(default_factory=list)


@dataclass(frozen=True)
class Mimic:
    """``q[joint] = multiplier * q[leader] + offset``."""

    leader: str
    multiplier: float = 1.0
    offset: float = 0.0


@dataclass
class Joint:
    name: str
    kind: str
    parent: str
    child: str
    origin: np.ndarray = field(default_factory=lambda: np.eye(4))
    axis: np.ndarray = field(default_factory=lambda: np.array([1.0, 0.0, 0.0]))
    lower: float = 0.0
    upper: float = 0.0
    effort: float = 10.0
    velocity: float = 5.0
    mimic: Mimic | None = None

    @property
    def movable(self) -> bool:
        return self.kind != "fixed"


def check_limits(file: str | Path | None, field_name: str, lower: float, upper: float, moved: bool = True) -> None:
    """Joint limits are finite and ordered; a joint the spec moves needs lower < upper (a range to move in)."""
    if not (math.isfinite(lower) and math.isfinite(upper)) or lower > upper or (moved and not upper - lower > 1e-9):
        want = "finite limits with lower < upper (lock a joint that does not move under locked_joints)" if moved \
            else "finite limits with lower <= upper"
        raise SpecError(file, field_name, want, [float(lower), float(upper)])


def joint_motion(joint: Joint, value: float) -> np.ndarray:
    """The (4, 4) motion of ``joint`` at ``value`` (rotation or translation along its axis)."""
    t = np.eye(4)
    axis = joint.axis / np.linalg.norm(joint.axis)
    if joint.kind in ("revolute", "continuous"):
        k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
        t[:3, :3] = np.eye(3) + math.sin(value) * k + (1 - math.cos(value)) * (k @ k)
    elif joint.kind == "prismatic":
        t[:3, 3] = axis * value
    return t


@dataclass
class KinematicTree:
    """Links (in document order) and the joints that connect them."""

    name: str
    links: dict[str, Link]
    joints: list[Joint]
    source: str = "builtin"

    # ------------------------------------------------------------------ structure
    def joint_by_child(self) -> dict[str, Joint]:
        return {j.child: j for j in self.joints}

    def joint(self, name: str) -> Joint | None:
        for j in self.joints:
            if j.name == name:
                return j
        return None

    def root(self) -> str:
        children = {j.child for j in self.joints}
        roots = [n for n in self.links if n not in children]
        if len(roots) != 1:
            raise SpecError(self.source, "links", "a tree with exactly one root link", f"roots {roots}")
        return roots[0]

    def children(self, link: str) -> list[Joint]:
        return [j for j in self.joints if j.parent == link]

    def descendants(self, link: str) -> list[str]:
        """``link`` and every link below it, depth first."""
        out, stack = [], [link]
        while stack:
            n = stack.pop()
            out.append(n)
            stack.extend(reversed([j.child for j in self.children(n)]))
        return out

    def parent_link(self, link: str) -> str | None:
        j = self.joint_by_child().get(link)
        return None if j is None else j.parent

    def validate(self) -> None:
        """Every joint connects existing links; each link has at most one parent; no cycles."""
        seen_child: set[str] = set()
        names: set[str] = set()
        for j in self.joints:
            if j.name in names:
                raise SpecError(self.source, f"joint '{j.name}'", "unique joint names", "a duplicate")
            names.add(j.name)
            if j.kind not in JOINT_KINDS:
                raise SpecError(
                    self.source, f"joint '{j.name}' type", f"one of {', '.join(JOINT_KINDS)}", j.kind
                )
            for end, link in (("parent", j.parent), ("child", j.child)):
                if link not in self.links:
                    raise SpecError(self.source, f"joint '{j.name}' {end}", "a link of the model", link)
            if j.child in seen_child:
                raise SpecError(self.source, f"joint '{j.name}' child", "a link with one parent", j.child)
            seen_child.add(j.child)
            if j.movable and np.linalg.norm(j.axis) < 1e-9:
                raise SpecError(self.source, f"joint '{j.name}' axis", "a non-zero axis", list(j.axis))
        root = self.root()
        reach = set(self.descendants(root))
        if len(reach) != len(self.links):
            raise SpecError(self.source, "joints", "a connected tree", f"unreachable {sorted(set(self.links) - reach)}")

    # ------------------------------------------------------------------ edits
    def subtree(self, new_root: str) -> "KinematicTree":
        """The part of the tree below ``new_root``, whose frame becomes the model's root."""
        if new_root not in self.links:
            raise SpecError(self.source, "wrist_link", "a link of the model", new_root)
        keep = set(self.descendants(new_root))
        return KinematicTree(
            self.name,
            {n: l for n, l in self.links.items() if n in keep},
            [j for j in self.joints if j.child in keep and j.parent in keep],
            self.source,
        )

    def without(self, links: Iterable[str], field_name: str = "ignore_links") -> "KinematicTree":
        """Drop ``links`` and everything below them."""
        drop: set[str] = set()
        for i, n in enumerate(links):
            if n not in self.links:
                raise SpecError(self.source, f"{field_name}[{i}]", "a link of the model", n)
            drop.update(self.descendants(n))
        return KinematicTree(
            self.name,
            {n: l for n, l in self.links.items() if n not in drop},
            [j for j in self.joints if j.child not in drop],
            self.source,
        )

    def locked(self, values: dict[str, float], field_name: str = "locked_joints") -> "KinematicTree":
        """Turn each joint in ``values`` into a fixed joint at that value."""
        joints = []
        names = {j.name for j in self.joints}
        for n in values:
            if n not in names:
                raise SpecError(self.source, f"{field_name}.{n}", "a joint of the model", n)
        for j in self.joints:
            if j.name in values:
                if not j.movable:
                    raise SpecError(self.source, f"{field_name}.{j.name}", "a movable joint", "a fixed joint")
                j = replace(j, kind="fixed", origin=j.origin @ joint_motion(j, float(values[j.name])), mimic=None)
            joints.append(j)
        followers = [j for j in joints if j.mimic is not None and j.mimic.leader in values]
        for j in followers:
            raise SpecError(
                self.source, f"{field_name}.{j.mimic.leader}",
                f"a joint that no movable joint mimics (joint '{j.name}' follows it; lock both)", "a leader",
            )
        return KinematicTree(self.name, dict(self.links), joints, self.source)

    def copy(self) -> "KinematicTree":
        return copy.deepcopy(self)


# ---------------------------------------------------------------------- URDF writing


def _fmt(v: Iterable[float]) -> str:
    return " ".join(f"{float(x):.10g}" for x in v)


def origin_xml(t: np.ndarray) -> str:
    rpy = matrix_to_rpy_np(t[:3, :3])
    return f'<origin xyz="{_fmt(t[:3, 3])}" rpy="{_fmt(rpy)}"/>'


def _geometry_xml(g: Geometry, mesh_name: Callable[[Geometry], str] | None) -> list[str]:
    """URDF ``<geometry>`` bodies for one shape (a capsule as ``<capsule>``: see :func:`_shape_elements`)."""
    if g.kind == "capsule":
        return [f'<capsule radius="{g.size[0]:.10g}" length="{g.size[1]:.10g}"/>']
    if g.kind == "box":
        return [f'<box size="{_fmt(g.size)}"/>']
    if g.kind == "sphere":
        return [f'<sphere radius="{g.size[0]:.10g}"/>']
    if g.kind == "cylinder":
        return [f'<cylinder radius="{g.size[0]:.10g}" length="{g.size[1]:.10g}"/>']
    if g.kind == "mesh":
        if mesh_name is None:
            raise ValueError("mesh geometry needs a file name")
        return [f'<mesh filename="{mesh_name(g)}" scale="{_fmt(g.mesh_scale)}"/>']
    raise ValueError(g.kind)


def _shape_elements(g: Geometry, tag: str, mesh_name, name: str, native_capsules: bool = False) -> list[str]:
    """``native_capsules``: a capsule as one ``<capsule>`` (pybullet's and MuJoCo's extension), else a cylinder and
    two spheres (standard URDF)."""
    if g.kind == "capsule" and not native_capsules:
        r, length = g.size
        parts = [(np.eye(4), f'<cylinder radius="{r:.10g}" length="{length:.10g}"/>')]
        for s in (-1.0, 1.0):
            off = np.eye(4)
            off[2, 3] = s * length / 2
            parts.append((off, f'<sphere radius="{r:.10g}"/>'))
        return [
            f'<{tag} name="{name}_{i}">{origin_xml(g.origin @ off)}<geometry>{body}</geometry></{tag}>'
            for i, (off, body) in enumerate(parts)
        ]
    return [
        f'<{tag} name="{name}">{origin_xml(g.origin)}<geometry>{body}</geometry></{tag}>'
        for body in _geometry_xml(g, mesh_name)
    ]


def tree_to_urdf(
    tree: KinematicTree,
    *,
    geometry: bool = True,
    mesh_name: Callable[[Geometry], str] | None = None,
    inertial: Callable[[str], str] | None = None,
    collision_of: Callable[[Link], list[Geometry]] | None = None,
    native_capsules: bool = False,
) -> str:
    """Write the tree as URDF text.

    ``geometry=False`` writes bare links (what pytorch-kinematics needs for FK);
    ``native_capsules`` writes collision capsules as ``<capsule>`` (the simulators' URDFs), not a cylinder and
    two spheres;
    ``mesh_name`` maps a mesh geometry to the file name written; ``inertial``
    gives each link's ``<inertial>`` element; ``collision_of`` overrides the
    collision shapes written for a link.
    """
    out = ['<?xml version="1.0"?>', f'<robot name="{tree.name}">']
    for link in tree.links.values():
        out.append(f'  <link name="{link.name}">')
        if inertial is not None:
            out.append("    " + inertial(link.name))
        if geometry:
            for i, g in enumerate(link.visual):
                out.extend("    " + e for e in _shape_elements(g, "visual", mesh_name, f"{link.name}_visual{i}"))
            shapes = collision_of(link) if collision_of is not None else link.collision
            for i, g in enumerate(shapes):
                out.extend(
                    "    " + e for e in _shape_elements(g, "collision", mesh_name, f"{link.name}_collision{i}",
                                                   native_capsules)
                )
        out.append("  </link>")
    for j in tree.joints:
        out.append(f'  <joint name="{j.name}" type="{j.kind}">')
        out.append(f'    <parent link="{j.parent}"/>')
        out.append(f'    <child link="{j.child}"/>')
        out.append("    " + origin_xml(j.origin))
        if j.movable:
            axis = j.axis / np.linalg.norm(j.axis)
            out.append(f'    <axis xyz="{_fmt(axis)}"/>')
            out.append(
                f'    <limit lower="{j.lower:.10g}" upper="{j.upper:.10g}" effort="{j.effort:.10g}" '
                f'velocity="{j.velocity:.10g}"/>'
            )
            if j.mimic is not None:
                out.append(
                    f'    <mimic joint="{j.mimic.leader}" multiplier="{j.mimic.multiplier:.10g}" '
                    f'offset="{j.mimic.offset:.10g}"/>'
                )
        out.append("  </joint>")
    out.append("</robot>")
    return "\n".join(out) + "\n"


def source_path(path: str | Path) -> Path:
    return Path(path).expanduser().resolve()


def rigid_body_groups(tree: KinematicTree) -> dict[str, list[str]]:
    """Rigid bodies: the top link of each -> its links (joined to it by fixed joints), in tree order."""
    by_child = tree.joint_by_child()
    top: dict[str, str] = {}
    groups: dict[str, list[str]] = {}
    for n in tree.descendants(tree.root()):
        j = by_child.get(n)
        top[n] = top[j.parent] if j is not None and not j.movable else n
        groups.setdefault(top[n], []).append(n)
    return groups
