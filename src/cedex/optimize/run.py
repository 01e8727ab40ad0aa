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
from .optimizer import GraspResult, optimize_grasps

log = logging.getLogger(__name__)


def aligned_maps(model: HandModel, points: torch.Tensor, contact: np.ndarray, part: np.ndarray, alignment: str):
    """Robot maps for every human map: topological merging, or the hand-agnostic ablation."""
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
    from ..objects.record import ObjectRecord

    ta = TensorArgs.from_config(config.device, config.dtype)
    model = HandModel.load(hand, ta)
    record = ObjectRecord.load(object_path)
    maps = read_contacts(contacts_path, n_points=record.points.shape[0], object_id=record.object_id)
    points = torch.as_tensor(record.points, dtype=torch.float64)
    aligned = aligned_maps(model, points, maps.contact, maps.part, config.alignment)
    t0 = time.perf_counter()
    result = optimize_grasps(
        model, points, record.sdf(ta), aligned, config, seed_keys=(model.name, record.object_id), progress=progress
    )
    log.info("%s x %s: %d maps x %d inits optimised in %.1f s; kept %d grasps, energy %.4g..%.4g",
             model.name, record.object_id, len(aligned), config.n_init, time.perf_counter() - t0,
             len(result.energy), result.energy.min(), result.energy.max())
    write_grasps(
        out, result, hand=model.name, object_id=record.object_id, joint_names=model.joint_names,
        part_names=model.part_names,
        aligned_contact=np.stack([m.contact.numpy() for m in aligned]),
        aligned_part=np.stack([m.part.numpy() for m in aligned]),
        config=config.to_dict(), seed=config.seed,
    )
    return result
