"""Writing grasps files from constructed poses (no optimiser run needed)."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np

from cedex.errors import CedexError
from cedex.io.grasps import write_grasps


def _part_names(hand: str) -> tuple[str, ...]:
    from cedex.hands.model import HandModel

    try:
        return tuple(HandModel.load(hand).part_names)
    except CedexError:
        return ("palm",)


def write_constructed_grasps(path: str | Path, hand: str, joint_names, wrist_pos, wrist_quat_wxyz, q,
                             object_id: str, part_names=None, n_points: int = 8) -> Path:
    """A grasps file per the contract for grasps (G) given directly; energies are zero. The aligned
    maps have one column per part of ``hand`` (the built-in hand's parts; one "palm" for others)."""
    if part_names is None:
        part_names = _part_names(hand)
    wp = np.asarray(wrist_pos, dtype=np.float64).reshape(-1, 3)
    G = len(wp)
    quat = np.asarray(wrist_quat_wxyz, dtype=np.float64).reshape(G, 4)
    qq = np.asarray(q, dtype=np.float64).reshape(G, len(joint_names))
    res = SimpleNamespace(
        wrist_pos=wp, wrist_quat_wxyz=quat, q=qq,
        energy=np.zeros(G), energy_terms={"contact": np.zeros(G)},
        contact_index=np.zeros(G, dtype=np.int64), init_index=np.arange(G, dtype=np.int64),
        init_wrist_pos=wp, init_wrist_quat_wxyz=quat, init_q=qq,
        energy_history=np.zeros((1, 1)), energy_history_min=np.zeros((1, 1)), all_energy=np.zeros((1, G)),
    )
    return write_grasps(path, res, hand=hand, object_id=object_id, joint_names=list(joint_names),
                        part_names=list(part_names), aligned_contact=np.zeros((1, n_points)),
                        aligned_part=np.zeros((1, n_points, len(part_names))), config={"constructed": True}, seed=0)
