"""Derive a hand spec from a URDF or MJCF model alone (``cedex hands onboard``).

The kinematic tree is cut into rigid bodies (links joined by fixed joints); the
palm is the first body where the tree branches into moving chains; each chain
(palm to leaf) is a finger. Its bodies become phalanges from the tip back
(distal, intermediate, proximal; bodies at the chain's base that sit inside the
palm's box stay with the palm). The approach direction, the thumb and the order
of the fingers across the palm come from forward kinematics at the model's rest
pose, so a person only checks and edits the result.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import SpecError
from .geometry import geometry_mesh
from .tree import KinematicTree, joint_motion, rigid_body_groups

PALM_BOX_MARGIN = 0.002  # m: a base phalanx within this of the palm's box belongs to the palm
GRASP_DEPTH = 0.06  # m in front of the palm centre: the point closing moves the tips toward


def load_model(path: str | Path) -> KinematicTree:
    """A URDF (``.urdf``) or MJCF (``.xml``, ``.mjcf``) file -> its kinematic tree, meshes checked."""
    from .urdf import check_mesh_files, parse_urdf

    file = Path(path).expanduser().resolve()
    if not file.exists():
        raise SpecError(file, None, "an existing URDF or MJCF file", "no such file")
    if file.suffix.lower() == ".urdf":
        tree = parse_urdf(file)
    elif file.suffix.lower() in (".xml", ".mjcf"):
        from .mjcf import parse_mjcf

        tree = parse_mjcf(file)
    else:
        raise SpecError(file, None, "a .urdf, .xml or .mjcf model file", file.suffix or "no suffix")
    check_mesh_files(tree)
    if not any(j.movable for j in tree.joints):
        raise SpecError(file, "joints", "at least one movable joint (revolute, continuous or prismatic)", "none")
    return tree


# ---------------------------------------------------------------------- structure


def rigid_bodies(tree: KinematicTree) -> dict[str, str]:
    """Each link -> the top link of its rigid body (links joined by fixed joints are one body)."""
    return {n: top for top, links in rigid_body_groups(tree).items() for n in links}


def body_links(tree: KinematicTree, bodies: dict[str, str], top: str) -> list[str]:
    """The links of the body whose top link is ``top``, in tree order."""
    return [n for n in tree.descendants(top) if bodies[n] == top]


def moving_children(tree: KinematicTree, bodies: dict[str, str], top: str):
    """The movable joints that leave the body ``top``."""
    links = set(body_links(tree, bodies, top))
    return [j for j in tree.joints if j.parent in links and j.movable]


def find_palm(tree: KinematicTree, bodies: dict[str, str], wrist_link: str | None) -> str:
    """The palm body: the given wrist link's, else the first body (from the root) with two or
    more moving chains (virtual wrist joints and a forearm above it are left out)."""
    if wrist_link is not None:
        if wrist_link not in tree.links:
            raise SpecError(tree.source, "--wrist-link", f"a link of the model ({', '.join(sorted(tree.links)[:8])}, ...)", wrist_link)
        return bodies[wrist_link]
    top = bodies[tree.root()]
    while True:
        kids = moving_children(tree, bodies, top)
        if len(kids) != 1:
            break
        top = bodies[kids[0].child]
    if len(moving_children(tree, bodies, top)) < 2:
        raise SpecError(
            tree.source, "joints",
            "a palm with two or more moving finger chains (or pass --wrist-link)", "a single chain",
        )
    return top


@dataclass
class Phalanx:
    """One robot phalanx: rigid bodies moved by ``joints`` (shapeless pivot bodies joined to it)."""

    links: list[str]
    joints: list[str]


@dataclass
class Chain:
    """One finger: its phalanges from the palm outward and the joints that move them."""

    phalanges: list[Phalanx]

    @property
    def joints(self) -> list[str]:
        return [j for p in self.phalanges for j in p.joints]

    @property
    def links(self) -> list[str]:
        return [n for p in self.phalanges for n in p.links]


def finger_chains(tree: KinematicTree, bodies: dict[str, str], palm: str) -> list[Chain]:
    """The moving chains below the palm, one per finger, as phalanges.

    A pivot body (no shapes, or a next joint within 1 mm of its own: the middle of a
    two-axis joint such as a knuckle or the thumb's base) joins the body after it;
    shapeless bodies at the tip join the last phalanx.
    """
    frames = link_frames(tree, {})
    chains = []
    for j0 in moving_children(tree, bodies, palm):
        steps: list[tuple[list[str], str, bool]] = []  # (body links, joint into it, pivot)
        joint = j0
        while True:
            top = bodies[joint.child]
            links = body_links(tree, bodies, top)
            kids = moving_children(tree, bodies, top)
            if len(kids) > 1:
                raise SpecError(
                    tree.source, f"link '{top}'",
                    "one moving chain per finger below the palm (pass --wrist-link at the branch)",
                    f"{len(kids)} chains ({', '.join(k.name for k in kids)})",
                )
            shaped = any(tree.links[n].collision for n in links)
            short = bool(kids) and np.linalg.norm(
                (frames[kids[0].parent] @ kids[0].origin)[:3, 3] - frames[top][:3, 3]) < 1e-3
            steps.append((links, joint.name, (not shaped) or short))
            if not kids:
                break
            joint = kids[0]
        units: list[Phalanx] = []
        pending = Phalanx([], [])
        for links, jname, pivot in steps:
            pending.links += links
            pending.joints.append(jname)
            if not pivot:
                units.append(pending)
                pending = Phalanx([], [])
        if pending.joints:
            if units and not any(tree.links[n].collision for n in pending.links):
                units[-1].links += pending.links
                units[-1].joints += pending.joints
            else:
                units.append(pending)
        chains.append(Chain(units))
    return chains


# ---------------------------------------------------------------------- kinematics


def link_frames(tree: KinematicTree, q: dict[str, float]) -> dict[str, np.ndarray]:
    """Each link's (4, 4) frame in the root frame at joint values ``q`` (mimic joints follow
    their leaders; joints not in ``q`` are at 0)."""
    by_name = {j.name: j for j in tree.joints}

    def value(name: str) -> float:
        j = by_name[name]
        if j.mimic is not None and j.mimic.leader in by_name:
            return j.mimic.multiplier * value(j.mimic.leader) + j.mimic.offset
        return float(q.get(name, 0.0))

    out = {tree.root(): np.eye(4)}
    by_child = tree.joint_by_child()
    for n in tree.descendants(tree.root())[1:]:
        j = by_child[n]
        t = out[j.parent] @ j.origin
        if j.movable:
            t = t @ joint_motion(j, value(j.name))
        out[n] = t
    return out


def link_points(tree: KinematicTree, link: str) -> np.ndarray:
    """Points on a link's collision shapes (vertices of their meshes or hulls), link frame: (M, 3)."""
    pts = []
    for g in tree.links[link].collision:
        v = np.asarray(geometry_mesh(g).vertices)
        pts.append(v @ g.origin[:3, :3].T + g.origin[:3, 3])
    return np.concatenate(pts) if pts else np.zeros((0, 3))


def points_at(tree: KinematicTree, frames: dict[str, np.ndarray], links) -> np.ndarray:
    """Shape points of ``links`` in the root frame: (M, 3)."""
    out = [link_points(tree, n) @ frames[n][:3, :3].T + frames[n][:3, 3] for n in links]
    return np.concatenate(out) if out else np.zeros((0, 3))


# ---------------------------------------------------------------------- the analysis


def actuated_joints(tree: KinematicTree) -> list[str]:
    """Movable joints that no ``<mimic>`` drives, in model order."""
    return [j.name for j in tree.joints if j.movable and j.mimic is None]


def rest_pose(tree: KinematicTree) -> dict[str, float]:
    """The neutral pose: every actuated joint at 0, or at the limit nearer to 0."""
    by = {j.name: j for j in tree.joints}
    return {n: float(np.clip(0.0, by[n].lower, by[n].upper)) for n in actuated_joints(tree)}


def _unit_frame_points(tree: KinematicTree, frames0: dict[str, np.ndarray], unit: Phalanx) -> np.ndarray:
    """Shape points of a phalanx in its first link's frame: (M, 3)."""
    top = unit.links[0]
    inv = np.linalg.inv(frames0[top])
    pts = [link_points(tree, n) @ (inv @ frames0[n])[:3, :3].T + (inv @ frames0[n])[:3, 3] for n in unit.links]
    return np.concatenate(pts) if pts else np.zeros((0, 3))


def tip_points(tree: KinematicTree, chains: list[Chain]) -> list[tuple[str, np.ndarray]]:
    """Each chain's fingertip: the point of its distal phalanx farthest from the phalanx's joint,
    in that phalanx's first link's frame."""
    frames0 = link_frames(tree, {})
    out = []
    for c in chains:
        u = c.phalanges[-1]
        p = _unit_frame_points(tree, frames0, u)
        far = p[int(np.argmax(np.linalg.norm(p, axis=1)))] if len(p) else np.zeros(3)
        out.append((u.links[0], far))
    return out


def tips_at(tree: KinematicTree, tips, q: dict[str, float]) -> np.ndarray:
    """Fingertips in the wrist frame at joint values ``q``: (C, 3)."""
    f = link_frames(tree, q)
    return np.array([f[n][:3, :3] @ p + f[n][:3, 3] for n, p in tips])


def moved_toward(tree: KinematicTree, chains: list[Chain], rest: dict[str, float], signs, frac: float = 1.0):
    """``rest`` with each chain's actuated joints moved ``frac`` of the way to the limit its sign names."""
    q = dict(rest)
    by = {j.name: j for j in tree.joints}
    for c, s in zip(chains, signs):
        for n in c.joints:
            if n in q:
                end = by[n].upper if s > 0 else by[n].lower
                q[n] = rest[n] + frac * (end - rest[n])
    return q


def chain_signs(tree: KinematicTree, chains: list[Chain], tips, rest: dict[str, float]) -> tuple[int, ...]:
    """Which limit closes each chain (+1 upper, -1 lower): the choice, over all chains together,
    that brings the fingertips closest together (a closed hand gathers its tips)."""
    import itertools

    best, best_spread = None, np.inf
    for signs in itertools.product((1, -1), repeat=len(chains)):
        t = tips_at(tree, tips, moved_toward(tree, chains, rest, signs))
        spread = float(((t - t.mean(0)) ** 2).sum(1).mean())
        if spread < best_spread - 1e-12:
            best, best_spread = signs, spread
    return best


@dataclass(frozen=True)
class PalmBox:
    """The palm's oriented box in the wrist frame: centre (3,), axes (3, 3) columns, half extents (3,)."""

    centre: np.ndarray
    axes: np.ndarray
    half: np.ndarray

    def local(self, x: np.ndarray) -> np.ndarray:
        """Wrist-frame points (M, 3) -> box coordinates (M, 3)."""
        return (np.atleast_2d(x) - self.centre) @ self.axes

    def contains(self, x: np.ndarray, margin: float = PALM_BOX_MARGIN) -> np.ndarray:
        return np.all(np.abs(self.local(x)) <= self.half + margin, axis=1)


def palm_box(points: np.ndarray) -> PalmBox:
    """Oriented bounding box of the palm's points (M, 3); axes within 5 degrees of the wrist
    frame's are snapped to them (CAD models are drawn along their axes)."""
    import trimesh

    t = trimesh.points.PointCloud(points).bounding_box_oriented.primitive.transform
    axes = np.asarray(t[:3, :3], dtype=float).copy()
    for k in range(3):
        i = int(np.argmax(np.abs(axes[:, k])))
        if abs(axes[i, k]) > np.cos(np.radians(5)):
            axes[:, k] = 0.0
            axes[i, k] = 1.0
    if np.linalg.matrix_rank(axes) < 3:  # snapping made two axes equal: keep the box unsnapped
        axes = np.asarray(t[:3, :3], dtype=float)
    loc = points @ axes
    lo, hi = loc.min(0), loc.max(0)
    return PalmBox(axes @ ((lo + hi) / 2), axes, (hi - lo) / 2)


def approach_of(box: PalmBox, grasp: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The palm face the half-closed fingertips gather in front of (``grasp`` lies farthest
    out along its normal): its outward normal (the approach) and its centre (the palm centre)."""
    g = box.local(grasp)[0]
    k = int(np.argmax(np.abs(g) - box.half))
    sign = 1.0 if g[k] >= 0 else -1.0
    approach = sign * box.axes[:, k]
    return approach, box.centre + approach * box.half[k]


def joint_closing(tree: KinematicTree, chains: list[Chain], tips, rest: dict[str, float], signs, thumb: int,
                  approach: np.ndarray, target: np.ndarray) -> dict[str, tuple[int, str]]:
    """Each actuated joint's closing direction (+1 upper, -1 lower, 0 held) and why.

    At the neutral pose: a joint that barely moves its fingertip (under a tenth of the
    chain's fastest joint: a roll about the finger's own axis) or, on a finger, moves it
    sideways (across the plane of the approach and the finger: abduction, spread) is held.
    A finger's flexion joint whose axis is parallel to the finger's main flexion axis closes
    with the chain (``signs``, the direction that gathers the fingertips), flipped where its
    axis is reversed; any other (the thumb's) closes toward ``target`` in front of the palm.
    """
    by = {j.name: j for j in tree.joints}
    frames = link_frames(tree, rest)
    t0 = tips_at(tree, tips, rest)
    out: dict[str, tuple[int, str]] = {}
    for ci, c in enumerate(chains):
        names = [n for n in c.joints if n in rest]
        vel, axis = {}, {}
        for n in names:
            j = by[n]
            h = 1e-4 if rest[n] + 1e-4 <= j.upper else -1e-4
            q = dict(rest)
            q[n] = rest[n] + h
            vel[n] = (tips_at(tree, [tips[ci]], q)[0] - t0[ci]) / h
            axis[n] = frames[j.child][:3, :3] @ (j.axis / np.linalg.norm(j.axis))
        fastest = max((np.linalg.norm(v) for v in vel.values()), default=0.0)
        base = (frames[by[c.joints[0]].parent] @ by[c.joints[0]].origin)[:3, 3]
        to_target = (target - t0[ci]) / max(np.linalg.norm(target - t0[ci]), 1e-12)
        # the finger's flexion plane holds the approach and the finger; a finger along the
        # approach (an opposed gripper's) flexes toward the thumb instead
        along = t0[ci] - base
        along = along - (along @ approach) * approach
        if np.linalg.norm(along) < 0.3 * np.linalg.norm(t0[ci] - base):
            along = t0[thumb] - t0[ci]
            along = along - (along @ approach) * approach
        side = np.cross(approach, along)
        side = side / max(np.linalg.norm(side), 1e-12)
        flex = []
        for n in names:
            speed = float(np.linalg.norm(vel[n]))
            if speed < 0.1 * fastest or speed < 1e-9:
                out[n] = (0, f"held: moves the fingertip little at rest ({speed / max(fastest, 1e-12):.2f} of the chain's fastest joint)")
            elif ci != thumb and abs(float(vel[n] @ side)) / speed > 0.7:
                out[n] = (0, f"held: moves the fingertip sideways (cosine {abs(float(vel[n] @ side)) / speed:.2f} across the finger)")
            else:
                flex.append(n)
        rev = [n for n in flex if by[n].kind != "prismatic" and ci != thumb]
        ref = None
        if rev:
            w = np.array([axis[n] for n in rev])
            ref = np.linalg.svd(w)[2][0]
            ref = ref if (w @ ref).sum() >= 0 else -ref
        for n in flex:
            dot = float(axis[n] @ ref) if ref is not None and n in rev else 0.0
            if abs(dot) >= 0.9:
                s = signs[ci] * (1 if dot > 0 else -1)
                out[n] = (s, "with the chain (its axis " + ("parallel" if dot > 0 else "reversed") +
                          " to the finger's flexion axis; the chain closes toward its " +
                          ("upper" if signs[ci] > 0 else "lower") + " limits)")
                continue
            cos = float(vel[n] @ to_target) / float(np.linalg.norm(vel[n]))
            if abs(cos) >= 0.1:
                out[n] = (1 if cos > 0 else -1, f"the upper limit takes the fingertip {'toward' if cos > 0 else 'away from'} "
                          f"the grasp point (cosine {cos:+.2f})")
            else:
                out[n] = (signs[ci], f"unclear (cosine {cos:+.2f}): with the chain")
    return out


def closed_pose(tree: KinematicTree, rest: dict[str, float], closing: dict[str, tuple[int, str]],
                frac: float = 1.0) -> dict[str, float]:
    """Every closing joint ``frac`` of the way from rest to its closing limit, the held ones at rest."""
    by = {j.name: j for j in tree.joints}
    q = dict(rest)
    for n, (s, _) in closing.items():
        if s:
            q[n] = rest[n] + frac * ((by[n].upper if s > 0 else by[n].lower) - rest[n])
    return q


OPPOSITION_RATIO = 0.7  # closing brings the thumb's tip this much nearer the others' (or more)
THUMB_TIE = 1.1  # a thumb must stand this much farther from the other tips than the runner-up


def chain_label(c: Chain) -> str:
    """A chain's name in messages: its first joint and its last link."""
    return f"{c.joints[0]}..{c.links[-1]}"


def find_thumb(tree: KinematicTree, chains: list[Chain], tips, rest: dict[str, float], closed: dict[str, float],
               thumb: str | None) -> tuple[int, str]:
    """The thumb's chain index and how it was chosen.

    The thumb is the chain whose fingertip stands farthest from the other fingertips at rest
    and which opposes them: closing brings it at least 30 % nearer their centre. ``thumb``
    (a link or joint of a chain) overrides.
    """
    if thumb is not None:
        for i, c in enumerate(chains):
            if thumb in c.links or thumb in c.joints:
                return i, f"given (--thumb {thumb})"
        raise SpecError(tree.source, "--thumb", "a link or joint of a finger chain "
                        f"({'; '.join(chain_label(c) for c in chains)})", thumb)
    t0 = tips_at(tree, tips, rest)
    t1 = tips_at(tree, tips, closed)
    n = len(chains)
    gap = np.array([min(np.linalg.norm(t0[i] - t0[k]) for k in range(n) if k != i) for i in range(n)])
    ratio = np.ones(n)
    for i in range(n):
        others = [k for k in range(n) if k != i]
        d0 = np.linalg.norm(t0[i] - t0[others].mean(0))
        d1 = np.linalg.norm(t1[i] - t1[others].mean(0))
        ratio[i] = d1 / max(d0, 1e-9)
    order = np.argsort(-gap, kind="stable")
    best = int(order[0])
    if ratio[best] > OPPOSITION_RATIO:
        raise SpecError(
            tree.source, "fingers",
            "a chain that opposes the others (closing brings its tip nearer theirs); none does "
            f"(closest: {chain_label(chains[best])}, distance ratio {ratio[best]:.2f}): pass --thumb CHAIN "
            f"with a link or joint of the thumb ({'; '.join(chain_label(c) for c in chains)})",
            "no opposable chain",
        )
    how = (f"farthest fingertip from the others at rest ({gap[best] * 1000:.0f} mm) and opposing them "
           f"(closing takes it to {ratio[best]:.2f} of its distance to their centre)")
    if n > 1 and gap[order[1]] * THUMB_TIE > gap[best] and ratio[order[1]] <= OPPOSITION_RATIO:
        how += (f"; {chain_label(chains[int(order[1])])} is as good a thumb "
                f"({gap[order[1]] * 1000:.0f} mm): the first in model order is taken, --thumb chooses")
        best = int(min(order[0], order[1]))
    return best, how


def finger_order(tree: KinematicTree, chains: list[Chain], thumb: int, approach: np.ndarray) -> tuple[list[int], str]:
    """The other chains ordered from the index side to the little-finger side, and why.

    Across the palm (the main direction of the fingers' joint positions, perpendicular to the approach)
    the index is the finger nearest the thumb; where the thumb sits in the middle (opposed
    grippers) the right-hand rule decides: the index side is d x approach, d the direction
    from the thumb to the fingers.
    """
    frames = link_frames(tree, {})
    by = {j.name: j for j in tree.joints}

    def base(c: Chain) -> np.ndarray:
        """The mean of the chain's joint positions: its line along the palm."""
        return np.mean([(frames[by[n].parent] @ by[n].origin)[:3, 3] for n in c.joints], axis=0)

    others = [i for i in range(len(chains)) if i != thumb]
    if len(others) <= 1:
        return others, "one finger besides the thumb"
    flat = np.eye(3) - np.outer(approach, approach)
    b = np.array([flat @ base(chains[i]) for i in others])
    centre = b.mean(0)
    u = np.linalg.svd(b - centre)[2][0]
    half = max(np.abs((b - centre) @ u).max(), 1e-9)
    off = float((flat @ base(chains[thumb]) - centre) @ u)
    if abs(off) > 0.25 * half:
        u = u if off > 0 else -u
        why = "the index is the finger nearest the thumb across the palm"
    else:
        d = flat @ (centre - base(chains[thumb]))
        side = np.cross(d, approach)
        u = u if side @ u >= 0 else -u
        why = "the thumb sits between them: right-hand rule (index side = thumb-to-fingers x approach)"
    return sorted(others, key=lambda i: -float(b[others.index(i)] @ u)), why


def palm_phalanges(tree: KinematicTree, chain: Chain, box: PalmBox, frames: dict[str, np.ndarray]) -> int:
    """How many phalanges at the chain's base belong to the palm: those that end inside the
    palm's box (their next joint is in it) or whose centre is in it (metacarpals, spread
    knuckles, finger bases sunk in the palm). At least one phalanx stays on the finger."""
    by = {j.name: j for j in tree.joints}
    k = 0
    while k < len(chain.phalanges) - 1:
        u = chain.phalanges[k]
        nxt = by[chain.phalanges[k + 1].joints[0]]
        end = (frames[nxt.parent] @ nxt.origin)[:3, 3]
        pts = points_at(tree, frames, u.links)
        centre = (pts.min(0) + pts.max(0)) / 2 if len(pts) else end
        if not (box.contains(end)[0] or box.contains(centre)[0]):
            break
        k += 1
    return k


HUMAN_FINGERS = {1: [["index", "middle", "ring", "little"]],
                 2: [["index", "middle"], ["ring", "little"]],
                 3: [["index"], ["middle"], ["ring", "little"]],
                 4: [["index"], ["middle"], ["ring"], ["little"]]}


def phalanx_groups(n: int) -> list[list[str]]:
    """n robot phalanges (from the base) -> the human phalanges each takes: the last is the
    distal, the one before the intermediate, every other the proximal; with two, the first
    takes proximal + intermediate; with one, all three."""
    if n == 1:
        return [["proximal", "intermediate", "distal"]]
    if n == 2:
        return [["proximal", "intermediate"], ["distal"]]
    return [["proximal"]] * (n - 2) + [["intermediate"], ["distal"]]


@dataclass(frozen=True)
class OnboardPart:
    name: str
    links: tuple[str, ...]
    human: tuple[str, ...]
    joints: tuple[str, ...] = ()


@dataclass
class Onboarding:
    """What ``onboard`` derived from a model, with the reasons a person needs to check it."""

    model: Path
    tree: KinematicTree  # the wrist link's subtree
    wrist_link: str
    chains: list[Chain]
    thumb: int
    order: list[int]
    rest: dict[str, float]
    closing: dict[str, tuple[int, float]]
    approach: np.ndarray
    centre: np.ndarray
    parts: list[OnboardPart]
    notes: dict[str, str]
    opposition: tuple[str, float] | None = None  # the thumb's base joint and its most opposed value


def onboard(path: str | Path, wrist_link: str | None = None, thumb: str | None = None) -> Onboarding:
    """Derive parts, palm, closing directions and the neutral pose from a model file alone."""
    file = Path(path).expanduser().resolve()
    full = load_model(file)
    palm = find_palm(full, rigid_bodies(full), wrist_link)
    tree = full.subtree(palm)
    bodies = rigid_bodies(tree)
    chains = finger_chains(tree, bodies, palm)
    if not chains:
        raise SpecError(file, "joints", f"movable joints below the wrist link '{palm}'", "none")
    rest = rest_pose(tree)
    tips = tip_points(tree, chains)
    signs = chain_signs(tree, chains, tips, rest)
    closed = moved_toward(tree, chains, rest, signs)
    frames = link_frames(tree, rest)
    palm_links = body_links(tree, bodies, palm)
    pts = points_at(tree, frames, palm_links)
    if len(pts) < 4:
        raise SpecError(file, f"link '{palm}' collision", "collision shapes on the palm (the approach is read off its faces)", "none")
    box = palm_box(pts)
    if len(chains) == 1:
        raise SpecError(file, "joints", "two or more finger chains below the palm", "one")
    ti, thumb_how = find_thumb(tree, chains, tips, rest, closed, thumb)
    others = [i for i in range(len(chains)) if i != ti]
    # twice: the half-closed pose of the second pass keeps the held joints (spread, abduction) at rest
    half = moved_toward(tree, chains, rest, signs, 0.5)
    for _ in range(2):
        t1 = tips_at(tree, tips, half)
        grasp = (t1[ti] + t1[others].mean(0)) / 2  # the thumb weighs as much as the other fingers
        approach, centre = approach_of(box, grasp)
        closing = joint_closing(tree, chains, tips, rest, signs, ti, approach, centre + GRASP_DEPTH * approach)
        half = closed_pose(tree, rest, closing, 0.5)
    order, order_how = finger_order(tree, chains, ti, approach)
    if len(order) > 4:
        raise SpecError(file, "fingers", "at most four fingers besides the thumb", f"{len(order)}")
    parts = [OnboardPart("palm", tuple(palm_links), ("palm",))]
    to_palm = []
    for rank, ci in enumerate([ti] + order):
        c = chains[ci]
        k = 0 if ci == ti else palm_phalanges(tree, c, box, frames)
        for u in c.phalanges[:k]:
            to_palm.append(u)
        units = c.phalanges[k:]
        digits = ["thumb"] if ci == ti else HUMAN_FINGERS[len(order)][rank - 1]
        groups = phalanx_groups(len(units))
        merged: list[tuple[list[str], list[Phalanx]]] = []
        for g, u in zip(groups, units):
            if merged and merged[-1][0] == g:
                merged[-1][1].append(u)
            else:
                merged.append((g, [u]))
        for g, us in merged:
            name = digits[0] if len(merged) == 1 else f"{digits[0]}_{g[0]}"
            parts.append(OnboardPart(
                name, tuple(n for u in us for n in u.links), tuple(f"{d}_{p}" for d in digits for p in g),
                tuple(j for u in us for j in u.joints),
            ))
    if to_palm:
        parts[0] = OnboardPart("palm", parts[0].links + tuple(n for u in to_palm for n in u.links), ("palm",),
                               tuple(j for u in to_palm for j in u.joints))
    notes = {
        "palm": f"the first body with two or more moving chains ({len(chains)} chains)"
        if wrist_link is None else f"given (--wrist-link {wrist_link})",
        "thumb": thumb_how,
        "order": order_how,
        "approach": "outward normal of the palm box's face in front of which the half-closed fingertips gather",
        "to_palm": ", ".join(n for u in to_palm for n in u.links) or "none",
    }
    opposition = thumb_opposition(tree, chains[ti], rest, closing, centre + GRASP_DEPTH * approach)
    return Onboarding(file, tree, palm, chains, ti, order, rest, closing, approach, centre, parts, notes, opposition)


def thumb_opposition(tree: KinematicTree, thumb: Chain, rest: dict[str, float], closing, target: np.ndarray,
                     samples: int = 201) -> tuple[str, float] | None:
    """The thumb's base joint and the value of it (the rest at neutral) that brings the thumb's
    tip nearest the grasp point: the opposed thumb. Only for a thumb with three or more closing
    joints whose base joint turns about an axis that some other one does not share (a rotation
    into opposition, not one more flexion); None otherwise or where neutral is already the best."""
    names = [n for n in thumb.joints if n in rest and closing[n][0] != 0]
    if len(names) < 3:
        return None
    by = {jj.name: jj for jj in tree.joints}
    frames = link_frames(tree, rest)
    axes = [frames[by[n].child][:3, :3] @ (by[n].axis / np.linalg.norm(by[n].axis)) for n in names]
    if min(abs(float(axes[0] @ a)) for a in axes[1:]) > 0.7:
        return None
    j = by[names[0]]
    tips = tip_points(tree, [thumb])
    best, best_d = rest[j.name], np.inf
    for v in np.linspace(j.lower, j.upper, samples):
        q = dict(rest)
        q[j.name] = float(v)
        d = float(np.linalg.norm(tips_at(tree, tips, q)[0] - target))
        if d < best_d - 1e-12:
            best, best_d = float(v), d
    if abs(best - rest[j.name]) < 0.05 * (j.upper - j.lower):
        return None
    return j.name, best
