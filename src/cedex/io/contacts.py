"""``results/contacts/{object}.h5``: K human contact maps of one object.

Datasets ``contact (K, N)`` in [0, 1] and ``part (K, N, 16)`` (a distribution over the
16 human parts at each point); attribute ``part_names`` (the 16 names, in order).
Human contact files from other sources (GRAB, ContactDB, ...) store ``part`` as
indices ``(M, N)`` into ``part_names``; :func:`read_contacts` accepts both.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..human_parts import HUMAN_PARTS
from .h5 import open_for_write, read_attr, write_attrs, write_dataset
from .h5read import check_key, check_range, open_h5, read_array, text_attr

CONTACT = "contact"
PART = "part"
PART_NAMES = "part_names"


@dataclass(frozen=True)
class ContactMaps:
    """contact: (K, N) float32; part: (K, N, 16) float32; part_names: the 16 human parts."""

    contact: np.ndarray
    part: np.ndarray
    part_names: tuple[str, ...] = HUMAN_PARTS
    attrs: dict | None = None

    @property
    def count(self) -> int:
        return self.contact.shape[0]


def write_contacts(path: str | Path, maps: ContactMaps, attrs: dict | None = None) -> Path:
    with open_for_write(path) as f:
        write_dataset(f, CONTACT, maps.contact.astype(np.float32))
        write_dataset(f, PART, maps.part.astype(np.float32))
        write_attrs(f, {PART_NAMES: list(maps.part_names), **(attrs or {})})
    return Path(path)


def read_contacts(path: str | Path, n_points: int | None = None, object_id: str | None = None) -> ContactMaps:
    """Read and check a contact file; errors name the file, the field and what was expected.

    ``n_points`` and ``object_id`` are the object file's: a file of another object is refused.
    """
    path = Path(path)
    with open_h5(path, "contact") as f:
        contact = read_array(path, f, CONTACT)
        part = read_array(path, f, PART)
        if PART_NAMES not in f.attrs:
            raise InputError(path, PART_NAMES, "an attribute listing the 16 human part names", "missing")
        names = tuple(read_attr(f, PART_NAMES))
        attrs = {k: read_attr(f, k) for k in f.attrs if k != PART_NAMES}
        check_key(path, "object_id", text_attr(path, f, "object_id"), object_id, "the object file's")
    unknown = [n for n in names if n not in HUMAN_PARTS]
    if unknown or len(names) != len(set(names)):
        raise InputError(path, PART_NAMES, f"distinct names among {', '.join(HUMAN_PARTS)}", ", ".join(unknown) or "duplicates")
    if contact.ndim != 2 or contact.shape[0] < 1:
        raise InputError(path, CONTACT, "shape (K, N) with K >= 1 maps", contact.shape)
    K, N = contact.shape
    if n_points is not None and N != n_points:
        raise InputError(path, CONTACT, f"N = {n_points} points (the object file's)", N)
    check_range(path, CONTACT, contact, 0.0, 1.0)
    empty = np.flatnonzero(contact.max(axis=1) <= 0)
    if empty.size:
        raise InputError(path, f"{CONTACT}[{empty[0]}]", "a map with contact somewhere (max > 0)", "all zeros")
    contact = contact.astype(np.float32)
    if part.ndim == 2:  # indices into part_names
        if part.shape != (K, N):
            raise InputError(path, PART, f"shape (K, N) = ({K}, {N}) of indices, or (K, N, {len(names)})", part.shape)
        if part.dtype.kind not in "iu":
            raise InputError(path, PART, "integer indices into part_names", str(part.dtype))
        if part.min() < 0 or part.max() >= len(names):
            raise InputError(path, PART, f"indices in [0, {len(names)})", f"[{part.min()}, {part.max()}]")
        dense = np.zeros((K, N, len(HUMAN_PARTS)), dtype=np.float32)
        cols = np.array([HUMAN_PARTS.index(n) for n in names])
        dense[np.arange(K)[:, None], np.arange(N)[None], cols[part]] = 1.0
        part = dense
    elif part.ndim == 3:
        if part.shape != (K, N, len(names)):
            raise InputError(path, PART, f"shape (K, N, {len(names)}) = ({K}, {N}, {len(names)})", part.shape)
        check_range(path, PART, part, 0.0, 1.0)
        dense = np.zeros((K, N, len(HUMAN_PARTS)), dtype=np.float32)
        for i, n in enumerate(names):
            dense[..., HUMAN_PARTS.index(n)] = part[..., i]
        part = dense
    else:
        raise InputError(path, PART, "shape (K, N) or (K, N, 16)", part.shape)
    return ContactMaps(contact, part.astype(np.float32), HUMAN_PARTS, attrs)
