"""The hand as the simulator loads it: one URDF, or one URDF per finger chain.

With the wrist fixed, the fingers do not move each other: each chain hanging
from the rigid palm has its own dynamics. pybullet's cost per constraint row
(motors and contacts) grows with the number of degrees of freedom of the body
the row acts on, so a 22-DOF hand costs several times more per step than five
4-DOF fingers with the same contacts. ``split=True`` therefore writes the rigid
palm group (the root and every link fixed to it) as one body and every movable
chain that starts from it as another, each with its base at the wrist frame (a
shapeless stub root, the chain's first joint carrying the fixed transform from
the wrist). The link frames are the model's, as with
:func:`cedex.hands.export.export_tree_urdf`; the simulator fixes every body's
base at the wrist pose and lets no two hand bodies collide.

A capsule collides as one ``<capsule radius length>`` element (pybullet's and MuJoCo's URDF readers
both take it; ``length`` is the distance between the two sphere centres, as in the model), the
model's shape exactly. Standard URDF has no capsule, so the published URDF
(:func:`cedex.hands.export.export_urdf`) writes a cylinder and two spheres, which pybullet loads as
three shapes, the cylinder a 64-vertex hull (within 0.05 mm of it at a 1 cm radius): on Shadow's
train grasps of the default run the one capsule made pybullet's test about a third faster and
MuJoCo's about a fifth (docs/physics_engines.md, "One capsule, not three shapes").
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from ..hands.tree import KinematicTree, Link

STUB = "__wrist"


def rigid_group(tree: KinematicTree) -> dict[str, np.ndarray]:
    """Links rigidly attached to the root -> their (4, 4) frame in the root frame."""
    root = tree.root()
    out = {root: np.eye(4)}
    stack = [root]
    while stack:
        n = stack.pop()
        for j in tree.children(n):
            if not j.movable:
                out[j.child] = out[n] @ j.origin
                stack.append(j.child)
    return out


def split_tree(tree: KinematicTree) -> list[KinematicTree]:
    """[palm group, chain 1, chain 2, ...]; chains in joint order, each rooted at a shapeless stub at the wrist."""
    rigid = rigid_group(tree)
    starts = [j for j in tree.joints if j.movable and j.parent in rigid]
    palm = tree.without([j.child for j in starts]) if starts else tree
    parts = [KinematicTree(f"{tree.name}__palm", dict(palm.links), list(palm.joints), tree.source)]
    for k, j in enumerate(starts):
        sub = tree.subtree(j.child)
        first = replace(j, parent=STUB, origin=rigid[j.parent] @ j.origin)
        links = {STUB: Link(STUB)}
        links.update(sub.links)
        parts.append(KinematicTree(f"{tree.name}__chain{k}", links, [first] + list(sub.joints), tree.source))
    return parts


def export_sim_urdfs(tree: KinematicTree, out_dir: str | Path, name: str, split: bool = True) -> list[Path]:
    """Write the URDF(s) the simulator loads: [whole hand], or [palm group, chain 1, ...]. A capsule collision
    shape is written as one ``<capsule>`` (see the module's docstring)."""
    from ..hands.export import export_tree_urdf

    out_dir = Path(out_dir)
    if not split:
        return [export_tree_urdf(tree, out_dir, name, native_capsules=True)]
    return [export_tree_urdf(t, out_dir, t.name, native_capsules=True) for t in split_tree(tree)]
