"""Initial grasps: wrist poses spread uniformly around the object, palm facing it."""

from __future__ import annotations

import math

import torch
import torch.nn.functional as F

from ..hands.model import HandModel
from ..perturb import jitter_pose
from ..rotations import axis_angle_to_matrix


def fibonacci_sphere(n: int, dtype=torch.float64) -> torch.Tensor:
    """n near-uniform unit directions (n, 3) on the sphere (golden-angle spiral)."""
    i = torch.arange(n, dtype=dtype) + 0.5
    z = 1 - 2 * i / n
    r = torch.sqrt((1 - z * z).clamp_min(0))
    phi = math.pi * (3 - math.sqrt(5)) * i
    return torch.stack([r * torch.cos(phi), r * torch.sin(phi), z], dim=-1)


def rotation_between(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """The smallest rotation taking unit vector a (3,) to each unit vector b (n, 3): (n, 3, 3)."""
    a = F.normalize(a, dim=-1).expand_as(b)
    b = F.normalize(b, dim=-1)
    axis = torch.cross(a, b, dim=-1)
    s = axis.norm(dim=-1)
    c = (a * b).sum(-1)
    angle = torch.atan2(s, c)
    # antiparallel: any axis perpendicular to a
    perp = torch.cross(a, torch.tensor([1.0, 0.0, 0.0], dtype=a.dtype).expand_as(a), dim=-1)
    perp = torch.where(perp.norm(dim=-1, keepdim=True) < 1e-6,
                       torch.cross(a, torch.tensor([0.0, 1.0, 0.0], dtype=a.dtype).expand_as(a), dim=-1), perp)
    axis = torch.where(s[:, None] < 1e-9, perp, axis)
    return axis_angle_to_matrix(axis, angle)


def initial_joints(model: HandModel, n: int, generator: torch.Generator) -> torch.Tensor:
    """Joint values (n, D) in the spec's pre-grasp range.

    ``init.joint_range`` gives a joint's range in radians; otherwise ``init.joint_fraction``
    [lo, hi] is measured from the joint's opening limit (lower limit for closing
    direction +1, upper for -1); joints that do not close (direction 0) take the
    same width about their mid-range.
    """
    spec = model.spec
    lower = model.lower.detach().cpu().double()
    upper = model.upper.detach().cpu().double()
    span = upper - lower
    f_lo, f_hi = spec.init_joint_fraction
    lo = torch.empty_like(lower)
    hi = torch.empty_like(lower)
    direction = model.closing_direction.detach().cpu()
    for j, name in enumerate(model.joint_names):
        if name in spec.init_joint_range:
            lo[j], hi[j] = spec.init_joint_range[name]
        elif direction[j] > 0:
            lo[j], hi[j] = lower[j] + f_lo * span[j], lower[j] + f_hi * span[j]
        elif direction[j] < 0:
            lo[j], hi[j] = upper[j] - f_hi * span[j], upper[j] - f_lo * span[j]
        else:
            mid, half = (lower[j] + upper[j]) / 2, (f_hi - f_lo) * span[j] / 2
            lo[j], hi[j] = mid - half, mid + half
    u = torch.rand(n, len(model.joint_names), generator=generator, dtype=torch.float64)
    return torch.minimum(torch.maximum(lo + (hi - lo) * u, lower), upper)


def initial_poses(
    model: HandModel, object_points: torch.Tensor, n: int, generator: torch.Generator
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """n initial grasps around an object centred at the origin of its frame.

    Directions d on a Fibonacci sphere; the palm centre sits at distance
    (bounding radius + spec ``init.distance``) along d, the palm's approach
    direction points at the object (-d), with a random roll about it.
    Returns wrist_pos (n, 3), wrist_rot (n, 3, 3), q (n, D), float64 on the CPU.
    """
    pts = object_points.detach().cpu().double()
    radius = float(pts.norm(dim=-1).max())
    dirs = fibonacci_sphere(n)
    approach = model.palm_approach.detach().cpu().double()
    centre = model.palm_center.detach().cpu().double()
    align = rotation_between(approach, -dirs)  # (n, 3, 3)
    roll = torch.rand(n, generator=generator, dtype=torch.float64) * 2 * math.pi
    rot = axis_angle_to_matrix(-dirs, roll) @ align
    palm_at = dirs * (radius + model.spec.init_distance)
    pos = palm_at - (rot @ centre[:, None]).squeeze(-1)
    # a no-op unless CEDEX_PERTURB asks for jitter
    q = initial_joints(model, n, generator)
    return jitter_pose(pos, rot, q, model.lower.detach().cpu(), model.upper.detach().cpu())
