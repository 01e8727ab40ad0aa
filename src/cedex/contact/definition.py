"""The contact value of an object point given a posed hand: ContactOpt's capsule definition.

Each object point ``o`` with outward unit normal ``n`` carries a small capsule along its normal:
the segment from ``o + n * caps_bot`` (inside the object) to ``o + n * caps_top`` (outside),
radius ``caps_rad``. With ``d`` the distance from the closest hand surface point to that
segment and ``s = d / caps_rad`` (0 on the axis, 1 on the capsule's skin), the contact value is
``decay(s)``, by default ContactOpt's ``min(1, 1 / s)``: 1 while the hand touches the capsule,
then falling off smoothly with distance (Grady et al., "ContactOpt", CVPR 2021,
``diffcontact.calculate_contact_capsule`` with ``caps_on_hand=False`` and
``contact_norm_method=0``; its defaults are ours: 0.5 mm, -1.5 mm, 1 mm).

One difference from ContactOpt's code: it measures the capsule distance of the single hand
vertex nearest to ``o``; here ``d`` is the smallest capsule distance over *all* hand points,
which is what "the hand surface lies within the capsule" means and is never larger. The part
of an object point is the human part of its nearest hand point (Euclidean), for every point
(the CVAE's part loss weights points by contact, so far points matter little).

Both the human-grasp synthesis (``cedex.human``) and the converters of real data
(:func:`cedex.contact.convert.convert_hand_grasps`) compute contact with
:func:`contact_from_hand_points`, so training data from either source means the same thing.
"""

from __future__ import annotations

import itertools
import json
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Sequence

import numpy as np
import torch
import yaml

from ..closed_config import closed_dataclass
from ..errors import InputError
from ..human_parts import HUMAN_PARTS

DECAYS = ("inverse", "inverse_square", "sigmoid", "linear")


@dataclass(frozen=True)
class ContactDefinition:
    """Parameters of the capsule contact (metres); YAML key ``contact_definition``.

    ``decay``: ``inverse`` min(1, 1/s) (ContactOpt method 0, the default), ``inverse_square``
    min(1, 1/s^2) (method 2), ``sigmoid`` sigmoid(2.5 - s) (method 3), ``linear``
    clip(2 - s, 0, 1) (method 1). ``chunk``: object points per block of the candidate search
    (memory only; the result does not depend on it).
    """

    caps_top: float = 0.0005
    caps_bot: float = -0.0015
    caps_rad: float = 0.001
    decay: str = "inverse"
    chunk: int = 512

    def __post_init__(self):
        if self.decay not in DECAYS:
            raise InputError(None, "contact_definition.decay", f"one of {', '.join(DECAYS)}", self.decay)
        if not self.caps_rad > 0:
            raise InputError(None, "contact_definition.caps_rad", "a positive radius (m)", self.caps_rad)
        if not self.caps_top > self.caps_bot:
            raise InputError(None, "contact_definition.caps_top", f"above caps_bot ({self.caps_bot})", self.caps_top)
        if self.chunk < 1:
            raise InputError(None, "contact_definition.chunk", "a positive integer", self.chunk)

    @classmethod
    def from_dict(cls, data: dict | None, file: str | Path | None = None) -> "ContactDefinition":
        return closed_dataclass(cls, data, "contact_definition", file)

    @classmethod
    def from_yaml(cls, path: str | Path) -> "ContactDefinition":
        data = yaml.safe_load(Path(path).read_text()) or {}
        return cls.from_dict(data.get("contact_definition", data), path)

    def describe(self) -> str:
        """The string stored as a human contact file's ``contact_definition`` attribute."""
        d = asdict(self)
        d.pop("chunk")
        return "contactopt_capsule " + json.dumps(d, sort_keys=True)


def _decay(s: torch.Tensor, decay: str) -> torch.Tensor:
    if decay == "inverse":
        c = 1.0 / (s + 1e-4)
    elif decay == "inverse_square":
        c = (1.0 / (s + 1e-4)) ** 2
    elif decay == "sigmoid":
        c = torch.sigmoid(2.5 - s)
    else:  # linear
        c = 2.0 - s
    return c.clamp(0.0, 1.0)


def _part_indices(hand_part, n: int) -> np.ndarray:
    arr = np.asarray(hand_part)
    if arr.dtype.kind in "US" or arr.dtype == object:
        unknown = sorted({str(p) for p in arr.tolist() if str(p) not in HUMAN_PARTS})
        if unknown:
            raise InputError(None, "hand_part", f"names among {', '.join(HUMAN_PARTS)}", ", ".join(unknown))
        arr = np.array([HUMAN_PARTS.index(str(p)) for p in arr.tolist()], dtype=np.int64)
    if arr.shape != (n,) or arr.dtype.kind not in "iu":
        raise InputError(None, "hand_part", f"({n},) integer indices into the 16 human parts", f"{arr.shape} {arr.dtype}")
    if n and (arr.min() < 0 or arr.max() >= len(HUMAN_PARTS)):
        raise InputError(None, "hand_part", f"indices in [0, {len(HUMAN_PARTS)})", f"[{arr.min()}, {arr.max()}]")
    return arr.astype(np.int64)


def contact_from_hand_points(
    object_points: np.ndarray,
    object_normals: np.ndarray,
    hand_points: np.ndarray,
    hand_part: Sequence[int] | Sequence[str] | np.ndarray,
    config: ContactDefinition | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """The contact map and part map one posed hand leaves on an object.

    object_points, object_normals: (N, 3), object frame, metres; normals unit and outward.
    hand_points: (P, 3) points on the hand's surface in the same frame (dense enough that
    neighbours are closer than about ``2 * caps_rad``; sample the hand mesh, not its joints).
    hand_part: (P,) index into :data:`HUMAN_PARTS` (or the part names) of each hand point.
    Returns ``contact`` (N,) float32 in [0, 1] and ``part`` (N,) int64 indices into
    :data:`HUMAN_PARTS` (the part of the nearest hand point).
    """
    cfg = config or ContactDefinition()
    obj = np.asarray(object_points, dtype=np.float64)
    if obj.ndim != 2 or obj.shape[1] != 3 or len(obj) == 0:
        raise InputError(None, "object_points", "shape (N, 3) with N >= 1", obj.shape)
    if object_normals is None:
        raise InputError(None, "object_normals", "(N, 3) unit outward normals", "None")
    nrm = np.asarray(object_normals, dtype=np.float64)
    if nrm.shape != obj.shape:
        raise InputError(None, "object_normals", f"shape {obj.shape} (as object_points)", nrm.shape)
    hand = np.asarray(hand_points, dtype=np.float64)
    if hand.ndim != 2 or hand.shape[1] != 3 or len(hand) == 0:
        raise InputError(None, "hand_points", "shape (P, 3) with P >= 1", hand.shape)
    part_idx = _part_indices(hand_part, len(hand))
    for name, a in (("object_points", obj), ("object_normals", nrm), ("hand_points", hand)):
        if not np.all(np.isfinite(a)):
            raise InputError(None, name, "finite values", "NaN or inf")

    return _capsule_contact(obj, nrm / np.linalg.norm(nrm, axis=1, keepdims=True).clip(1e-12), hand, part_idx, cfg)


def _segment_distance(o: np.ndarray, n: np.ndarray, h: np.ndarray, bot: float, top: float) -> np.ndarray:
    """Distance from points h to the segments o + n [bot, top] (row-wise)."""
    rel = h - o
    height = (rel * n).sum(-1)
    u = np.clip(height, bot, top)
    return np.linalg.norm(rel - n * u[:, None], axis=-1)


def _capsule_contact(obj, nrm, hand, part_idx, cfg: ContactDefinition):
    """Exact minimum capsule distance with a k-d tree, without the (N, P) distance matrix.

    Every object point's segment contains points within L = max(|caps_bot|, |caps_top|) of the
    point, so dist(h, segment) >= |h - o| - L: no hand point farther than (the segment
    distance of the Euclidean-nearest hand point) + L can be closer to the segment. Those
    candidates are gathered by a ball query and measured exactly.
    """
    from scipy.spatial import cKDTree

    tree = cKDTree(hand)
    _, nearest = tree.query(obj, k=1)
    best = _segment_distance(obj, nrm, hand[nearest], cfg.caps_bot, cfg.caps_top)
    reach = max(abs(cfg.caps_bot), abs(cfg.caps_top))
    for i in range(0, len(obj), cfg.chunk):
        sl = slice(i, i + cfg.chunk)
        lists = tree.query_ball_point(obj[sl], best[sl] + reach + 1e-9)
        lens = np.fromiter((len(x) for x in lists), dtype=np.int64, count=len(lists))
        if lens.sum() == 0:
            continue
        cand = np.fromiter(itertools.chain.from_iterable(lists), dtype=np.int64, count=int(lens.sum()))
        rows = np.repeat(np.arange(len(lists)), lens) + i
        d = _segment_distance(obj[rows], nrm[rows], hand[cand], cfg.caps_bot, cfg.caps_top)
        starts = np.concatenate([[0], np.cumsum(lens)[:-1]])
        has = lens > 0
        seg_min = np.minimum.reduceat(d, starts[has])
        idx = np.arange(i, i + len(lists))[has]
        best[idx] = np.minimum(best[idx], seg_min)
    contact = _decay(torch.as_tensor(best / cfg.caps_rad), cfg.decay).numpy()
    return contact.astype(np.float32), part_idx[nearest].astype(np.int64)


def contact_from_hand_points_dense(object_points, object_normals, hand_points, hand_part, config=None):
    """The same maps by the full (N, P) distance matrix (reference for tests; O(N P) memory per chunk)."""
    cfg = config or ContactDefinition()
    obj = np.asarray(object_points, dtype=np.float64)
    nrm = np.asarray(object_normals, dtype=np.float64)
    hand = np.asarray(hand_points, dtype=np.float64)
    part_idx = _part_indices(hand_part, len(hand))
    o = torch.as_tensor(obj)
    n = torch.nn.functional.normalize(torch.as_tensor(nrm), dim=-1)
    h = torch.as_tensor(hand)
    hh = (h * h).sum(-1)  # (P,)
    length = cfg.caps_top - cfg.caps_bot
    contact = torch.empty(len(o), dtype=torch.float64)
    nearest = torch.empty(len(o), dtype=torch.int64)
    for i in range(0, len(o), cfg.chunk):
        oc, nc = o[i:i + cfg.chunk], n[i:i + cfg.chunk]
        # |h - o|^2 and the signed height of h above o along n
        d2 = ((oc * oc).sum(-1)[:, None] - 2.0 * oc @ h.T + hh[None]).clamp_min(0.0)
        height = nc @ h.T - (nc * oc).sum(-1)[:, None]
        u = cfg.caps_bot + ((height - cfg.caps_bot) / length).clamp(0.0, 1.0) * length  # closest axis point
        axis_d2 = (d2 - 2.0 * u * height + u * u).clamp_min(0.0)
        s = axis_d2.min(dim=1).values.sqrt() / cfg.caps_rad
        contact[i:i + cfg.chunk] = _decay(s, cfg.decay)
        nearest[i:i + cfg.chunk] = d2.argmin(dim=1)
    part = torch.as_tensor(part_idx)[nearest]
    return contact.numpy().astype(np.float32), part.numpy().astype(np.int64)
