"""Training data of the contact CVAE: human contact files -> per-object tensors and batches."""

from __future__ import annotations

import glob
import hashlib
import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Sequence

import torch

from ..digest import file_sha256
from ..errors import InputError
from ..io.human_contacts import HumanContacts, read_human_contacts
from ..rotations import random_rotations
from .config import ModelConfig
from .pointnet2 import Geometry

log = logging.getLogger(__name__)


@dataclass(eq=False)
class ObjectMaps:
    """One object's maps as tensors, with its rotation-invariant PointNet++ geometry."""

    object_id: str
    split: str | None
    points: torch.Tensor  # (N, 3)
    normals: torch.Tensor  # (N, 3)
    contact: torch.Tensor  # (M, N)
    part: torch.Tensor  # (M, N) long, into HUMAN_PARTS
    geometry: Geometry
    path: str
    sha256: str

    @property
    def n_maps(self) -> int:
        return int(self.contact.shape[0])


def expand_data_args(items: Sequence[str | Path]) -> list[Path]:
    """Directories (their ``*.h5``), files, shard manifests (their ``*.h5``: cedex.io.manifest) and glob
    patterns -> sorted unique files."""
    from ..io.manifest import is_manifest, read_manifest

    out: set[Path] = set()
    for it in items:
        p = Path(it)
        if is_manifest(p):
            out.update(Path(f) for f in read_manifest(p) if f.endswith(".h5"))
        elif p.is_dir():
            found = sorted(p.glob("*.h5"))
            if not found:
                raise InputError(p, None, "a folder holding human contact files (*.h5)", "none found")
            out.update(found)
        elif p.is_file():
            out.add(p)
        else:
            matches = [Path(m) for m in glob.glob(str(it))]
            if not matches:
                raise InputError(p, None, "a human contact file, a folder of them or a glob pattern", "no such file")
            out.update(m for m in matches if m.is_file())
    return sorted(out, key=lambda q: str(q))


def data_hash(digests: Iterable[str]) -> str:
    """sha256 over the training files' content hashes (independent of their order and names)."""
    h = hashlib.sha256()
    for d in sorted(digests):
        h.update(bytes.fromhex(d))
    return h.hexdigest()


def to_object_maps(hc: HumanContacts, cfg: ModelConfig, sha256: str = "") -> ObjectMaps:
    points = torch.as_tensor(hc.points, dtype=torch.float32)
    normals = torch.nn.functional.normalize(torch.as_tensor(hc.normals, dtype=torch.float32), dim=-1)
    return ObjectMaps(
        object_id=hc.object_id,
        split=hc.split,
        points=points,
        normals=normals,
        contact=torch.as_tensor(hc.contact, dtype=torch.float32),
        part=torch.as_tensor(hc.part, dtype=torch.long),
        geometry=Geometry.compute(points[None], cfg),
        path=hc.path or "",
        sha256=sha256,
    )


def load_objects(files: Sequence[Path], cfg: ModelConfig) -> tuple[list[ObjectMaps], list[str]]:
    """Read and check every file (all must have the model's N points).

    Returns (objects with at least one map, ids of the files with none): a file of 0 maps is
    the valid record of an object where no human grasp held; it is counted, not trained on.
    """
    objs, empty = [], []
    for f in files:
        hc = read_human_contacts(f, n_points=cfg.n_points)
        if hc.n_maps:
            objs.append(to_object_maps(hc, cfg, file_sha256(f)))
        else:
            empty.append(hc.object_id)
    if empty:
        log.warning("%d of %d human contact files have no maps (no grasp held), skipped: %s",
                    len(empty), len(files), ", ".join(empty))
    return objs, empty


def _hash_fraction(object_id: str, seed: int) -> float:
    d = hashlib.sha256(f"{seed}\x1f{object_id}".encode()).digest()
    return int.from_bytes(d[:8], "little") / 2**64


def split_objects(objs: list[ObjectMaps], holdout: Sequence[str] = (), val_fraction: float = 0.15,
                  seed: int = 0) -> tuple[list[ObjectMaps], list[ObjectMaps]]:
    """(train, held-out). Held out: split == "test" files and ``holdout`` ids; if that is empty,
    the ``val_fraction`` of object ids with the smallest hash (at least one when there are two or
    more objects and val_fraction > 0)."""
    ids = sorted({o.object_id for o in objs})
    unknown = [h for h in holdout if h not in ids]
    if unknown:
        raise InputError(None, "contact.train.holdout_objects", f"object ids of the training files ({', '.join(ids)})", ", ".join(unknown))
    held = {o.object_id for o in objs if o.split == "test"} | set(holdout)
    if not held and val_fraction > 0 and len(ids) >= 2:
        n = max(1, int(round(val_fraction * len(ids))))
        held = set(sorted(ids, key=lambda i: _hash_fraction(i, seed))[:n])
    train = [o for o in objs if o.object_id not in held]
    if not train:
        raise InputError(None, "contact.train.holdout_objects", "at least one training object left after holding out",
                         ", ".join(sorted(held)))
    return train, [o for o in objs if o.object_id in held]


@dataclass
class Batch:
    points: torch.Tensor  # (B, N, 3), rotated
    normals: torch.Tensor  # (B, N, 3), rotated
    geometry: Geometry
    contact: torch.Tensor  # (B, M, N)
    part: torch.Tensor  # (B, M, N) long


def make_batch(objs: list[ObjectMaps], map_idx: list[torch.Tensor], rotations: torch.Tensor | None = None) -> Batch:
    pts = torch.stack([o.points for o in objs])
    nrm = torch.stack([o.normals for o in objs])
    if rotations is not None:
        R = rotations.to(pts.dtype)
        pts = pts @ R.transpose(1, 2)
        nrm = nrm @ R.transpose(1, 2)
    return Batch(
        points=pts,
        normals=nrm,
        geometry=Geometry.cat([o.geometry for o in objs]),
        contact=torch.stack([o.contact[i] for o, i in zip(objs, map_idx)]),
        part=torch.stack([o.part[i] for o, i in zip(objs, map_idx)]),
    )


class BatchSampler:
    """Random training batches: objects uniformly, maps without replacement when there are enough.

    The objects' points, normals and geometry are stacked once, so a batch is a few index
    operations (all objects share N)."""

    def __init__(self, objs: list[ObjectMaps], objects_per_batch: int, maps_per_object: int,
                 generator: torch.Generator, augment_rotation: bool = True):
        self.objs = objs
        self.B = min(objects_per_batch, len(objs))
        self.M = maps_per_object
        self.g = generator
        self.augment = augment_rotation
        self.points = torch.stack([o.points for o in objs])
        self.normals = torch.stack([o.normals for o in objs])
        self.geometry = Geometry.cat([o.geometry for o in objs])

    def __call__(self) -> Batch:
        pick = torch.randperm(len(self.objs), generator=self.g)[: self.B]
        objs = [self.objs[i] for i in pick.tolist()]
        idx = []
        for o in objs:
            if o.n_maps >= self.M:
                idx.append(torch.randperm(o.n_maps, generator=self.g)[: self.M])
            else:
                idx.append(torch.randint(o.n_maps, (self.M,), generator=self.g))
        pts, nrm = self.points[pick], self.normals[pick]
        if self.augment:
            R = random_rotations(len(objs), self.g, dtype=torch.float64).to(pts.dtype)
            pts = pts @ R.transpose(1, 2)
            nrm = nrm @ R.transpose(1, 2)
        geo = self.geometry
        return Batch(
            points=pts,
            normals=nrm,
            geometry=Geometry(tuple(t[pick] for t in geo.centres), tuple(t[pick] for t in geo.groups),
                              tuple((i[pick], w[pick]) for i, w in geo.interp)),
            contact=torch.stack([o.contact[i] for o, i in zip(objs, idx)]),
            part=torch.stack([o.part[i] for o, i in zip(objs, idx)]),
        )


def contact_mean(objs: list[ObjectMaps]) -> float:
    """The mean contact value over all maps and points (the constant-mean baseline)."""
    total = sum(float(o.contact.double().sum()) for o in objs)
    count = sum(o.contact.numel() for o in objs)
    return total / max(count, 1)
