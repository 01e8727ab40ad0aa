"""The hand-agnostic energy for synthesising human grasps of one grasp type.

No contact map exists yet (that is what the synthesis produces), so the grasp type
says which parts must touch: each active part's nearest surface point is pulled onto
the object (the minimum of |SDF| over the part's points), the object normals at
those points should cancel (a linear force-closure proxy, as in DFC), the hand must
not penetrate the object or itself, and the joints stay near the type's posture.

Shapes: B grasps, P hand surface points, A active parts.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from ..hands.model import HandModel
from ..optimize.energies import erf, joint_limit, object_sdf_at, part_point_table, spf, srf
from ..rotations import rot6d_to_matrix


@dataclass(frozen=True)
class HumanEnergyWeights:
    touch: float = 5.0
    closure: float = 0.03  # 0.01 before: see docs/human_synthesis.md
    posture: float = 0.01
    spf: float = 0.01
    erf: float = 2.0
    srf: float = 2.0
    joint_limit: float = 1.0


class HumanEnergy:
    """Energy of grasps of one type: ``terms(pos, rot6, q)`` and ``total(terms)`` as the optimiser wants."""

    def __init__(self, model: HandModel, sdf, active_parts: list[str], posture: torch.Tensor,
                 weights: HumanEnergyWeights, spf_threshold: float = 0.01, spf_eta: float = 1.0,
                 hand_points: int | None = None):
        self.model, self.sdf, self.w = model, sdf, weights
        self.points = model.surface_subset(hand_points)
        self.table = part_point_table(model, self.points)
        idx = [model.part_names.index(p) for p in active_parts]
        self.active = torch.tensor(idx, dtype=torch.long, device=model.tensor_args.device)
        self.posture = model.tensor_args.tensor(posture)
        self.span = (model.upper - model.lower).clamp_min(1e-3)
        self.spf_threshold, self.spf_eta = spf_threshold, spf_eta

    def _normals(self, p: torch.Tensor, h: float = 1e-3) -> torch.Tensor:
        """Outward object normals at points (..., 3) by central differences of the SDF (differentiable)."""
        e = torch.eye(3, dtype=p.dtype, device=p.device) * h
        g = torch.stack([(self.sdf.query(p + e[i]) - self.sdf.query(p - e[i])) / (2 * h) for i in range(3)], -1)
        return torch.nn.functional.normalize(g, dim=-1)

    def terms(self, pos, rot6, q):
        m = self.model
        pose = m.forward(pos, rot6d_to_matrix(rot6), q)
        pts = m.surface_positions(pose, self.points)
        d = object_sdf_at(self.sdf, pts)  # (B, P)
        return self.terms_at(pose, d, q, pts=pts), d

    def terms_at(self, pose, d: torch.Tensor, q: torch.Tensor, srf_value: torch.Tensor | None = None,
                 pts: torch.Tensor | None = None) -> dict[str, torch.Tensor]:
        """The terms at a computed pose; ``d`` (B, P) the object SDF at ``self.points``, ``pts``
        their positions (recomputed when not given)."""
        m = self.model
        if pts is None:
            pts = m.surface_positions(pose, self.points)
        idx, mask = self.table
        a_idx, a_mask = idx[self.active], mask[self.active]  # (A, Pmax)
        dist = d.abs()[:, a_idx]  # (B, A, Pmax)
        dist = torch.where(a_mask, dist, torch.full_like(dist, 1.0))
        # each active part's closest point: its distance, and (below) the object normal there
        touch_per_part = dist.amin(-1)  # (B, A)
        nearest = dist.detach().argmin(-1)  # (B, A)
        point_idx = a_idx[torch.arange(len(self.active), device=d.device)[None], nearest]  # (B, A)
        contact_pts = torch.gather(pts, 1, point_idx[..., None].expand(-1, -1, 3))  # (B, A, 3)
        normals = self._normals(contact_pts)
        closure = (normals.sum(1) / len(self.active)).pow(2).sum(-1)
        posture = (((q - self.posture) / self.span) ** 2).mean(-1)
        t = {
            "touch": touch_per_part.mean(-1),
            "closure": closure,
            "posture": posture,
            "spf": spf(d, self.spf_threshold, self.spf_eta),
            "erf": erf(d, self.table),
            "srf": srf(m, pose) if srf_value is None else srf_value,
            "joint_limit": joint_limit(m, q),
        }
        return t

    def total(self, t):
        w = self.w
        return (w.touch * t["touch"] + w.closure * t["closure"] + w.posture * t["posture"] + w.spf * t["spf"]
                + w.erf * t["erf"] + w.srf * t["srf"] + w.joint_limit * t["joint_limit"])
