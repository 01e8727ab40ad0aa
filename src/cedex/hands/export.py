"""Export a hand as a self-contained URDF that pybullet loads.

The root link is the wrist frame that ``wrist_pos``/``wrist_quat_wxyz`` place;
link frames are the model's, so pybullet's link frames agree with
:meth:`HandModel.forward`. Mesh collision shapes are written as their convex hulls
(the shapes the optimiser uses); visual meshes are copied as OBJ with their scale
applied. The root's inertial frame is the wrist frame, because pybullet's base
pose is the base's inertial frame. Locked joints are fixed; coupled joints keep ``<mimic>`` tags (pybullet
ignores them; the simulator drives followers itself).
"""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..io.atomic import atomic_path
from .geometry import geometry_mesh, geometry_volume, hull_of, load_mesh
from .tree import Geometry, KinematicTree, Link, tree_to_urdf


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]", "_", name)


def _inertial_xml(link: Link, density: float, at_origin: bool = False) -> str:
    """Mass from the collision shapes' volume; inertia of their bounding box.

    ``at_origin`` puts the inertial frame at the link frame: pybullet's base pose
    is the base's inertial frame, so for the root this makes it the wrist pose.
    """
    if not link.collision:
        return (
            '<inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.001"/>'
            '<inertia ixx="1e-07" ixy="0" ixz="0" iyy="1e-07" iyz="0" izz="1e-07"/></inertial>'
        )
    mass = max(0.005, density * sum(geometry_volume(g) for g in link.collision))
    pts = []
    for g in link.collision:
        m = geometry_mesh(g)
        pts.append(m.vertices @ g.origin[:3, :3].T + g.origin[:3, 3])
    pts = np.concatenate(pts)
    lo, hi = pts.min(0), pts.max(0)
    if at_origin:  # the box centred on the link origin that contains the shapes
        c, e = np.zeros(3), 2 * np.maximum(np.abs(lo), np.abs(hi))
    else:
        c, e = (lo + hi) / 2, hi - lo
    e = np.maximum(e, 1e-3)
    ixx = mass * (e[1] ** 2 + e[2] ** 2) / 12
    iyy = mass * (e[0] ** 2 + e[2] ** 2) / 12
    izz = mass * (e[0] ** 2 + e[1] ** 2) / 12
    return (
        f'<inertial><origin xyz="{c[0]:.8g} {c[1]:.8g} {c[2]:.8g}" rpy="0 0 0"/><mass value="{mass:.8g}"/>'
        f'<inertia ixx="{ixx:.8g}" ixy="0" ixz="0" iyy="{iyy:.8g}" iyz="0" izz="{izz:.8g}"/></inertial>'
    )


def export_tree_urdf(tree: KinematicTree, out_dir: str | Path, name: str, density: float = 1000.0,
                     native_capsules: bool = False) -> Path:
    """Write ``out_dir/name.urdf`` and its meshes under ``out_dir/name_meshes/``; ``native_capsules``: collision
    capsules as ``<capsule>`` (:func:`~cedex.hands.tree.tree_to_urdf`)."""
    out_dir = Path(out_dir)
    mesh_dir = out_dir / f"{name}_meshes"
    mesh_dir.mkdir(parents=True, exist_ok=True)
    links: dict[str, Link] = {}

    def write(mesh, fname: str) -> str:
        target = mesh_dir / fname
        with atomic_path(target) as tmp:
            mesh.export(tmp, file_type="obj")
        return f"{mesh_dir.name}/{fname}"

    for lname, link in tree.links.items():
        col, vis = [], []
        for i, g in enumerate(link.collision):
            if g.kind == "mesh":
                rel = write(hull_of(g), f"{_safe(lname)}_collision{i}.obj")
                g = replace(g, mesh_file=rel, mesh_scale=(1.0, 1.0, 1.0), vertices=None, faces=None)
            col.append(g)
        for i, g in enumerate(link.visual):
            if g.kind == "mesh":
                rel = write(load_mesh(g), f"{_safe(lname)}_visual{i}.obj")
                g = replace(g, mesh_file=rel, mesh_scale=(1.0, 1.0, 1.0), vertices=None, faces=None)
            vis.append(g)
        links[lname] = Link(lname, col, vis)
    out_tree = KinematicTree(name, links, tree.joints, tree.source)
    root = tree.root()
    text = tree_to_urdf(
        out_tree,
        mesh_name=lambda g: g.mesh_file,
        inertial=lambda n: _inertial_xml(tree.links[n], density, at_origin=(n == root)),
        native_capsules=native_capsules,
    )
    target = out_dir / f"{name}.urdf"
    with atomic_path(target) as tmp:
        tmp.write_text(text)
    return target


def export_urdf(name_or_path, out_dir: str | Path, density: float = 1000.0) -> Path:
    """``cedex hands export-urdf NAME DIR``: the hand's model, as the simulator uses it."""
    from .registry import load_spec

    spec = load_spec(name_or_path)
    tree = spec.build_tree()
    return export_tree_urdf(tree, out_dir, spec.name, density)


__all__ = ["export_urdf", "export_tree_urdf", "Geometry"]
