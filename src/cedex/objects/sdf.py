"""Signed distance grids: computed once per object, queried (differentiably) by the optimizer.

Values are sampled at ``origin + spacing * (i, j, k)`` (so ``origin`` is the
position of voxel [0,0,0]), negative inside the watertight substitute.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
import torch
import trimesh
from scipy import ndimage

from ..tensor_args import CPU, TensorArgs
from .containment import contains
from .distance import SurfaceDistance
from .watertight import grid_udf

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class SDFArrays:
    values: np.ndarray  # (R,R,R) float32, metres
    origin: np.ndarray  # (3,) float64
    spacing: float


def compute_sdf(
    mesh: trimesh.Trimesh,
    resolution: int = 64,
    padding: float = 0.01,
    exact_band: float = 0.006,
) -> SDFArrays:
    """SDF of watertight ``mesh`` on an (R,R,R) cube grid around it.

    The cube is centred on the mesh's bounding box, its side the largest extent
    plus ``padding`` (m) each way. Distances are exact within ``exact_band`` (m,
    at least 3 voxels) of the surface, from the sample feature transform beyond.
    The sign comes from ray parity (:func:`cedex.objects.containment.contains`: embree where
    installed, the winding number where the two directions disagree) inside the band and per
    connected region of the far field, so only band points cast rays.
    """
    R = int(resolution)
    lo_b, hi_b = mesh.bounds
    c = (lo_b + hi_b) / 2
    half = float((hi_b - lo_b).max()) / 2 + padding
    spacing = 2 * half / (R - 1)
    origin = c - half
    sd = SurfaceDistance(mesh, spacing=spacing / 3)
    band = max(exact_band, 3 * spacing)
    udf = grid_udf(sd, origin, spacing, (R, R, R), band=band, refine_far=True)
    inside = np.zeros((R, R, R), dtype=bool)
    in_band = udf < band
    bi = np.argwhere(in_band)
    if len(bi):
        inside[in_band] = contains(mesh, origin + spacing * bi)
    labels, n = ndimage.label(~in_band)
    if n:
        # one ray test per far-field region (all its points share the sign)
        first = ndimage.minimum_position(labels, labels, index=np.arange(1, n + 1))
        reps = np.array(first, dtype=np.float64).reshape(-1, 3)
        rep_in = contains(mesh, origin + spacing * reps)
        region_in = np.concatenate([[False], rep_in])
        inside |= region_in[labels] & ~in_band
    values = np.where(inside, -udf, udf).astype(np.float32)
    return SDFArrays(values, origin.astype(np.float64), float(spacing))


class SDFGrid:
    """Trilinear SDF queries on torch tensors; differentiable w.r.t. the points.

    Beyond the grid box the value is the one at the nearest box point plus the
    distance to the box, so it keeps growing (and has a useful gradient) outside.
    """

    def __init__(self, values: torch.Tensor, origin: torch.Tensor, spacing: float):
        self.values = values  # (R,R,R)
        self.origin = origin  # (3,)
        self.spacing = float(spacing)
        self.shape = tuple(values.shape)
        self._flat = values.reshape(-1)
        self._dims = torch.tensor(self.shape, device=values.device)
        self._upper = origin + spacing * (torch.tensor(self.shape, dtype=origin.dtype, device=origin.device) - 1)
        self._strides = (self.shape[1] * self.shape[2], self.shape[2], 1)
        self._corner_offsets = torch.tensor(
            [dx * self._strides[0] + dy * self._strides[1] + dz for dx in (0, 1) for dy in (0, 1) for dz in (0, 1)],
            dtype=torch.int32, device=values.device,
        )  # (8,) flat offsets of a cell's corners, ordered (dx, dy, dz) = 000, 001, ..., 111

    @classmethod
    def from_arrays(cls, values, origin, spacing: float, tensor_args: TensorArgs = CPU) -> "SDFGrid":
        return cls(tensor_args.tensor(values), tensor_args.tensor(origin), float(spacing))

    @property
    def bounds(self) -> torch.Tensor:
        """(2,3) lower and upper corner of the grid box."""
        return torch.stack([self.origin, self._upper])

    def query(self, points: torch.Tensor) -> torch.Tensor:
        """Signed distance (metres) at ``points`` (..., 3) -> (...).

        The value and its analytic gradient come from one gather of the eight cell corners
        (:func:`trilinear_value_and_gradient`) in a custom autograd function, so the
        backward pass is one product: the optimizer queries every hand surface point each
        iteration, and ``grid_sample``'s backward (or autograd through the clamp and the
        distance beyond the box) cost more than the whole lookup.
        """
        p = points.to(self.values.dtype).reshape(-1, 3)
        return _GridLookup.apply(p, self).reshape(points.shape[:-1])

    def value_and_gradient(self, p: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Value (M,) and gradient (M, 3) at points p (M, 3), without autograd."""
        return box_value_and_gradient(p, self.origin, self._upper, self.spacing, self._flat, self._dims,
                                      self._strides, self._corner_offsets)

    def gradient(self, points: torch.Tensor) -> torch.Tensor:
        """d SDF / d points (..., 3), by autograd."""
        with torch.enable_grad():
            p = points.detach().requires_grad_(True)
            (g,) = torch.autograd.grad(self.query(p).sum(), p)
        return g


def box_value_and_gradient(p: torch.Tensor, origin, upper, spacing, flat: torch.Tensor, dims: torch.Tensor,
                           strides: tuple[int, int, int], offsets: torch.Tensor,
                           base: torch.Tensor | None = None) -> tuple[torch.Tensor, torch.Tensor]:
    """The grid's value (...,) and gradient (..., 3) at p (..., 3), continued beyond the box.

    origin, upper: the box corners, (3,) or broadcastable against p (one box per pose);
    spacing: a float or (..., 1) alike; base: flat offset of each point's grid in ``flat``
    (broadcastable against p[..., 0]), for several grids stacked in one array. Beyond the box
    the value at the nearest box point plus the distance to the box.
    """
    pc = torch.maximum(torch.minimum(p, upper), origin)
    flat_base = None if base is None else base.expand(p.shape[:-1]).reshape(-1)
    value, g = trilinear_value_and_gradient(((pc - origin) / spacing).reshape(-1, 3), flat, dims, strides, offsets,
                                            flat_base)
    value, g = value.view(p.shape[:-1]), g.view(p.shape)
    g = torch.where(p == pc, g / spacing, torch.zeros_like(g))  # a clamped axis: constant there
    d = p - pc
    sq = (d * d).sum(-1)
    dist = torch.sqrt(sq.clamp_min(1e-30))
    out = sq > 0
    value = value + torch.where(out, dist, torch.zeros_like(dist))
    g = g + torch.where(out[..., None], d / dist[..., None], torch.zeros_like(g))
    return value, g


def trilinear_value_and_gradient(u: torch.Tensor, flat: torch.Tensor, dims: torch.Tensor, strides: tuple[int, int, int],
                                 offsets: torch.Tensor, base: torch.Tensor | None = None) -> tuple[torch.Tensor, torch.Tensor]:
    """Trilinear interpolation of a grid and its exact gradient in grid units.

    u: (M, 3) grid coordinates within [0, R - 1] per axis; flat: the grid's values (R^3,)
    in [x, y, z] order; dims: (3,) grid shape; offsets: (8,) int32 flat corner offsets.
    Returns value (M,) and d value / d u (M, 3); the gradient is the derivative of the
    interpolant itself (the same as ``grid_sample``'s backward), piecewise per cell.
    One ``index_select`` of (8, M) corners with int32 indices: 2-D advanced indexing and
    int64 broadcasting were each slower than the whole interpolation. ``base`` (M,) int: where
    each point's grid starts in ``flat`` (grids of one shape stacked), None for one grid.
    """
    i0 = torch.minimum(u.floor(), (dims - 2).to(u.dtype)).clamp_min(0)
    w = u - i0  # (M, 3) in [0, 1]
    exact = torch.float64 if flat.numel() >= 2 ** 24 else u.dtype  # integers stay exact in the product
    cell = (i0.to(exact) @ torch.tensor(strides, dtype=exact, device=u.device)).int()  # (M,)
    if base is not None:  # int64 only where the stacked grids pass int32's range
        cell = (cell.long() + base) if flat.numel() >= 2 ** 31 else cell + base.int()
        offsets = offsets.to(cell.dtype)
    v = flat.index_select(0, (offsets[:, None] + cell).reshape(-1)).view(8, -1)  # (8, M) at 4 dx + 2 dy + dz
    wx, wy, wz = w.unbind(-1)
    dx = v[4:] - v[:4]  # (4, M) differences along x, rows (dy, dz) = 00, 01, 10, 11
    vx = v[:4] + wx * dx  # interpolated along x
    dy = vx[2:] - vx[:2]  # (2, M), rows dz = 0, 1
    vxy = vx[:2] + wy * dy
    dxy = dx[:2] + wy * (dx[2:] - dx[:2])
    gz = vxy[1] - vxy[0]
    value = vxy[0] + wz * gz
    gx = dxy[0] + wz * (dxy[1] - dxy[0])
    gy = dy[0] + wz * (dy[1] - dy[0])
    return value, torch.stack([gx, gy, gz], dim=-1)


class _GridLookup(torch.autograd.Function):
    """SDF grid lookup whose backward reuses the gradient computed in the forward pass; ``grid``
    is any object with ``value_and_gradient(p (..., 3)) -> (...), (..., 3)``."""

    @staticmethod
    def forward(ctx, p, grid):
        value, grad = grid.value_and_gradient(p.detach())
        ctx.save_for_backward(grad)
        return value

    @staticmethod
    def backward(ctx, g):
        (grad,) = ctx.saved_tensors
        return g[..., None] * grad, None
