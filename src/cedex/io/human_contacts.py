"""Human contact files: the contact CVAE's training data, one object per file.

Written by ``cedex human synthesize`` (the project's anthropomorphic hand) and by converters of
real human grasp data (GRAB, ContactDB, OakInk, ...); read by ``cedex contact train``.
Conventionally ``results/human_contacts/{object}.h5``. The full description, with a converter
walk-through, is ``docs/human_contact_format.md``.

Layout (HDF5; every dataset at the root)::

    points      (N, 3)  float32  object surface points, object frame (centred), metres
    normals     (N, 3)  float32  unit outward normals at those points
    contact     (M, N)  float32  M contact maps, values in [0, 1]; M = 0 is a valid empty result
                                 (no attempt held: ``cedex contact train`` skips and counts it)
    part        (M, N)  integer  index into ``part_names`` of the human part at each point
    grasp_type  (M,)    string   optional: a label per map (taxonomy name, sequence/frame id)

    attributes:
    format              "cedex.human_contacts"
    format_version      1
    object_id           the object's id (the object list's ``object_id``)
    part_names          the names ``part`` indexes: distinct names among the 16 human parts
                        (cedex.human_parts.HUMAN_PARTS), in any order
    source              where the grasps came from, e.g. "cedex human synthesize (hand_specs/human.yaml)"
                        or "GRAB (Taheri et al. 2020)"
    licence             the licence of the grasp data, e.g. "MIT" or "GRAB non-commercial licence"
    contact_definition  how contact was computed, e.g. ContactDefinition.describe():
                        'contactopt_capsule {"caps_bot": -0.0015, ...}'
    split               optional: "train" or "test" (the object list's split); "test" files are
                        held out by ``cedex contact train``

Other datasets and attributes may be added freely; readers ignore what they do not know.
``points``/``normals`` should be the object file's (``results/objects/{object}.h5``) so the
maps line up with the points the sampler later sees.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

from ..errors import InputError
from ..human_parts import HUMAN_PARTS
from .h5 import open_for_write, read_attr, write_attrs, write_dataset
from .h5read import check_range, open_h5

FORMAT = "cedex.human_contacts"
FORMAT_VERSION = 1

POINTS = "points"
NORMALS = "normals"
CONTACT = "contact"
PART = "part"
GRASP_TYPE = "grasp_type"

A_FORMAT = "format"
A_FORMAT_VERSION = "format_version"
A_OBJECT_ID = "object_id"
A_PART_NAMES = "part_names"
A_SOURCE = "source"
A_LICENCE = "licence"
A_CONTACT_DEFINITION = "contact_definition"
A_SPLIT = "split"
SPLITS = ("train", "test")
REQUIRED_TEXT_ATTRS = (A_OBJECT_ID, A_SOURCE, A_LICENCE, A_CONTACT_DEFINITION)
_KNOWN_ATTRS = {A_FORMAT, A_FORMAT_VERSION, A_OBJECT_ID, A_PART_NAMES, A_SOURCE, A_LICENCE, A_CONTACT_DEFINITION, A_SPLIT}


@dataclass(frozen=True, eq=False)
class HumanContacts:
    """One object's human contact maps; ``part`` indexes :data:`HUMAN_PARTS` after reading."""

    object_id: str
    points: np.ndarray  # (N, 3) float32
    normals: np.ndarray  # (N, 3) float32
    contact: np.ndarray  # (M, N) float32 in [0, 1]
    part: np.ndarray  # (M, N) int64 into part_names
    source: str
    licence: str
    contact_definition: str
    part_names: tuple[str, ...] = HUMAN_PARTS
    split: str | None = None
    grasp_type: tuple[str, ...] | None = None
    attrs: dict = field(default_factory=dict)  # other attributes, kept as read
    path: str | None = None

    @property
    def n_points(self) -> int:
        return int(self.points.shape[0])

    @property
    def n_maps(self) -> int:
        return int(self.contact.shape[0])

    def part_one_hot(self) -> np.ndarray:
        """(M, N, 16) float32 in :data:`HUMAN_PARTS` order."""
        cols = np.array([HUMAN_PARTS.index(n) for n in self.part_names])
        out = np.zeros(self.part.shape + (len(HUMAN_PARTS),), dtype=np.float32)
        np.put_along_axis(out, cols[self.part][..., None], 1.0, axis=-1)
        return out


def _check(path, hc_points, normals, contact, part, names, n_points=None, normals_field=NORMALS):
    """Shared checks of write and read; ``path`` may be None (before writing)."""
    names = tuple(str(n) for n in names)
    unknown = [n for n in names if n not in HUMAN_PARTS]
    if unknown:
        raise InputError(path, A_PART_NAMES, f"names among the 16 human parts ({', '.join(HUMAN_PARTS)})",
                         "unknown " + ", ".join(unknown))
    if len(set(names)) != len(names) or not names:
        raise InputError(path, A_PART_NAMES, "distinct names (at least one)", ", ".join(names) or "none")
    pts = np.asarray(hc_points)
    if pts.ndim != 2 or pts.shape[1] != 3 or pts.shape[0] < 1:
        raise InputError(path, POINTS, "shape (N, 3)", pts.shape)
    N = pts.shape[0]
    if n_points is not None and N != n_points:
        raise InputError(path, POINTS, f"N = {n_points} points", N)
    if pts.dtype.kind != "f" or not np.all(np.isfinite(pts)):
        raise InputError(path, POINTS, "finite floating-point coordinates (m)", str(pts.dtype))
    if normals is None:
        raise InputError(path, normals_field, f"a dataset of shape ({N}, 3): unit outward normals", "missing")
    nrm = np.asarray(normals)
    if nrm.shape != (N, 3):
        raise InputError(path, NORMALS, f"shape ({N}, 3) (as points)", nrm.shape)
    if nrm.dtype.kind != "f" or not np.all(np.isfinite(nrm)):
        raise InputError(path, NORMALS, "finite floating-point unit vectors", str(nrm.dtype))
    lengths = np.linalg.norm(nrm.astype(np.float64), axis=1)
    if np.any(np.abs(lengths - 1.0) > 1e-2):
        raise InputError(path, NORMALS, "unit vectors (|n| = 1 within 0.01)",
                         f"lengths in [{lengths.min():.3g}, {lengths.max():.3g}]")
    c = np.asarray(contact)
    if c.ndim != 2 or c.shape[1] != N:
        raise InputError(path, CONTACT, f"shape (M, N) with N = {N} (as points)", c.shape)
    if c.dtype.kind not in "fiu":
        raise InputError(path, CONTACT, "numbers in [0, 1]", str(c.dtype))
    check_range(path, CONTACT, c, 0.0, 1.0)
    empty = np.flatnonzero(c.max(axis=1) <= 0) if c.size else np.zeros(0, int)
    if empty.size:
        raise InputError(path, f"{CONTACT}[{empty[0]}]", "a map with contact somewhere (max > 0)", "all zeros")
    p = np.asarray(part)
    if p.shape != c.shape:
        raise InputError(path, PART, f"shape (M, N) = {c.shape} (as contact) of part indices", p.shape)
    if p.dtype.kind not in "iu":
        raise InputError(path, PART, "integer indices into part_names", str(p.dtype))
    if p.size and (p.min() < 0 or p.max() >= len(names)):
        raise InputError(path, PART, f"indices in [0, {len(names)}) (into part_names)", f"[{p.min()}, {p.max()}]")
    return names


def write_human_contacts(path: str | Path, hc: HumanContacts) -> Path:
    """Check and write atomically; identical content gives identical bytes."""
    names = _check(None, hc.points, hc.normals, hc.contact, hc.part, hc.part_names)
    for k in REQUIRED_TEXT_ATTRS:
        v = getattr(hc, k)
        if not isinstance(v, str) or not v:
            raise InputError(None, k, "a non-empty string", v)
    if hc.split is not None and hc.split not in SPLITS:
        raise InputError(None, A_SPLIT, " or ".join(SPLITS), hc.split)
    M = hc.contact.shape[0]
    if hc.grasp_type is not None and len(hc.grasp_type) != M:
        raise InputError(None, GRASP_TYPE, f"{M} labels (one per map)", len(hc.grasp_type))
    part = np.asarray(hc.part)
    dtype = np.int8 if len(names) <= 127 else np.int16
    with open_for_write(path) as f:
        write_dataset(f, POINTS, np.asarray(hc.points, np.float32))
        write_dataset(f, NORMALS, np.asarray(hc.normals, np.float32))
        write_dataset(f, CONTACT, np.asarray(hc.contact, np.float32))
        write_dataset(f, PART, part.astype(dtype))
        if hc.grasp_type is not None:
            write_dataset(f, GRASP_TYPE, np.array([str(g) for g in hc.grasp_type], dtype=object).astype(h5py.string_dtype()))
        attrs = {
            A_FORMAT: FORMAT,
            A_FORMAT_VERSION: np.int64(FORMAT_VERSION),
            A_OBJECT_ID: hc.object_id,
            A_PART_NAMES: list(names),
            A_SOURCE: hc.source,
            A_LICENCE: hc.licence,
            A_CONTACT_DEFINITION: hc.contact_definition,
        }
        if hc.split is not None:
            attrs[A_SPLIT] = hc.split
        attrs.update({k: v for k, v in (hc.attrs or {}).items() if k not in _KNOWN_ATTRS})
        write_attrs(f, attrs)
    return Path(path)


def read_human_contacts(path: str | Path, n_points: int | None = None) -> HumanContacts:
    """Read and check one file; every problem is an :class:`InputError` naming the file and field.

    ``part`` comes back as indices into :data:`HUMAN_PARTS` (whatever order the file used).
    """
    path = Path(path)
    with open_h5(path, "human contact") as f:
        fmt = read_attr(f, A_FORMAT) if A_FORMAT in f.attrs else None
        if fmt != FORMAT:
            hint = " (this looks like a sampled contact file, results/contacts/)" if fmt is None and CONTACT in f and PART in f and f[PART].ndim == 3 else ""
            raise InputError(path, A_FORMAT, f"the attribute '{FORMAT}'", f"{fmt or 'missing'}{hint}")
        version = int(read_attr(f, A_FORMAT_VERSION)) if A_FORMAT_VERSION in f.attrs else None
        if version != FORMAT_VERSION:
            raise InputError(path, A_FORMAT_VERSION, str(FORMAT_VERSION), version if version is not None else "missing")
        for name in (POINTS, CONTACT, PART):
            if name not in f or not isinstance(f[name], h5py.Dataset):
                raise InputError(path, name, "a dataset", "missing")
        text = {}
        for k in REQUIRED_TEXT_ATTRS:
            if k not in f.attrs:
                raise InputError(path, k, "a string attribute", "missing")
            v = read_attr(f, k)
            if not isinstance(v, str) or not v:
                raise InputError(path, k, "a non-empty string", v)
            text[k] = v
        if A_PART_NAMES not in f.attrs:
            raise InputError(path, A_PART_NAMES, "an attribute listing the human part names that 'part' indexes", "missing")
        names = read_attr(f, A_PART_NAMES)
        names = [names] if isinstance(names, str) else list(names)
        split = read_attr(f, A_SPLIT) if A_SPLIT in f.attrs else None
        if split is not None and split not in SPLITS:
            raise InputError(path, A_SPLIT, " or ".join(SPLITS), split)
        points = np.asarray(f[POINTS])
        normals = np.asarray(f[NORMALS]) if NORMALS in f and isinstance(f[NORMALS], h5py.Dataset) else None
        contact = np.asarray(f[CONTACT])
        part = np.asarray(f[PART])
        grasp_type = None
        if GRASP_TYPE in f:
            raw = f[GRASP_TYPE][()]
            grasp_type = tuple(x.decode() if isinstance(x, bytes) else str(x) for x in np.atleast_1d(raw).tolist())
        extra = {k: read_attr(f, k) for k in f.attrs if k not in _KNOWN_ATTRS}
    names = _check(path, points, normals, contact, part, names, n_points)
    if grasp_type is not None and len(grasp_type) != contact.shape[0]:
        raise InputError(path, GRASP_TYPE, f"{contact.shape[0]} labels (one per map)", len(grasp_type))
    cols = np.array([HUMAN_PARTS.index(n) for n in names], dtype=np.int64)
    return HumanContacts(
        object_id=text[A_OBJECT_ID],
        points=points.astype(np.float32),
        normals=normals.astype(np.float32),
        contact=contact.astype(np.float32),
        part=cols[part.astype(np.int64)],
        source=text[A_SOURCE],
        licence=text[A_LICENCE],
        contact_definition=text[A_CONTACT_DEFINITION],
        part_names=HUMAN_PARTS,
        split=split,
        grasp_type=grasp_type,
        attrs=extra,
        path=str(path),
    )
