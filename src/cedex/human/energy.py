"""The hand-agnostic energy for synthesising human grasps of one grasp type.

No contact map exists yet (that is what the synthesis produces), so the grasp type
says which parts must touch: each active part's nearest surface point is pulled onto
the object (the minimum of |SDF| over the part's points), the object normals at
those points should cancel (a linear force-closure proxy, as in DFC), the hand must
not penetrate the object or itself, and the joints stay near the type's posture.

Every grasp has its own type: ``active (B, Bp)`` marks the parts that must touch and
``posture (B, D)`` its joint prior, so all the types of an object descend in one batch.

Shapes: B grasps, P hand surface points, Bp hand parts, D joints.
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
    """Energy of B grasps, each of its own grasp type: ``terms(pos, rot6, q)`` and ``total(terms)``
    as the optimiser wants.

    ``active``: (B, Bp) bool, the parts each grasp's type needs in contact (at least one per
    grasp); ``posture``: (B, D) each grasp's joint targets (a (Bp,) / (D,) row is broadcast).
    """

    def __init__(self, model: HandModel, sdf, active: torch.Tensor, posture: torch.Tensor,
                 weights: HumanEnergyWeights, spf_threshold: float = 0.01, spf_eta: float = 1.0,
                 hand_points: int | None = None):
        self.model, self.sdf, self.w = model, sdf, weights
        self.points = model.surface_subset(hand_points)
        self.table = part_point_table(model, self.points)
        ta = model.tensor_args
        self.active = torch.as_tensor(active, dtype=torch.bool, device=ta.device)
        self.active = self.active if self.active.dim() == 2 else self.active[None]
        if not bool(self.active.any(-1).all()):
            raise ValueError("every grasp needs at least one active part")
        self.n_active = self.active.sum(-1).to(ta.dtype)  # (B,) or (1,)
        self.posture = ta.tensor(posture)
        self.posture = self.posture if self.posture.dim() == 2 else self.posture[None]
        self.span = (model.upper - model.lower).clamp_min(1e-3)
        self.spf_threshold, self.spf_eta = spf_threshold, spf_eta

    @staticmethod
    def active_mask(model: HandModel, parts: list[str]) -> torch.Tensor:
        """(Bp,) bool: the named parts of ``model``."""
        mask = torch.zeros(len(model.part_names), dtype=torch.bool)
        mask[[model.part_names.index(p) for p in parts]] = True
        return mask

    def _normals(self, p: torch.Tensor, h: float = 1e-3) -> torch.Tensor:
        """Outward object normals at points (..., 3) by central differences of the SDF (differentiable)."""
        e = torch.eye(3, dtype=p.dtype, device=p.device) * h
        v = self.sdf.query(p.unsqueeze(-2) + torch.cat([e, -e]))  # (..., 6): the six probes in one query
        g = (v[..., :3] - v[..., 3:]) / (2 * h)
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
        idx, mask = self.table  # (Bp, Pmax)
        dist = d.abs()[:, idx]  # (B, Bp, Pmax)
        dist = torch.where(mask, dist, torch.full_like(dist, 1.0))
        # each part's closest point: its distance, and (below) the object normal there
        touch_per_part = dist.amin(-1)  # (B, Bp)
        nearest = dist.detach().argmin(-1)  # (B, Bp)
        point_idx = idx[torch.arange(idx.shape[0], device=d.device)[None], nearest]  # (B, Bp)
        contact_pts = torch.gather(pts, 1, point_idx[..., None].expand(-1, -1, 3))  # (B, Bp, 3)
        normals = self._normals(contact_pts)  # (B, Bp, 3)
        act = self.active.to(d.dtype)  # (B, Bp) or (1, Bp)
        closure = ((normals * act[..., None]).sum(1) / self.n_active[:, None]).pow(2).sum(-1)
        posture = (((q - self.posture) / self.span) ** 2).mean(-1)
        t = {
            "touch": (touch_per_part * act).sum(-1) / self.n_active,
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
