"""Forward kinematics of a :class:`HandModel` against pybullet on the exported URDF.

The simulator loads the exported URDF; if its link frames differ from the model's
FK, every grasp the optimiser writes is tested in another pose. Used by the tests and
by the onboarding report.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch


@dataclass(frozen=True)
class FkAgreement:
    """The largest link position (m) and rotation-entry differences over ``configs`` poses."""

    configs: int
    links: int
    max_position: float
    max_rotation: float
    base_position: float


def random_q(model, n: int, seed: int = 0) -> torch.Tensor:
    """n joint vectors uniform within the limits: (n, D), seeded."""
    g = torch.Generator().manual_seed(seed)
    u = torch.rand(n, model.dof, generator=g, dtype=torch.float64)
    return model.lower + (model.upper - model.lower) * u


def random_wrist(n: int, seed: int = 1) -> tuple[torch.Tensor, torch.Tensor]:
    """n wrist positions (n, 3) within ~10 cm and rotations (n, 3, 3), seeded."""
    from ..rotations import random_rotations

    g = torch.Generator().manual_seed(seed)
    return torch.randn(n, 3, generator=g, dtype=torch.float64) * 0.1, random_rotations(n, g)


def fk_against_pybullet(model, n: int = 20, seed: int = 0, urdf: str | Path | None = None) -> FkAgreement:
    """Compare ``model.forward`` with pybullet at n seeded wrist poses and joint vectors.

    ``urdf``: the exported model (default: exported to a temporary folder).
    """
    import pybullet as p

    from ..rotations import matrix_to_quat_wxyz_np, wxyz_to_xyzw
    from .export import export_tree_urdf

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(urdf) if urdf is not None else export_tree_urdf(model.tree, tmp, model.name)
        pos, rot = random_wrist(n, seed + 1)
        q = random_q(model, n, seed).to(model.lower.dtype)
        ours = model.forward(pos.to(q.dtype), rot.to(q.dtype), q).links.detach().cpu().double().numpy()
        full = model.model_joint_values(q).detach().cpu().double().numpy()
        cid = p.connect(p.DIRECT)
        try:
            body = p.loadURDF(str(path), useFixedBase=True, physicsClientId=cid)
            joint_index, link_index = {}, {}
            for i in range(p.getNumJoints(body, physicsClientId=cid)):
                info = p.getJointInfo(body, i, physicsClientId=cid)
                joint_index[info[1].decode()] = i
                link_index[info[12].decode()] = i
            if set(link_index) | {model.link_names[0]} != set(model.link_names):
                raise AssertionError(f"pybullet links {sorted(link_index)} differ from the model's {model.link_names}")
            worst_pos = worst_rot = worst_base = 0.0
            for b in range(n):
                quat = wxyz_to_xyzw(matrix_to_quat_wxyz_np(rot[b].numpy()))
                p.resetBasePositionAndOrientation(body, pos[b].tolist(), quat.tolist(), physicsClientId=cid)
                for name, v in zip(model.model_joint_names, full[b]):
                    p.resetJointState(body, joint_index[name], float(v), physicsClientId=cid)
                for li, name in enumerate(model.link_names[1:], start=1):
                    st = p.getLinkState(body, link_index[name], computeForwardKinematics=True, physicsClientId=cid)
                    frame_rot = np.array(p.getMatrixFromQuaternion(st[5])).reshape(3, 3)
                    worst_pos = max(worst_pos, float(np.abs(np.array(st[4]) - ours[b, li, :3, 3]).max()))
                    worst_rot = max(worst_rot, float(np.abs(frame_rot - ours[b, li, :3, :3]).max()))
                base_pos, _ = p.getBasePositionAndOrientation(body, physicsClientId=cid)
                worst_base = max(worst_base, float(np.abs(np.array(base_pos) - ours[b, 0, :3, 3]).max()))
        finally:
            p.disconnect(cid)
    return FkAgreement(n, len(model.link_names), worst_pos, worst_rot, worst_base)
