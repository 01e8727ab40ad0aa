import numpy as np
import pytest
import trimesh

from cedex.objects.collision import (
    CollisionSettings,
    convex_decomposition,
    load_into_pybullet,
    object_pose,
    voxel_decomposition,
)
from cedex.objects.prepare import IngestConfig, build_record


def test_convex_mesh_keeps_its_single_hull():
    parts = convex_decomposition(trimesh.creation.box(extents=(0.05, 0.05, 0.05)))
    assert parts.method == "single_hull" and parts.n_parts == 1


def test_coacd_decomposes_a_torus():
    torus = trimesh.creation.torus(0.04, 0.012, major_sections=32, minor_sections=16)
    parts = convex_decomposition(torus, CollisionSettings(), seed=1)
    assert parts.method == "coacd" and parts.n_parts >= 3
    vol = sum(parts.part(i).volume for i in range(parts.n_parts))
    assert vol == pytest.approx(torus.volume, rel=0.5)
    # the hole stays free: a single hull would cover the centre
    assert not any(parts.part(i).contains([[0.0, 0.0, 0.0]])[0] for i in range(parts.n_parts))
    again = convex_decomposition(torus, CollisionSettings(), seed=1)
    assert np.array_equal(parts.vertices, again.vertices)


def test_coacd_timeout_falls_back_to_voxels():
    torus = trimesh.creation.torus(0.04, 0.012)
    parts = convex_decomposition(torus, CollisionSettings(timeout=0.01))
    assert parts.method == "voxel" and parts.n_parts >= 3


def test_voxel_decomposition_follows_the_shape():
    torus = trimesh.creation.torus(0.04, 0.012)
    parts = voxel_decomposition(torus, max_parts=16, concavity=0.1)
    assert 4 <= len(parts) <= 16
    vol = sum(p.volume for p in parts)
    assert torus.volume * 0.9 < vol < torus.volume * 1.5
    assert not any(p.contains([[0.0, 0.0, 0.0]])[0] for p in parts)


def _hollow_box():
    """A closed box with 3 mm walls (a camera body or a closed can, as grid_shell substitutes are)."""
    return trimesh.creation.box(extents=(0.08, 0.04, 0.05)).difference(trimesh.creation.box(extents=(0.074, 0.034, 0.044)))


def test_voxel_fit_parts_stay_within_their_tolerance_of_a_thin_walled_object():
    from cedex.objects.collision_error import surface_deviation
    from cedex.objects.sdf import compute_sdf

    box = _hollow_box()
    sdf = compute_sdf(box, 64)  # the ingest's grid (1.6 mm: the wall two voxels thick); voxel_fit makes its own
    fit = convex_decomposition(box, CollisionSettings(method="voxel_fit"), sdf=sdf, thin=True)
    old = convex_decomposition(box, CollisionSettings(method="voxel"), sdf=sdf, thin=True)
    assert fit.method == "voxel_fit" and old.method == "voxel"
    dev_fit, dev_old = surface_deviation(fit, box, n=4000), surface_deviation(old, box, n=4000)
    # the volume-excess rule's parts are slabs through the wall that bridge the hollow and reach out of it
    assert np.quantile(dev_old.parts_to_surface, 0.99) > 0.005
    # split by how far the hulls reach out (1 mm, measured on the grid), they stay within about that, exactly
    # measured; and they cover the surface as well (nowhere more than the grid's resolution short of it)
    assert np.quantile(dev_fit.parts_to_surface, 0.99) < 0.0015
    assert dev_fit.parts_to_surface.max() < 0.0025
    assert np.quantile(dev_fit.surface_to_parts, 0.99) < 0.001
    again = convex_decomposition(box, CollisionSettings(method="voxel_fit"), sdf=sdf, thin=True)
    assert np.array_equal(fit.vertices, again.vertices)


def test_voxel_fit_keeps_the_gap_between_two_prongs_free():
    """A U: a cut across both prongs leaves one piece of two disconnected prongs, which voxel_fit parts."""
    base = trimesh.creation.box(extents=(0.06, 0.02, 0.01))
    prongs = [trimesh.creation.box(extents=(0.01, 0.02, 0.05), transform=trimesh.transformations.translation_matrix([x, 0, 0.03]))
              for x in (-0.025, 0.025)]
    u = trimesh.boolean.union([base, *prongs])
    parts = convex_decomposition(u, CollisionSettings(method="voxel_fit"))
    gap = [[0.0, 0.0, z] for z in (0.015, 0.03, 0.045)]  # between the prongs, above the base
    assert not any(parts.part(i).contains(gap).any() for i in range(parts.n_parts))
    vol = sum(parts.part(i).volume for i in range(parts.n_parts))
    assert u.volume * 0.8 < vol < u.volume * 1.2


@pytest.fixture(scope="module")
def torus_record():
    return build_record("builtin:torus_m", config=IngestConfig(collision=CollisionSettings(method="voxel")))


def test_pybullet_loads_a_dynamic_body_that_falls(torus_record):
    import pybullet as p

    rec = torus_record
    cid = p.connect(p.DIRECT)
    try:
        p.setGravity(0, 0, -9.81, physicsClientId=cid)
        body = load_into_pybullet(rec, cid, position=(0, 0, 1.0))
        pos, orn = object_pose(body, cid)  # basePosition placed the object frame
        np.testing.assert_allclose(pos, [0, 0, 1.0], atol=1e-9)
        np.testing.assert_allclose(np.abs(orn), [0, 0, 0, 1], atol=1e-9)
        info = p.getDynamicsInfo(body, -1, physicsClientId=cid)
        assert info[0] == pytest.approx(rec.mass, rel=1e-6)
        np.testing.assert_allclose(sorted(info[2]), sorted(np.linalg.eigvalsh(rec.inertia)), rtol=1e-5)
        np.testing.assert_allclose(info[3], rec.com, atol=1e-6)  # inertial frame at the COM
        assert p.getNumJoints(body, physicsClientId=cid) == 0
        z0 = p.getBasePositionAndOrientation(body, physicsClientId=cid)[0][2]
        for _ in range(120):
            p.stepSimulation(physicsClientId=cid)
        z1 = p.getBasePositionAndOrientation(body, physicsClientId=cid)[0][2]
        assert z1 < z0 - 0.5 * 0.5 * 9.81 * 0.5**2  # fell about g t^2 / 2 in 0.5 s
        # its collision shape is a compound of the convex parts
        aabb_lo, aabb_hi = p.getAABB(body, physicsClientId=cid)
        np.testing.assert_allclose(np.subtract(aabb_hi, aabb_lo), rec.bbox_extent, atol=0.01)
    finally:
        p.disconnect(cid)


@pytest.mark.parametrize("spec", ["builtin:cube_m", "builtin:torus_m"])
def test_pybullet_distances_to_the_object_are_its_parts_own(spec):
    """A 5 mm sphere (Bullet's sphere is exact) at known gaps outside a part's face reads that gap:
    without ``collisionMargin: 0`` Bullet pads each convex hull by 1 mm and reads 1 mm less."""
    import pybullet as p

    rec = build_record(spec)
    parts = [trimesh.convex.convex_hull(rec.collision.part(i).vertices) for i in range(rec.collision.n_parts)]
    cid = p.connect(p.DIRECT)
    try:
        body = load_into_pybullet(rec, cid)
        probe = p.createMultiBody(0, p.createCollisionShape(p.GEOM_SPHERE, radius=0.005, physicsClientId=cid),
                                  basePosition=[0, 0, 1], physicsClientId=cid)
        rng = np.random.default_rng(0)
        for hull in parts:
            for f in rng.choice(len(hull.faces), 6, replace=False):
                for gap in (0.0005, 0.001, 0.003):
                    x = hull.triangles_center[f] + hull.face_normals[f] * (0.005 + gap)
                    true = min(-trimesh.proximity.signed_distance(h, [x])[0] for h in parts) - 0.005
                    p.resetBasePositionAndOrientation(probe, x.tolist(), [0, 0, 0, 1], physicsClientId=cid)
                    read = min(c[8] for c in p.getClosestPoints(probe, body, 0.05, physicsClientId=cid))
                    assert read == pytest.approx(true, abs=1e-4), (spec, gap)
    finally:
        p.disconnect(cid)
