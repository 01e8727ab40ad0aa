"""Signed distances of primitives and hulls against analytic values."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch
import trimesh

from cedex.hands.geometry import (
    convex_signed_distance,
    hull_grid,
    mesh_unsigned_distance,
    sdf_box,
    sdf_capsule,
    sdf_cylinder,
    sdf_sphere,
)
from cedex.hands.model import HandModel
from cedex.hands.shapes import ShapeSet
from cedex.hands.tree import Geometry
from cedex.rotations import origin_to_transform_np
from cedex.tensor_args import TensorArgs

F64 = TensorArgs(dtype=torch.float64)
T = lambda *x: torch.tensor(x, dtype=torch.float64)  # noqa: E731


def test_capsule_known_distances():
    r, hl = T(0.01), T(0.02)
    # beside the cylinder part, beyond the cap, on the axis inside, at the centre
    pts = T([0.03, 0.0, 0.0], [0.0, 0.0, 0.05], [0.0, 0.0, 0.025], [0.0, 0.0, 0.0], [0.0, 0.004, 0.0],
            [0.02, 0.0, 0.04])
    want = T(0.02, 0.02, -0.005, -0.01, -0.006, math.hypot(0.02, 0.02) - 0.01)
    assert torch.allclose(sdf_capsule(pts, r, hl), want, atol=1e-12)


def test_box_known_distances():
    half = T(0.01, 0.02, 0.03)
    pts = T([0.0, 0.0, 0.0], [0.015, 0.0, 0.0], [0.0, 0.0, -0.04], [0.02, 0.03, 0.0], [0.013, 0.025, 0.035],
            [0.0, 0.019, 0.0])
    want = T(-0.01, 0.005, 0.01, math.hypot(0.01, 0.01), math.sqrt(0.003**2 + 0.005**2 + 0.005**2), -0.001)
    assert torch.allclose(sdf_box(pts, half), want, atol=1e-12)


def test_sphere_and_cylinder_known_distances():
    assert torch.allclose(sdf_sphere(T([0.0, 0.03, 0.04]), T(0.01)), T(0.04), atol=1e-12)
    r, hl = T(0.01), T(0.02)
    pts = T([0.0, 0.0, 0.0], [0.02, 0.0, 0.0], [0.0, 0.0, 0.03], [0.013, 0.0, 0.024], [0.008, 0.0, 0.0])
    want = T(-0.01, 0.01, 0.01, 0.005, -0.002)
    assert torch.allclose(sdf_cylinder(pts, r, hl), want, atol=1e-12)


def test_sdf_gradients_finite_at_kinks():
    """At the centre of a sphere and on a box's edges the gradient is finite (no NaN)."""
    p = torch.zeros(1, 3, dtype=torch.float64, requires_grad=True)
    (sdf_sphere(p, T(0.01)).sum() + sdf_box(p + T(0.01, 0.02, 0.0), T(0.01, 0.02, 0.03)).sum()).backward()
    assert torch.isfinite(p.grad).all()


def test_mesh_distance_matches_box_analytic():
    box = trimesh.creation.box((0.02, 0.04, 0.06))
    q = np.random.default_rng(1).uniform(-0.05, 0.05, (4000, 3))
    exact = sdf_box(torch.as_tensor(q), T(0.01, 0.02, 0.03)).numpy()
    assert np.abs(convex_signed_distance(box, q) - exact).max() < 1e-12
    assert np.abs(mesh_unsigned_distance(box.vertices, box.faces, q) - np.abs(exact)).max() < 1e-12


def test_mesh_distance_matches_brute_force_on_a_nonconvex_mesh():
    mesh = trimesh.creation.annulus(r_min=0.01, r_max=0.02, height=0.01)
    q = np.random.default_rng(2).uniform(-0.03, 0.03, (300, 3))
    dense, _ = trimesh.sample.sample_surface(mesh, 400000, seed=0)
    brute = np.array([np.linalg.norm(dense - x, axis=1).min() for x in q])
    ours = mesh_unsigned_distance(mesh.vertices, mesh.faces, q)
    assert np.all(ours <= brute + 1e-12)  # exact distance never exceeds a sample's distance
    assert np.abs(ours - brute).max() < 5e-4


def test_shapeset_transforms_and_hull_grid_accuracy():
    """A box given as a mesh (hull grid) and as a primitive give the same distances."""
    origin = origin_to_transform_np((0.01, -0.02, 0.03), (0.3, -0.2, 0.5))
    box = trimesh.creation.box((0.03, 0.02, 0.05))
    prim = Geometry("box", origin, (0.03, 0.02, 0.05))
    mesh = Geometry("mesh", origin, (), vertices=np.asarray(box.vertices), faces=np.asarray(box.faces))
    shapes = ShapeSet([(0, prim), (1, mesh)], 2, np.array([0, 1]), 2, F64, mesh_resolution=48)
    pose = torch.eye(4, dtype=torch.float64).repeat(1, 2, 1, 1)
    pose[0, :, :3, 3] = T(0.1, 0.0, -0.05)
    pts = torch.randn(1, 2000, 3, dtype=torch.float64, generator=torch.Generator().manual_seed(0)) * 0.03
    pts = pts + pose[0, 0, :3, 3] + torch.as_tensor(origin[:3, 3])
    d = shapes.part_sdf(pose, pts)[0]
    near = d[:, 0].abs() < 0.01
    # trilinear interpolation of an exact SDF: errors only near edges, far below a millimetre
    assert (d[near, 0] - d[near, 1]).abs().max() < 1e-3
    assert (d[near, 0] - d[near, 1]).abs().median() < 1e-4
    # beyond the grid: the clamped value plus the distance to the grid, an upper
    # bound (triangle inequality) within 15 % of the true distance
    far = d[:, 0] > 0.02
    assert (d[far, 1] >= d[far, 0] - 1e-3).all()
    assert ((d[far, 1] - d[far, 0]) / d[far, 0]).max() < 0.15


def test_hull_grid_values_are_exact_at_nodes():
    box = trimesh.creation.box((0.02, 0.02, 0.04))
    g = Geometry("mesh", np.eye(4), (), vertices=np.asarray(box.vertices), faces=np.asarray(box.faces))
    grid = hull_grid(g, 16)
    axes = [np.linspace(grid.lo[i], grid.hi[i], 16) for i in range(3)]
    pts = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
    exact = sdf_box(torch.as_tensor(pts), T(0.01, 0.01, 0.02)).numpy().reshape(16, 16, 16)
    assert np.abs(grid.values - exact).max() < 1e-12


@pytest.mark.parametrize("kind", ["box", "capsule", "sphere", "cylinder"])
def test_model_surface_points_lie_on_their_link(kind):
    """Surface points are on their own link's surface and their normals point outward."""
    model = HandModel.load("tests/hand_specs/gripper2.yaml", F64)
    q = ((model.lower + model.upper) / 2)[None]
    pose = model.forward(torch.zeros(1, 3, dtype=torch.float64), torch.eye(3, dtype=torch.float64)[None], q)
    pts, nrm = model.surface_points(pose)
    own = model.link_sdf(pose, pts)[0].gather(1, model.surface_link[:, None])[:, 0]
    kinds = []
    for li, name in enumerate(model.link_names):
        for g in model.tree.links[name].collision:
            kinds.append((li, g.kind))
    links_of_kind = {li for li, k in kinds if k == kind}
    sel = torch.tensor([int(l) in links_of_kind for l in model.surface_link])
    assert sel.any()
    assert own[sel].abs().max() < 1e-4  # within the 0.1 mm nudge of the outer-surface test
    out = model.link_sdf(pose, pts + 2e-3 * nrm)[0].gather(1, model.surface_link[:, None])[:, 0]
    assert (out[sel] > 1.5e-3).all()


from tests.hands.hand_cases import all_hand_params  # noqa: E402


@pytest.mark.parametrize("hand", all_hand_params())
def test_bounding_spheres_and_candidate_hand_sdf(hand):
    """The broad phase of the penetration phase: every point inside a shape lies in that shape's
    bounding sphere; the candidate hand SDF equals the full one on the points it keeps, and its
    penetration sum equals the full sum once C covers the points inside bounding spheres."""
    model = HandModel.load(hand, F64)
    gen = torch.Generator().manual_seed(7)
    B = 6
    q = model.lower + (model.upper - model.lower) * torch.rand(B, model.dof, generator=gen, dtype=torch.float64)
    pose = model.forward(torch.zeros(B, 3, dtype=torch.float64), torch.eye(3, dtype=torch.float64).expand(B, 3, 3), q)
    # points around the hand's surface, a third of them inside it
    surf = model.surface_positions(pose)  # (B, P, 3)
    pts = surf[0, torch.randint(0, surf.shape[1], (600,), generator=gen)]
    pts = pts + 0.012 * torch.randn(pts.shape, generator=gen, dtype=torch.float64)
    shapes = model.shapes
    sd = shapes.shape_sdf(pose.links, pts)  # (B, G, N)
    T = pose.links[:, shapes.shape_link]
    centres = (T[..., :3, :3] @ shapes.bound_center[..., None]).squeeze(-1) + T[..., :3, 3]  # (B, G, 3)
    dist = (pts[None, None] - centres[:, :, None]).norm(dim=-1)  # (B, G, N)
    inside = sd < 0
    assert inside.any()
    assert torch.all(dist[inside] <= shapes.bound_radius[None, :, None].expand_as(dist)[inside] + 1e-9)

    full = model.hand_sdf(pose, pts)  # (B, N)
    all_c = model.hand_sdf_candidates(pose, pts, pts.shape[0])
    assert torch.allclose(all_c.sort(dim=1).values, full.sort(dim=1).values, atol=1e-12)
    n_near = int((shapes.bound_gap(pose.links, pts) <= 0).sum(1).max())
    cand = model.hand_sdf_candidates(pose, pts, n_near)
    assert torch.allclose(torch.relu(-cand).sum(1), torch.relu(-full).sum(1), atol=1e-12)
    assert n_near < pts.shape[0]  # the broad phase prunes
