"""GenDexGrasp's hand-agnostic contact loss: the ablation without kinematic alignment.

No robot part is assigned to any contact point. For every object point o with outward
normal n_o the hand surface's *aligned distance* is

    d(o) = min_h |h - o| * exp(2 (1 - cos(h - o, n_o))),    cos = (h - o).n_o / (|h - o| + 1e-5),

so a hand point in front of the surface (along the normal) is nearer than one at the same
distance behind it; the predicted contact value is c(o) = 1 - 2 (sigmoid(10 sqrt(d)) - 0.5),
1 where the hand touches, falling toward 0 far away; the loss is the mean over ALL the
object's points of |c(o) - c^h(o)|, c^h the human map's value, so touching where the map is
0 costs as much as missing where it is 1 (GenDexGrasp, CMapAdam ``compute_energy_align_dist``;
docs/design.md, "Energy").

The min over hand points is a (B, N, P) search: it runs without autograd, in chunks of object
points, and only its winners are evaluated again with autograd, (B, N) of them; that is the
gradient of the min (the subgradient of its argmin) at a fraction of the memory.

Shapes: B grasps, N object points (padded to the batch's largest object), P hand points.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

# (B, n, P) pairs of one chunk of the search: on the CPU 2^16 (the chunk stays in cache: 1.5-2x
# faster than 2^22, measured on a loaded machine), on a GPU 2^24 (fewer, larger kernels)
CHUNK_ELEMENTS = {"cpu": 1 << 16, "cuda": 1 << 24}
COS_GUARD = 1e-5  # GenDexGrasp's guard in cos = (h - o).n / (|h - o| + 1e-5)
SQRT_GUARD = 1e-16  # m: under sqrt(d), so the contact value has a finite gradient where d = 0
NORM_GUARD = 1e-30  # m^2: under |h - o|, finite gradient where a hand point sits on an object point (float32 holds it)


@dataclass
class AgnosticTargets:
    """Each grasp's object points and normals (B, N, 3), the target contact values (B, N) of its
    map and the weight of each point in the mean (B, N): 1 / N_o on the object's N_o points,
    0 on padding. ``rows_r``, ``rows_s`` (B, N, 5): [-2o, 1, |o|^2] and -2 [n, 0, -o.n], the
    search's per-point rows (:func:`nearest_aligned`)."""

    points: torch.Tensor
    normals: torch.Tensor
    target: torch.Tensor
    weight: torch.Tensor
    rows_r: torch.Tensor
    rows_s: torch.Tensor

    needs_hand = True  # the loss reads the hand surface points, not the part SDFs

    def loss(self, model, pose, hand: torch.Tensor) -> torch.Tensor:
        """(B,) the L1 contact loss at hand surface points ``hand`` (B, P, 3)."""
        return agnostic_contact_loss(hand, self)

    def rows(self, idx: torch.Tensor, batch: int) -> "AgnosticTargets":
        """The targets of rows ``idx`` (B',) of the batch (``batch`` grasps), in that order."""
        return AgnosticTargets(*(t.index_select(0, idx) for t in (self.points, self.normals, self.target, self.weight,
                                                                    self.rows_r, self.rows_s)))


def build_agnostic_targets(ta, objects: list[tuple[torch.Tensor, torch.Tensor]], targets: list[torch.Tensor],
                           object_of_map: list[int], per_map: int) -> AgnosticTargets:
    """The targets of a batch of maps, ``per_map`` grasps each, rows map-major.

    ``objects``: (points (N_o, 3), unit outward normals (N_o, 3)) per object of the batch;
    ``targets``: each map's contact values (N_o,) on its object ``object_of_map[k]``.
    Objects with fewer points are padded (weight 0), so one tensor holds the batch.
    """
    n = max(int(p.shape[0]) for p, _ in objects)
    pts = torch.zeros(len(objects), n, 3, dtype=ta.dtype, device=ta.device)
    nrm = torch.zeros_like(pts)
    w = torch.zeros(len(objects), n, dtype=ta.dtype, device=ta.device)
    for i, (p, nn) in enumerate(objects):
        pts[i, : p.shape[0]] = ta.tensor(p)
        nrm[i, : p.shape[0]] = ta.tensor(nn)
        w[i, : p.shape[0]] = 1.0 / p.shape[0]
    tgt = torch.zeros(len(targets), n, dtype=ta.dtype, device=ta.device)
    for k, t in enumerate(targets):
        tgt[k, : t.shape[0]] = ta.tensor(t)
    obj = torch.as_tensor(object_of_map, device=ta.device).repeat_interleave(per_map)  # (B,)
    rows = torch.arange(len(targets), device=ta.device).repeat_interleave(per_map)
    points, normals = pts.index_select(0, obj), nrm.index_select(0, obj)
    ones = torch.ones_like(points[..., :1])
    rows_r = torch.cat([-2.0 * points, ones, (points * points).sum(-1, keepdim=True)], -1)
    rows_s = -2.0 * torch.cat([normals, torch.zeros_like(ones), -(points * normals).sum(-1, keepdim=True)], -1)
    return AgnosticTargets(points, normals, tgt.index_select(0, rows), w.index_select(0, obj), rows_r, rows_s)


def aligned_distance(hand: torch.Tensor, points: torch.Tensor, normals: torch.Tensor) -> torch.Tensor:
    """|h - o| exp(2 (1 - cos(h - o, n_o))) of paired points: hand, points, normals (..., 3) -> (...)."""
    delta = hand - points
    r = ((delta * delta).sum(-1) + NORM_GUARD).sqrt()
    cos = (delta * normals).sum(-1) / (r + COS_GUARD)
    return r * torch.exp(2.0 * (1.0 - cos))


def contact_value(d: torch.Tensor) -> torch.Tensor:
    """GenDexGrasp's predicted contact value 1 - 2 (sigmoid(10 sqrt(d)) - 0.5) of an aligned distance (m)."""
    return 1.0 - 2.0 * (torch.sigmoid(10.0 * torch.sqrt(d + SQRT_GUARD)) - 0.5)


@torch.no_grad()
def nearest_aligned(hand: torch.Tensor, t: AgnosticTargets, chunk_elements: int | None = None) -> torch.Tensor:
    """(B, N) index of the hand point (of ``hand`` (B, P, 3)) with the least aligned distance to each
    object point, ``n`` object points at a time.

    One batched product per chunk gives both |h - o|^2 = [h, |h|^2, 1].[-2o, 1, |o|^2] and
    -2 (h - o).n = [h, |h|^2, 1].(-2 [n, 0, -o.n]), as (B, 2n, P) rows, so the reduction runs along
    the last axis (contiguous). The search ranks |h - o| exp(-2 cos), the aligned distance over the
    constant e^2: two passes fewer over the chunk."""
    h = hand.detach().to(t.points.dtype)
    B, P, _ = h.shape
    N = t.points.shape[1]
    h_aug = torch.cat([h, (h * h).sum(-1, keepdim=True), torch.ones_like(h[..., :1])], -1)
    h_aug = h_aug.transpose(1, 2).contiguous()  # (B, 5, P)
    if chunk_elements is None:
        chunk_elements = CHUNK_ELEMENTS.get(h.device.type, CHUNK_ELEMENTS["cuda"])
    step = max(1, chunk_elements // max(1, B * P))
    out = torch.empty(B, N, dtype=torch.long, device=h.device)
    for a in range(0, N, step):
        b = min(N, a + step)
        prod = torch.bmm(torch.cat([t.rows_r[:, a:b], t.rows_s[:, a:b]], 1), h_aug)  # (B, 2n, P)
        r, s = prod[:, : b - a], prod[:, b - a:]
        r.clamp_min_(0.0).sqrt_()  # |h - o|
        s.div_(r + COS_GUARD).exp_().mul_(r)  # -2 cos, then the aligned distance / e^2
        out[:, a:b] = s.argmin(dim=2)
    return out


def predicted_contact(hand: torch.Tensor, t: AgnosticTargets) -> torch.Tensor:
    """(B, N) the predicted contact value c(o) of every object point from the hand points ``hand``
    (B, P, 3), differentiable in them."""
    B, P, _ = hand.shape
    idx = nearest_aligned(hand, t)  # (B, N)
    # the winners, gathered from the point-major rows (the hand model's layout): index_select's
    # backward is one index_add
    flat = hand.transpose(0, 1).reshape(P * B, 3)
    rows = idx * B + torch.arange(B, device=idx.device)[:, None]
    h = flat.index_select(0, rows.reshape(-1)).view(B, -1, 3)
    return contact_value(aligned_distance(h, t.points, t.normals))


def agnostic_contact_loss(hand: torch.Tensor, t: AgnosticTargets) -> torch.Tensor:
    """(B,) mean over each grasp's object points of |c(o) - c^h(o)| at hand points ``hand`` (B, P, 3)."""
    return (t.weight * (predicted_contact(hand, t) - t.target).abs()).sum(-1)


def sdf_normals(sdf, points: torch.Tensor) -> torch.Tensor:
    """Unit outward normals (N, 3) at object points (N, 3): the normalised gradient of ``sdf.query``
    (for objects given without normals)."""
    with torch.enable_grad():
        p = points.detach().clone().requires_grad_(True)
        (g,) = torch.autograd.grad(sdf.query(p).sum(), p)
    return torch.nn.functional.normalize(g, dim=-1)
