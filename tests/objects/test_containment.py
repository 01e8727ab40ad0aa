"""Inside/outside tests that repeat: ray parity, and the winding number where the parity is unsure."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from cedex.objects import containment
from cedex.objects.containment import contains, winding_number


def test_winding_number_is_one_inside_and_zero_outside_a_box():
    box = trimesh.creation.box(extents=(0.1, 0.2, 0.3))
    rng = np.random.default_rng(0)
    p = rng.uniform(-0.2, 0.2, (500, 3))
    truth = np.all(np.abs(p) < np.array([0.05, 0.1, 0.15]), axis=1)
    w = winding_number(box, p, chunk=37)  # chunks of any size give the same sum
    assert np.allclose(w[truth], 1.0, atol=1e-9) and np.allclose(w[~truth], 0.0, atol=1e-9)
    assert np.array_equal(w, winding_number(box, p))
    assert np.array_equal(w, winding_number(box, p, max_pairs=12 * 5))  # 5 points of the 12 faces at a time


def test_contains_agrees_with_the_winding_number_on_a_torus():
    torus = trimesh.creation.torus(0.05, 0.015)
    rng = np.random.default_rng(1)
    p = rng.uniform(-0.07, 0.07, (3000, 3)) * np.array([1, 1, 0.4])
    inside = contains(torus, p)
    assert 200 < inside.sum() < 2800  # both kinds are tested
    assert np.array_equal(inside, winding_number(torus, p) > 0.5)
    r = np.hypot(p[:, 0], p[:, 1])  # the analytic torus, away from its faceted surface
    far = np.abs(np.hypot(r - 0.05, p[:, 2]) - 0.015) > 1e-3
    assert np.array_equal(inside[far], (np.hypot(r - 0.05, p[:, 2]) < 0.015)[far])


class _CountingRays:
    """mesh.ray stand-in: the real hits, with one extra hit on the forward ray of the points in ``extra``
    (what a ray through an edge does when both faces report it)."""

    def __init__(self, mesh, extra):
        self.mesh, self.real, self.extra = mesh, mesh.ray, extra

    def intersects_location(self, origins, directions, multiple_hits=True):
        loc, index_ray, index_tri = self.real.intersects_location(origins, directions, multiple_hits=multiple_hits)
        return loc, np.concatenate([index_ray, np.asarray(self.extra, index_ray.dtype)]), index_tri


def test_disagreeing_rays_are_decided_by_the_winding_number_never_at_random(monkeypatch):
    """Where the forward and backward parities disagree, trimesh casts again along a direction from an
    unseeded generator (an answer that may change from run to run); here the winding number decides."""
    cube = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    pts = np.array([[0.1, 0.2, 0.0], [0.7, 0.0, 0.0], [0.0, 0.0, 0.3]])  # inside, outside, inside
    assert contains(cube, pts).tolist() == [True, False, True]

    def no_random(*a, **k):
        raise AssertionError("an unseeded random direction was drawn")

    monkeypatch.setattr(trimesh.util, "random_generator", no_random)
    # rays are cast for the points inside the bounding box (0 and 2: rays 0 and 1 forward, 2 and 3 back):
    # one more hit on the forward rays of both makes their parities disagree
    monkeypatch.setattr(cube, "ray", _CountingRays(cube, extra=[0, 1]))
    decided = []
    real = containment.winding_number
    monkeypatch.setattr(containment, "winding_number", lambda m, q, **k: decided.append(np.array(q)) or real(m, q, **k))
    assert contains(cube, pts).tolist() == [True, False, True]
    assert len(decided) == 1 and np.array_equal(decided[0], pts[[0, 2]])
    with pytest.raises(AssertionError, match="unseeded"):
        trimesh.ray.ray_util.contains_points(cube.ray, pts)  # what mesh.contains would have done


def test_the_sdf_of_a_mesh_with_grazing_rays_draws_no_random_direction(monkeypatch):
    """pybullet_data's random_urdfs/010 at the default list's scale: one band point of its 64^3 grid has
    disagreeing rays (its SDF sign used to change between two ingests of the same mesh). Now the ingest
    never draws trimesh's unseeded direction, and that cell is inside, as its winding number says."""
    from cedex.objects.prepare import IngestConfig, load_mesh, make_watertight
    from cedex.objects.sdf import compute_sdf

    cfg = IngestConfig()
    src = load_mesh("pybullet_data:random_urdfs/010/010.obj", unit="m", scale=0.015)
    mesh = make_watertight(src.mesh, cfg.shell_thickness, cfg.watertight_resolution, source="010.obj").mesh

    def no_random(*a, **k):
        raise AssertionError("an unseeded random direction was drawn")

    monkeypatch.setattr(trimesh.util, "random_generator", no_random)
    decided = []
    real = containment.winding_number
    monkeypatch.setattr(containment, "winding_number", lambda m, q, **k: decided.append(np.array(q)) or real(m, q, **k))
    sdf = compute_sdf(mesh, cfg.sdf_resolution, cfg.sdf_padding, cfg.sdf_exact_band)
    assert sum(len(q) for q in decided) >= 1  # the grazing point went to the winding number
    cell = np.array([38, 34, 27])
    assert sdf.values[tuple(cell)] < 0 and real(mesh, sdf.origin + sdf.spacing * cell[None])[0] > 0.5
    with pytest.raises(AssertionError, match="unseeded"):
        mesh.contains(sdf.origin + sdf.spacing * cell[None])  # trimesh's own test would have drawn one
