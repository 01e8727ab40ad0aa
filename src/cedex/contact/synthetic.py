"""Constructed human contact data: analytic primitives touched by capsule "fingers".

Not the training data (that is ``cedex human synthesize``'s, or real human data): this builds
small, cheap, structured data sets to test and time the CVAE and its commands before those
exist. An object is a primitive (sphere, box, cylinder, ellipsoid, capsule, torus) whose N
surface points come from farthest point sampling of dense analytic samples, like the object
ingest's. A grasp places a thumb patch on a random point and 1-4 finger patches around the
opposite point (spread along a random direction, ~19 mm apart), plus, for power grasps, the
intermediate phalanges and the palm; each part is a set of points on a capsule (a flat plate
for the palm) resting on the surface. :func:`cedex.contact.definition.contact_from_hand_points`
turns the points into the maps, exactly as for real hands.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from ..human_parts import HUMAN_PARTS
from ..io.human_contacts import HumanContacts, write_human_contacts
from ..seeding import derive_seed
from .definition import ContactDefinition, contact_from_hand_points
from .pointnet2 import farthest_point_sample

SOURCE = "cedex.contact.synthetic (constructed capsule patches on analytic primitives; test data)"
LICENCE = "MIT (constructed by CEDex)"
FINGERS = ("index", "middle", "ring", "little")
GRASP_TYPES = {
    # name: (number of fingers opposing the thumb, power grasp: intermediate phalanges + palm)
    "pinch": (1, False),
    "tripod": (2, False),
    "four_finger": (3, False),
    "power": (4, True),
}
RADIUS = {"distal": 0.008, "intermediate": 0.009, "proximal": 0.010}
HALF_LENGTH = {"distal": 0.008, "intermediate": 0.011, "proximal": 0.013}


# ----------------------------------------------------------------------------- primitives


def _unit(rng, m):
    u = rng.normal(size=(m, 3))
    return u / np.linalg.norm(u, axis=1, keepdims=True)


def _candidates(kind: str, size: dict, m: int, rng) -> tuple[np.ndarray, np.ndarray]:
    if kind == "sphere":
        u = _unit(rng, m)
        return size["radius"] * u, u
    if kind == "ellipsoid":
        r = np.asarray(size["radii"], float)
        u = _unit(rng, m)
        n = u / r
        return u * r, n / np.linalg.norm(n, axis=1, keepdims=True)
    if kind == "box":
        e = np.asarray(size["extents"], float)
        area = np.array([e[1] * e[2], e[0] * e[2], e[0] * e[1]])
        axis = rng.choice(3, size=m, p=area / area.sum())
        sign = rng.choice([-1.0, 1.0], size=m)
        p = (rng.random((m, 3)) - 0.5) * e
        p[np.arange(m), axis] = sign * e[axis] / 2
        n = np.zeros((m, 3))
        n[np.arange(m), axis] = sign
        return p, n
    if kind in ("cylinder", "capsule"):
        r, h = size["radius"], size["height"]
        end = np.pi * r * r if kind == "cylinder" else 2 * np.pi * r * r
        side = 2 * np.pi * r * h
        is_side = rng.random(m) < side / (side + 2 * end)
        th = rng.random(m) * 2 * np.pi
        p = np.stack([r * np.cos(th), r * np.sin(th), (rng.random(m) - 0.5) * h], 1)
        n = np.stack([np.cos(th), np.sin(th), np.zeros(m)], 1)
        k = ~is_side
        top = rng.random(m) < 0.5
        if kind == "cylinder":
            rad = r * np.sqrt(rng.random(m))
            p[k] = np.stack([rad * np.cos(th), rad * np.sin(th), np.where(top, h / 2, -h / 2)], 1)[k]
            n[k] = np.stack([np.zeros(m), np.zeros(m), np.where(top, 1.0, -1.0)], 1)[k]
        else:
            u = _unit(rng, m)
            u[:, 2] = np.abs(u[:, 2]) * np.where(top, 1.0, -1.0)
            p[k] = (u * r + np.stack([np.zeros(m), np.zeros(m), np.where(top, h / 2, -h / 2)], 1))[k]
            n[k] = u[k]
        return p, n
    if kind == "torus":
        R, r = size["major_radius"], size["minor_radius"]
        th, ph = [], []
        while sum(len(t) for t in th) < m:
            t = rng.random(2 * m) * 2 * np.pi
            f = rng.random(2 * m) * 2 * np.pi
            keep = rng.random(2 * m) < (R + r * np.cos(f)) / (R + r)
            th.append(t[keep])
            ph.append(f[keep])
        t, f = np.concatenate(th)[:m], np.concatenate(ph)[:m]
        n = np.stack([np.cos(f) * np.cos(t), np.cos(f) * np.sin(t), np.sin(f)], 1)
        c = np.stack([R * np.cos(t), R * np.sin(t), np.zeros(m)], 1)
        return c + r * n, n
    raise ValueError(f"unknown primitive {kind!r}")


def primitive_surface(kind: str, size: dict, n: int = 2048, seed: int = 0, oversample: int = 4):
    """n evenly spread surface points (N, 3) and unit outward normals of a centred primitive."""
    rng = np.random.default_rng(derive_seed(seed, "primitive", kind, repr(sorted(size.items()))))
    p, nrm = _candidates(kind, size, n * oversample, rng)
    idx = farthest_point_sample(torch.as_tensor(p, dtype=torch.float64)[None], n)[0].numpy()
    p, nrm = p[idx], nrm[idx]
    p = p - p.mean(0)
    return p.astype(np.float32), nrm.astype(np.float32)


@dataclass(frozen=True)
class Primitive:
    object_id: str
    kind: str
    size: dict
    split: str = "train"


# 8 train + 3 test shapes of the sizes of the default object set
DEFAULT_PRIMITIVES = (
    Primitive("syn_sphere_m", "sphere", {"radius": 0.03}),
    Primitive("syn_box_m", "box", {"extents": (0.05, 0.08, 0.03)}),
    Primitive("syn_cube_m", "box", {"extents": (0.06, 0.06, 0.06)}),
    Primitive("syn_cylinder_m", "cylinder", {"radius": 0.025, "height": 0.09}),
    Primitive("syn_ellipsoid_m", "ellipsoid", {"radii": (0.025, 0.035, 0.05)}),
    Primitive("syn_capsule_m", "capsule", {"radius": 0.02, "height": 0.06}),
    Primitive("syn_torus_m", "torus", {"major_radius": 0.04, "minor_radius": 0.012}),
    Primitive("syn_box_l", "box", {"extents": (0.06, 0.12, 0.04)}),
    Primitive("syn_sphere_s", "sphere", {"radius": 0.024}, "test"),
    Primitive("syn_cylinder_s", "cylinder", {"radius": 0.02, "height": 0.07}, "test"),
    Primitive("syn_cube_s", "box", {"extents": (0.05, 0.05, 0.05)}, "test"),
)


def random_primitive(object_id: str, rng: np.random.Generator, split: str = "train") -> Primitive:
    """A random primitive of 4-12 cm (for timing sets with many objects)."""
    kind = ["sphere", "box", "cylinder", "ellipsoid", "capsule", "torus"][int(rng.integers(6))]
    s = lambda lo, hi: float(rng.uniform(lo, hi))  # noqa: E731
    size = {
        "sphere": lambda: {"radius": s(0.02, 0.045)},
        "box": lambda: {"extents": (s(0.03, 0.1), s(0.03, 0.12), s(0.02, 0.08))},
        "cylinder": lambda: {"radius": s(0.015, 0.04), "height": s(0.04, 0.12)},
        "ellipsoid": lambda: {"radii": (s(0.015, 0.035), s(0.02, 0.04), s(0.03, 0.06))},
        "capsule": lambda: {"radius": s(0.015, 0.03), "height": s(0.03, 0.08)},
        "torus": lambda: {"major_radius": s(0.03, 0.05), "minor_radius": s(0.008, 0.016)},
    }[kind]()
    return Primitive(object_id, kind, size, split)


# ----------------------------------------------------------------------------- synthetic hands


def _capsule_points(centre, axis, down, radius, half_length, count, rng):
    """Points on the object-facing half of a capsule (axis unit, ``down`` the unit direction to the object)."""
    out = []
    while sum(len(o) for o in out) < count:
        m = 2 * count
        u = _unit(rng, m)
        t = (rng.random(m) * 2 - 1) * half_length
        # cylinder part: project u off the axis; caps: keep the sphere direction
        on_side = rng.random(m) < (2 * half_length) / (2 * half_length + 2 * radius)
        side = u - (u @ axis)[:, None] * axis
        side /= np.linalg.norm(side, axis=1, keepdims=True) + 1e-12
        cap_end = np.sign(u @ axis)[:, None] * half_length * axis
        p = np.where(on_side[:, None], centre + t[:, None] * axis + radius * side, centre + cap_end + radius * u)
        facing = (p - centre) @ down > -0.2 * radius
        out.append(p[facing])
    return np.concatenate(out)[:count]


def _plate_points(centre, normal, tangent, half, count, rng):
    b = np.cross(normal, tangent)
    uv = (rng.random((count, 2)) * 2 - 1) * half
    return centre + uv[:, :1] * tangent + uv[:, 1:] * b


def _nearest(points, q):
    return int(np.argmin(((points - q) ** 2).sum(1)))


def _perp_unit(v, rng):
    r = rng.normal(size=3)
    r -= (r @ v) * v
    return r / np.linalg.norm(r)


def synthetic_hand(points: np.ndarray, normals: np.ndarray, grasp_type: str, rng: np.random.Generator,
                   points_per_part: int = 200) -> tuple[np.ndarray, np.ndarray]:
    """Hand surface points (P, 3) and their part indices (P,) of one constructed grasp."""
    n_fingers, power = GRASP_TYPES[grasp_type]
    pts = np.asarray(points, np.float64)
    nrm = np.asarray(normals, np.float64)
    c = pts.mean(0)
    i_t = int(rng.integers(len(pts)))
    u = pts[i_t] - c
    u /= np.linalg.norm(u) + 1e-12
    rel = pts - c
    along = rel @ u
    perp = np.linalg.norm(rel - along[:, None] * u, axis=1)
    opp = np.where(along < 0, perp, np.inf)
    i_f = int(np.argmin(opp)) if np.isfinite(opp).any() else int(np.argmin(along))
    spread = _perp_unit(u, rng)
    placed: list[tuple[str, int, np.ndarray]] = []  # (part, object point, target)

    def place(part: str, target: np.ndarray, tol: float = 0.012):
        i = _nearest(pts, target)
        if np.linalg.norm(pts[i] - target) <= tol:
            placed.append((part, i, target))
            return i
        return None

    placed.append(("thumb_distal", i_t, pts[i_t]))
    spacing = 0.019
    fingers = FINGERS[:n_fingers] if not power else FINGERS
    offsets = (np.arange(len(fingers)) - (len(fingers) - 1) / 2) * spacing + rng.normal(0, 0.002, len(fingers))
    tips = {}
    for f, s in zip(fingers, offsets):
        i = place(f"{f}_distal", pts[i_f] + s * spread)
        if i is not None:
            tips[f] = i
    if power:
        w = np.cross(u, spread) * (1 if rng.random() < 0.5 else -1)
        along_w = rel @ w
        perp_w = np.linalg.norm(rel - along_w[:, None] * w, axis=1)
        i_p = int(np.argmin(np.where(along_w > 0, perp_w, np.inf)))
        placed.append(("palm", i_p, pts[i_p]))
        for f, i in list(tips.items()) + [("thumb", i_t)]:
            d = pts[i_p] - pts[i]
            d -= (d @ nrm[i]) * nrm[i]
            if np.linalg.norm(d) > 1e-6:
                place(f"{f}_intermediate", pts[i] + 0.022 * d / np.linalg.norm(d), tol=0.015)

    hand, part = [], []
    for name, i, _ in placed:
        n_o = nrm[i]
        gap = rng.uniform(0.0, 0.0006)
        if name == "palm":
            tan = _perp_unit(n_o, rng)
            hand.append(_plate_points(pts[i] + n_o * gap, n_o, tan, 0.02, 2 * points_per_part, rng))
        else:
            seg = name.split("_")[1]
            r = RADIUS[seg]
            axis = np.cross(n_o, spread)
            if np.linalg.norm(axis) < 1e-6:
                axis = _perp_unit(n_o, rng)
            axis /= np.linalg.norm(axis)
            hand.append(_capsule_points(pts[i] + n_o * (r + gap), axis, -n_o, r, HALF_LENGTH[seg], points_per_part, rng))
        # the point where the part touches the object (on the plate, or the capsule's side facing
        # it): sampled explicitly, so the designed contact registers whatever the random sampling
        hand[-1] = np.concatenate([hand[-1], (pts[i] + n_o * gap)[None]])
        part.append(np.full(len(hand[-1]), HUMAN_PARTS.index(name)))
    return np.concatenate(hand), np.concatenate(part)


def synthetic_human_contacts(object_id: str, points: np.ndarray, normals: np.ndarray, n_maps: int, seed: int = 0,
                             grasp_types: tuple[str, ...] = tuple(GRASP_TYPES), split: str | None = None,
                             definition: ContactDefinition | None = None, points_per_part: int = 200) -> HumanContacts:
    """n_maps constructed grasps on one object, as a :class:`HumanContacts`."""
    definition = definition or ContactDefinition()
    contacts, parts, types = [], [], []
    for m in range(n_maps):
        rng = np.random.default_rng(derive_seed(seed, "synthetic-grasp", object_id, m))
        gt = grasp_types[m % len(grasp_types)]
        hand, lab = synthetic_hand(points, normals, gt, rng, points_per_part)
        c, p = contact_from_hand_points(points, normals, hand, lab, definition)
        contacts.append(c)
        parts.append(p)
        types.append(gt)
    return HumanContacts(
        object_id=object_id, points=np.asarray(points, np.float32), normals=np.asarray(normals, np.float32),
        contact=np.stack(contacts), part=np.stack(parts), source=SOURCE, licence=LICENCE,
        contact_definition=definition.describe(), split=split, grasp_type=tuple(types),
    )


def write_synthetic_dataset(out_dir: str | Path, primitives=DEFAULT_PRIMITIVES, n_maps: int = 32,
                            n_points: int = 2048, seed: int = 0, **kw) -> list[Path]:
    """One human contact file per primitive: ``out_dir/{object_id}.h5``."""
    out_dir = Path(out_dir)
    paths = []
    for prim in primitives:
        pts, nrm = primitive_surface(prim.kind, prim.size, n_points, seed)
        hc = synthetic_human_contacts(prim.object_id, pts, nrm, n_maps, seed, split=prim.split, **kw)
        paths.append(write_human_contacts(out_dir / f"{prim.object_id}.h5", hc))
    return paths
