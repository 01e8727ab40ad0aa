"""``cedex contact sample``: K human contact maps of one object -> ``results/contacts/{object}.h5``.

z_c, z_p ~ N(0, I) from a generator seeded by (seed, "contact-sample", object_id), drawn all
at once before decoding, so a seed gives the same bytes whatever the batch size (on the same
machine and thread count). The file is docs/design.md's contract (``contact (K,N)``, ``part
(K,N,16)`` part probabilities, attribute ``part_names``) with provenance attributes.
"""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
import torch

from ..errors import InputError
from ..io.contacts import ContactMaps, write_contacts
from ..io.h5 import read_attr
from ..io.h5read import open_h5
from ..seeding import torch_generator
from .checkpoint import LoadedCheckpoint, load_checkpoint
from .evaluate import sample_object


def read_object_points(path: str | Path) -> tuple[str, np.ndarray, np.ndarray]:
    """(object_id, points (N, 3), normals (N, 3)) of an object file (``results/objects/{object}.h5``)."""
    path = Path(path)
    with open_h5(path, "object") as f:
        if "points" not in f or not isinstance(f["points"], h5py.Dataset):
            raise InputError(path, "points", "a dataset of shape (N, 3): surface points", "missing")
        points = np.asarray(f["points"])
        if points.ndim != 2 or points.shape[1] != 3:
            raise InputError(path, "points", "shape (N, 3)", points.shape)
        if "normals" not in f or not isinstance(f["normals"], h5py.Dataset):
            raise InputError(path, "normals", f"a dataset of shape ({points.shape[0]}, 3): unit outward normals "
                             "(write the object with `cedex objects prepare`)", "missing")
        normals = np.asarray(f["normals"])
        object_id = read_attr(f, "object_id") if "object_id" in f.attrs else path.stem
    if normals.shape != points.shape:
        raise InputError(path, "normals", f"shape {points.shape} (as points)", normals.shape)
    for name, a in (("points", points), ("normals", normals)):
        if a.dtype.kind != "f" or not np.all(np.isfinite(a)):
            raise InputError(path, name, "finite floating-point values", str(a.dtype))
    return str(object_id), points.astype(np.float32), normals.astype(np.float32)


def sample_maps(ckpt: LoadedCheckpoint, points: np.ndarray, normals: np.ndarray, k: int, seed: int,
                object_id: str, object_path: str | Path | None = None) -> ContactMaps:
    n = ckpt.model.cfg.n_points
    if points.shape[0] != n:
        raise InputError(object_path, "points", f"N = {n} points (checkpoint {ckpt.path} was built for N = {n})", points.shape[0])
    if k < 1:
        raise InputError(None, "k", "at least one map", k)
    g = torch_generator(seed, "contact-sample", object_id)
    pts = torch.as_tensor(points, dtype=torch.float32)
    nrm = torch.nn.functional.normalize(torch.as_tensor(normals, dtype=torch.float32), dim=-1)
    c, p = sample_object(ckpt.model, pts, nrm, k, g, rule=ckpt.config.sample)
    return ContactMaps(contact=c, part=p, part_names=tuple(ckpt.model.cfg.part_names))


def sample_to_file(object_path: str | Path, out: str | Path, checkpoint: str | Path | LoadedCheckpoint | None = None,
                   k: int = 64, seed: int = 0) -> Path:
    """Sample ``k`` maps for the object file and write them; ``out`` may contain ``{object}``."""
    ckpt = checkpoint if isinstance(checkpoint, LoadedCheckpoint) else load_checkpoint(checkpoint)
    object_id, points, normals = read_object_points(object_path)
    maps = sample_maps(ckpt, points, normals, k, seed, object_id, object_path)
    out = Path(str(out).replace("{object}", object_id))
    attrs = {
        "object_id": object_id,
        "generator": "cedex contact sample",
        "seed": np.int64(seed),
        "k": np.int64(k),
        "checkpoint_sha256": ckpt.sha256,
        "model_hash": ckpt.model_hash,
        "data_hash": ckpt.data_hash,
    }
    return write_contacts(out, maps, attrs)
