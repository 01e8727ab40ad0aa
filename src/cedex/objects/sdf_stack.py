"""The SDF grids of several objects as one lookup: a batch of grasps on different objects.

The optimiser evaluates every pose's hand points in the SDF of that pose's own object; one
lookup over the stacked grids replaces one per object, so a shard's grasps form one batch.
"""

from __future__ import annotations

import torch

from .sdf import SDFGrid, _GridLookup, box_value_and_gradient


class SDFStack:
    """O grids of one shape (R0, R1, R2), each pose routed to its object's grid.

    ``object_of_pose`` (B,): the grid of each pose. Queries take points (..., B, 3), the pose
    on the second-last axis (the hand model's point-major (P, B, 3) layout), and return (..., B):
    the same values and gradients as each pose's own :class:`SDFGrid`.
    """

    def __init__(self, grids: list[SDFGrid], object_of_pose: torch.Tensor):
        shapes = {g.shape for g in grids}
        if len(shapes) != 1:
            raise ValueError(f"SDFStack: the grids need one shape, got {sorted(shapes)}")
        first = grids[0]
        self.shape = first.shape
        self.values = torch.stack([g.values for g in grids])  # (O, R0, R1, R2)
        self._flat = self.values.reshape(-1)
        self._dims = first._dims
        self._strides = first._strides
        self._corner_offsets = first._corner_offsets
        obj = object_of_pose.to(self.values.device).long()
        self.object_of_pose = obj
        self.origin = torch.stack([g.origin for g in grids])[obj]  # (B, 3)
        self._upper = torch.stack([g._upper for g in grids])[obj]  # (B, 3)
        spacing = torch.tensor([g.spacing for g in grids], dtype=first.origin.dtype, device=obj.device)
        self.spacing = spacing[obj][:, None]  # (B, 1)
        cells = self.values[0].numel()
        self._base = (obj * cells).to(torch.int64 if self._flat.numel() >= 2 ** 31 else torch.int32)  # (B,)

    @property
    def batch(self) -> int:
        return int(self.object_of_pose.shape[0])

    def rows(self, idx: torch.Tensor) -> "SDFStack":
        """The stack for poses ``idx`` (B',) of this batch, in that order (the grids are shared)."""
        sub = object.__new__(SDFStack)
        sub.__dict__.update(self.__dict__)
        idx = idx.to(self.object_of_pose.device)
        for name in ("object_of_pose", "origin", "_upper", "spacing", "_base"):
            setattr(sub, name, getattr(self, name).index_select(0, idx))
        return sub

    def query(self, points: torch.Tensor) -> torch.Tensor:
        """Signed distance (metres) at points (..., B, 3) -> (...,  B), differentiable in the points."""
        self._check(points)
        return _GridLookup.apply(points.to(self.values.dtype), self)

    def value_and_gradient(self, p: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Value (..., B) and gradient (..., B, 3) at p (..., B, 3), without autograd."""
        self._check(p)
        return box_value_and_gradient(p, self.origin, self._upper, self.spacing, self._flat, self._dims,
                                      self._strides, self._corner_offsets, self._base)

    def _check(self, points: torch.Tensor) -> None:
        if points.dim() < 2 or points.shape[-2] != self.batch or points.shape[-1] != 3:
            raise ValueError(f"SDFStack of {self.batch} poses: points need shape (..., {self.batch}, 3), "
                             f"got {tuple(points.shape)}")


def pose_sdf(grids: list, object_of_pose: torch.Tensor):
    """The SDF the optimiser queries for a batch: the object's own SDF when there is one object
    (any SDF with ``query``), else the :class:`SDFStack` of their grids."""
    if len(grids) == 1:
        return grids[0]
    return SDFStack(grids, object_of_pose)
