"""Opening and checking stage files on read: the checks every reader of ``cedex.io`` shares.

A stage file that h5py cannot open (a job killed before the atomic rename cannot leave one, a
copy cut short or another format can) is refused with its path and what to do; a dataset is
checked for its kind, finite values and range; a key (object id, hand) is checked against the
one the caller holds, so a file of another object or hand is never used silently.
"""

from __future__ import annotations

import contextlib
from pathlib import Path
from typing import Iterator

import h5py
import numpy as np

from ..errors import InputError
from .h5 import read_attr

UNREADABLE = "a readable HDF5 file"
UNREADABLE_GOT = "not a readable HDF5 file: truncated or another format; delete it and rerun"


@contextlib.contextmanager
def open_h5(path: str | Path, what: str) -> Iterator[h5py.File]:
    """Open stage file ``path`` (a ``what`` file) for reading, or raise an InputError naming it."""
    path = Path(path)
    if not path.is_file():
        raise InputError(path, None, f"an existing {what} file", "no such file")
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        raise InputError(path, None, f"{UNREADABLE} ({what})", f"{UNREADABLE_GOT} ({e})") from None
    with f:
        yield f


def read_array(path: Path, f: h5py.Group, name: str, kind: str = "f") -> np.ndarray:
    """Dataset ``name`` as an array whose dtype kind is in ``kind`` ("f": numbers, "b": booleans, "iu": integers)."""
    if name not in f or not isinstance(f[name], h5py.Dataset):
        raise InputError(path, name, "a dataset", "missing")
    ds = f[name]
    k = ds.dtype.kind
    ok = {"f": k in "fiu", "b": k in "biu", "iu": k in "iu", "S": k in "SUO"}.get(kind, k in kind)
    if not ok:
        raise InputError(path, name, {"f": "numbers", "b": "booleans", "iu": "integers", "S": "strings"}.get(kind, kind),
                         str(ds.dtype))
    try:
        return np.asarray(ds)
    except OSError as e:  # a chunk cut short
        raise InputError(path, name, "a readable dataset", f"{UNREADABLE_GOT} ({e})") from None


def check_shape(path: Path, name: str, a: np.ndarray, shape: tuple, what: str = "") -> None:
    """``a.shape == shape`` (``None`` entries match any size)."""
    if a.ndim != len(shape) or any(s is not None and s != g for s, g in zip(shape, a.shape)):
        want = "(" + ", ".join("*" if s is None else str(s) for s in shape) + ")"
        raise InputError(path, name, f"shape {want}{' ' + what if what else ''}", tuple(a.shape))


def check_finite(path: Path, name: str, a: np.ndarray, row: str = "row") -> None:
    """No NaN or inf in ``a``; the message names the first bad ``row`` (grasp, map, ...)."""
    if a.dtype.kind == "f" and not np.all(np.isfinite(a)):
        bad = np.argwhere(~np.isfinite(a))[0].tolist()
        where = f"{row} {bad[0]}" + (f", column {bad[1:]}" if len(bad) > 1 else "") if bad else "the value"
        raise InputError(path, name, "finite values", f"{a[tuple(bad)]} in {where}")


def check_range(path: Path, name: str, a: np.ndarray, lo: float, hi: float, tol: float = 1e-6) -> None:
    """Finite values in [lo, hi]."""
    check_finite(path, name, a)
    if a.size and (a.min() < lo - tol or a.max() > hi + tol):
        raise InputError(path, name, f"finite values in [{lo:g}, {hi:g}]", f"range [{a.min():.4g}, {a.max():.4g}]")


def text_attr(path: Path, f: h5py.HLObject, name: str) -> str | None:
    """A string attribute, None where absent."""
    if name not in f.attrs:
        return None
    v = read_attr(f, name)
    if not isinstance(v, str):
        raise InputError(path, name, "a string attribute", v)
    return v


def check_key(path: Path, name: str, got: str | None, want: str | None, given: str) -> None:
    """The file's key ``name`` (object id, hand) equals the caller's, e.g. the object file's id."""
    if want is not None and got is not None and got != want:
        raise InputError(path, name, f"'{want}' ({given})", f"'{got}': a file of another {name.split('_')[0]}")


def read_root(path: str | Path, what: str, datasets: tuple[str, ...] = ()) -> tuple[dict, dict[str, np.ndarray]]:
    """(root attributes, ``{name: array}`` of ``datasets``) of stage file ``path``: a cheap read of a
    file's facts without its reader's full load (the export's attribute passes)."""
    path = Path(path)
    with open_h5(path, what) as f:
        attrs = {k: read_attr(f, k) for k in f.attrs}
        arrays = {n: read_array(path, f, n, "fiubSUO") for n in datasets}
    return attrs, arrays


def dataset_shape(path: str | Path, what: str, name: str) -> tuple[int, ...]:
    """The shape of dataset ``name`` of stage file ``path``, without reading it."""
    path = Path(path)
    with open_h5(path, what) as f:
        if name not in f or not isinstance(f[name], h5py.Dataset):
            raise InputError(path, name, "a dataset", "missing")
        return tuple(f[name].shape)
