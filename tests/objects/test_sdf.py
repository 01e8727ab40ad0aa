import numpy as np
import pytest
import torch
import trimesh

from cedex.objects.sdf import SDFGrid, compute_sdf
from cedex.tensor_args import TensorArgs

F64 = TensorArgs(dtype=torch.float64)


def _near_surface_points(mesh, n=1000, seed=0):
    rng = np.random.default_rng(seed)
    pts, fid = trimesh.sample.sample_surface(mesh, n, seed=seed)
    return pts + rng.uniform(-0.01, 0.01, (n, 1)) * mesh.face_normals[fid]  # within +-1 cm


@pytest.fixture(scope="module", params=["icosphere", "torus", "box"])
def mesh_and_grid(request):
    mesh = {
        "icosphere": lambda: trimesh.creation.icosphere(subdivisions=4, radius=0.04),
        "torus": lambda: trimesh.creation.torus(0.04, 0.012),
        "box": lambda: trimesh.creation.box(extents=(0.05, 0.08, 0.03)),
    }[request.param]()
    sdf = compute_sdf(mesh)  # default resolution (64)
    return mesh, SDFGrid.from_arrays(sdf.values, sdf.origin, sdf.spacing, F64), sdf


def test_agrees_with_exact_signed_distance(mesh_and_grid):
    mesh, grid, _ = mesh_and_grid
    pts = _near_surface_points(mesh)
    exact = -trimesh.proximity.signed_distance(mesh, pts)  # trimesh: positive inside
    got = grid.query(torch.from_numpy(pts)).numpy()
    err = np.abs(got - exact)
    assert err.max() < 2e-3, f"max error {err.max() * 1e3:.2f} mm"
    assert np.median(err) < 5e-4


def test_sign_convention_and_origin(mesh_and_grid):
    mesh, grid, sdf = mesh_and_grid
    pts, fid = trimesh.sample.sample_surface(mesh, 200, seed=2)
    n = mesh.face_normals[fid]
    assert (grid.query(torch.from_numpy(pts - 3e-3 * n)) < 0).all()  # negative inside
    assert (grid.query(torch.from_numpy(pts + 3e-3 * n)) > 0).all()
    R = sdf.values.shape[0]
    # voxel [i,j,k] sits at origin + spacing * (i,j,k)
    i, j, k = R // 3, R // 2, 2 * R // 3
    p = sdf.origin + sdf.spacing * np.array([i, j, k])
    assert grid.query(torch.from_numpy(p)).item() == pytest.approx(float(sdf.values[i, j, k]), abs=1e-7)


def test_gradient_matches_finite_differences(mesh_and_grid):
    mesh, grid, sdf = mesh_and_grid
    pts = torch.from_numpy(_near_surface_points(mesh, 50, seed=3))
    p = pts.clone().requires_grad_(True)
    (g,) = torch.autograd.grad(grid.query(p).sum(), p)
    eps = 1e-6
    fd = torch.stack([(grid.query(pts + eps * e) - grid.query(pts - eps * e)) / (2 * eps) for e in torch.eye(3, dtype=torch.float64)], -1)
    torch.testing.assert_close(g, fd, atol=1e-5, rtol=1e-4)
    # the gradient of a distance field has about unit length near the surface
    assert torch.median(g.norm(dim=-1)).item() == pytest.approx(1.0, abs=0.1)


def test_outside_the_box_keeps_growing(mesh_and_grid):
    _, grid, sdf = mesh_and_grid
    hi = grid.bounds[1]
    d = torch.tensor([0.0, 0.05, 0.1, 0.5], dtype=torch.float64)
    p = torch.stack([hi[0] + d, torch.zeros_like(d), torch.zeros_like(d)], -1)
    v = grid.query(p)
    assert torch.all(v[1:] > v[:-1])
    torch.testing.assert_close(v - v[0], d, atol=1e-9, rtol=0)
    p = p.clone().requires_grad_(True)
    (g,) = torch.autograd.grad(grid.query(p)[2], p)
    assert g[2, 0].item() == pytest.approx(1.0, abs=1e-6) and torch.isfinite(g).all()


def test_batched_equals_one_at_a_time(mesh_and_grid):
    mesh, grid, _ = mesh_and_grid
    pts = torch.from_numpy(_near_surface_points(mesh, 24, seed=5)).reshape(2, 3, 4, 3)
    batched = grid.query(pts)
    assert batched.shape == (2, 3, 4)
    single = torch.stack([grid.query(p) for p in pts.reshape(-1, 3)]).reshape(2, 3, 4)
    torch.testing.assert_close(batched, single, atol=0, rtol=0)


def test_float32_tensor_args():
    mesh = trimesh.creation.box(extents=(0.04, 0.04, 0.04))
    sdf = compute_sdf(mesh, resolution=24)
    grid = SDFGrid.from_arrays(sdf.values, sdf.origin, sdf.spacing, TensorArgs())
    v = grid.query(torch.tensor([[0.0, 0.0, 0.03]]))
    assert v.dtype == torch.float32 and v.item() == pytest.approx(0.01, abs=1e-3)


def test_watertight_dev_mesh_sdf_within_2mm(dev_objects_dir):
    from cedex.objects.mesh_io import load_mesh
    from cedex.objects.watertight import make_watertight

    mesh = load_mesh(dev_objects_dir / "Donut_3fd993924ef28b30cb1981abcfe85234.obj").mesh
    wt = make_watertight(mesh)
    assert wt.method == "source"  # this one is closed as shipped
    sdf = compute_sdf(wt.mesh)
    grid = SDFGrid.from_arrays(sdf.values, sdf.origin, sdf.spacing, F64)
    pts = _near_surface_points(mesh, seed=11)
    exact = -trimesh.proximity.signed_distance(mesh, pts)
    err = np.abs(grid.query(torch.from_numpy(pts)).numpy() - exact)
    assert err.max() < 2e-3, f"max error {err.max() * 1e3:.2f} mm"


def test_candidate_distance_matches_trimesh():
    from cedex.objects.distance import SurfaceDistance

    mesh = trimesh.creation.torus(0.04, 0.012, major_sections=24, minor_sections=12)
    sd = SurfaceDistance(mesh, spacing=0.001)
    pts = np.random.default_rng(0).uniform(-0.06, 0.06, (2000, 3))
    d, cp, _ = sd.exact(pts, k=8)
    cp_ref, d_ref, _ = trimesh.proximity.closest_point(mesh, pts)
    err = np.abs(d - d_ref)
    assert err.max() < 5e-4  # where the true closest face has no nearby sample, a neighbour's
    assert (err < 1e-6).mean() > 0.99
    assert np.all(d >= d_ref - 1e-6)  # a distance to some face: never below the true one (trimesh is good to ~1 um)


def _grid_sample_query(grid: SDFGrid, points: torch.Tensor) -> torch.Tensor:
    """The same field through torch's ``grid_sample`` (an independent trilinear implementation)."""
    import torch.nn.functional as F

    pc = torch.maximum(torch.minimum(points, grid._upper), grid.origin)
    uvw = (pc - grid.origin) / (grid._upper - grid.origin) * 2 - 1
    zyx = grid.values.permute(2, 1, 0).contiguous()[None, None]
    val = F.grid_sample(zyx, uvw.reshape(1, -1, 1, 1, 3), mode="bilinear", padding_mode="border", align_corners=True)
    d = points - pc
    sq = (d * d).sum(-1)
    return val.reshape(points.shape[:-1]) + torch.sqrt(sq.clamp_min(1e-30)) * (sq > 0)


def test_trilinear_value_and_gradient_match_grid_sample():
    """A random non-cubic grid: values agree with grid_sample inside, beyond and exactly on
    the box corners; gradients inside and beyond (on the faces the two pick different
    one-sided derivatives); float64 gradcheck passes."""
    gen = torch.Generator().manual_seed(3)
    values = torch.randn(7, 9, 11, generator=gen, dtype=torch.float64)
    grid = SDFGrid(values, torch.tensor([-0.03, -0.04, -0.05], dtype=torch.float64), 0.01)
    pts = torch.rand(4, 300, 3, generator=gen, dtype=torch.float64) * 0.16 - 0.08
    corners = torch.stack([grid.origin, grid._upper])[None]  # exactly on the box corners
    pts = torch.cat([pts, corners.expand(4, -1, -1)], dim=1).requires_grad_(True)
    ours, ref = grid.query(pts), _grid_sample_query(grid, pts)
    assert torch.allclose(ours, ref, atol=1e-12)
    (g_ours,) = torch.autograd.grad(ours.sum(), pts)
    (g_ref,) = torch.autograd.grad(_grid_sample_query(grid, pts).sum(), pts)
    assert torch.allclose(g_ours[:, :300], g_ref[:, :300], atol=1e-9)
    probe = (torch.rand(20, 3, generator=gen, dtype=torch.float64) * 0.05 - 0.025).requires_grad_(True)
    assert torch.autograd.gradcheck(grid.query, (probe,))
