"""nearest_point_to_rays (the alignment's inner loop) against the explicit foot-of-perpendicular distance."""

import torch

from cedex.align import nearest_point_to_rays


def _explicit(points, origin, dirs):
    rel = points - origin
    t = (dirs @ rel.T).clamp_min(0.0)
    foot = origin + t[..., None] * dirs[:, None, :]
    return ((points[None] - foot) ** 2).sum(-1).argmin(dim=1)


def test_matches_the_explicit_distance():
    g = torch.Generator().manual_seed(0)
    for n, m in ((512, 300), (2048, 2048)):
        pts = 0.05 * torch.randn(n, 3, generator=g, dtype=torch.float64)
        origin = pts.mean(0)
        dirs = torch.nn.functional.normalize(torch.randn(m, 3, generator=g, dtype=torch.float64), dim=-1)
        assert torch.equal(nearest_point_to_rays(pts, origin, dirs), _explicit(pts, origin, dirs))


def test_points_behind_the_origin_count_by_their_distance():
    pts = torch.tensor([[-1.0, 0.0, 0.0], [-0.2, 0.5, 0.0], [2.0, 0.3, 0.0]], dtype=torch.float64)
    dirs = torch.tensor([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]], dtype=torch.float64)
    assert nearest_point_to_rays(pts, torch.zeros(3, dtype=torch.float64), dirs).tolist() == [2, 0]


def test_chunked_rays_equal_one_ray_at_a_time():
    g = torch.Generator().manual_seed(1)
    pts = 0.03 * torch.randn(400, 3, generator=g, dtype=torch.float64)
    dirs = torch.nn.functional.normalize(torch.randn(53, 3, generator=g, dtype=torch.float64), dim=-1)
    origin = pts.mean(0)
    one = torch.cat([nearest_point_to_rays(pts, origin, dirs[i:i + 1]) for i in range(dirs.shape[0])])
    assert torch.equal(nearest_point_to_rays(pts, origin, dirs, chunk=7), one)
    assert torch.equal(nearest_point_to_rays(pts, origin, dirs), one)
