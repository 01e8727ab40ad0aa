"""One optimisation job: hand x object -> ``results/grasps/{hand}/{object}.h5``."""

from __future__ import annotations

import logging
import time
from pathlib import Path

import numpy as np
import torch

from ..align import align_contacts, hand_agnostic_maps, spec_mapping
from ..hands.model import HandModel
from ..io.contacts import read_contacts
from ..io.grasps import write_grasps
from ..tensor_args import TensorArgs
from .config import OptimizeConfig
from .optimizer import GraspResult, ObjectTask, optimize_objects

log = logging.getLogger(__name__)


def aligned_maps(model: HandModel, points: torch.Tensor, contact: np.ndarray, part: np.ndarray, alignment: str):
    """Robot maps for every human map: topological merging, or (``agnostic``) the human map
    itself as the target of GenDexGrasp's loss (:mod:`.agnostic`)."""
    mapping = spec_mapping(model.spec)
    out = []
    for k in range(contact.shape[0]):
        c = torch.as_tensor(contact[k], dtype=torch.float64)
        if alignment == "agnostic":
            out.append(hand_agnostic_maps(c, model.part_names))
        else:
            out.append(align_contacts(points, c, torch.as_tensor(part[k], dtype=torch.float64), mapping))
    return out


def run_optimize(hand: str, object_path: str | Path, contacts_path: str | Path, out: str | Path,
                 config: OptimizeConfig, progress: bool = True) -> GraspResult:
    """One object: ``results/grasps/{hand}/{object}.h5``."""
    return run_optimize_many(hand, [object_path], [contacts_path], [out], config, progress)[0]


def run_optimize_many(hand: str, object_paths: list, contacts_paths: list, outs: list,
                      config: OptimizeConfig, progress: bool = True) -> list[GraspResult]:
    """Several objects (a shard) in one process: the hand model loads once and the objects'
    contact maps are optimised together in batches of ``config.batch_poses`` grasps; one
    grasps file per object, the i-th object's to ``outs[i]``."""
    from ..objects.record import ObjectRecord

    if not len(object_paths) == len(contacts_paths) == len(outs):
        raise ValueError("run_optimize_many: one contacts file and one output per object")
    ta = TensorArgs.from_config(config.device, config.dtype)
    model = HandModel.load(hand, ta)
    records, tasks, aligned = [], [], []
    for object_path, contacts_path in zip(object_paths, contacts_paths):
        record = ObjectRecord.load(object_path)
        maps = read_contacts(contacts_path, n_points=record.points.shape[0], object_id=record.object_id)
        points = torch.as_tensor(record.points, dtype=torch.float64)
        aligned.append(aligned_maps(model, points, maps.contact, maps.part, config.alignment))
        records.append(record)
        tasks.append(ObjectTask(points, record.sdf(ta), aligned[-1], seed_keys=(model.name, record.object_id),
                                normals=torch.as_tensor(record.normals, dtype=torch.float64)))
    t0 = time.perf_counter()
    results = optimize_objects(model, tasks, config, progress=progress)
    log.info("%s: %d objects x %d maps x %d inits optimised in %.1f s", model.name, len(tasks),
             sum(len(t.maps) for t in tasks), config.n_init, time.perf_counter() - t0)
    for record, maps, result, out in zip(records, aligned, results, outs):
        log.info("%s x %s: kept %d grasps, energy %.4g..%.4g", model.name, record.object_id,
                 len(result.energy), result.energy.min(), result.energy.max())
        write_grasps(
            out, result, hand=model.name, object_id=record.object_id, joint_names=model.joint_names,
            part_names=model.part_names,
            aligned_contact=np.stack([m.contact.numpy() for m in maps]),
            aligned_part=np.stack([m.part.numpy() for m in maps]),
            config=config.to_dict(), seed=config.seed,
        )
    return results
