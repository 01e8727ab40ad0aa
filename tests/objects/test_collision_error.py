"""The collision parts lie within 0.3 mm of the object's surface on the convex primitives, and the
two-sided measure sees the errors it is meant to see."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from cedex.objects.collision import CollisionSettings, ConvexParts
from cedex.objects.collision_error import distance_to_union, surface_deviation
from cedex.objects.prepare import build_record
from cedex.pointsets import capped_convex_hull, fitted_convex_hull

TOL = 3e-4


@pytest.mark.parametrize("name", ["sphere_l", "cylinder_l", "ellipsoid_m", "box_l"])
def test_default_primitives_within_tolerance(name):
    """The ingest's parts of the default curved primitives and a box: max two-sided distance <= 0.3 mm."""
    rec = build_record(f"builtin:{name}")
    dev = surface_deviation(rec.collision, rec.watertight_mesh(), n=5000)
    assert dev.max <= TOL, (name, dev.max)
    assert rec.collision.n_parts == 1


def test_the_old_64_vertex_cap_is_seen():
    """A 64-vertex hull of a 4 cm sphere falls 1-3 mm short of it: the measure reports that, on both sides."""
    sphere = trimesh.creation.icosphere(subdivisions=3, radius=0.04)
    capped = ConvexParts.from_meshes([capped_convex_hull(sphere.vertices, 64)], "single_hull")
    dev = surface_deviation(capped, sphere, n=5000)
    assert 1e-3 < dev.surface_to_parts.max() < 4e-3
    assert 1e-3 < dev.parts_to_surface.max() < 4e-3
    fitted = fitted_convex_hull(sphere.vertices, TOL, 64)
    assert 64 < len(fitted.vertices) <= len(sphere.vertices)
    assert surface_deviation(ConvexParts.from_meshes([fitted], "single_hull"), sphere, n=5000).max <= TOL


def test_bridged_concavity_is_seen_and_shared_cuts_are_not():
    """Two boxes that tile an L: the shared cut face is inside the union (0 deviation); the L's hull
    bridges the notch: its diagonal's midpoint (0.03, 0.03) is 1 cm from the notch's faces."""
    a = trimesh.creation.box(bounds=[[0, 0, 0], [0.04, 0.02, 0.02]])
    b = trimesh.creation.box(bounds=[[0, 0.02, 0], [0.02, 0.04, 0.02]])
    L = trimesh.boolean.union([a, b], engine="manifold")
    tiled = ConvexParts.from_meshes([a, b], "split")
    assert surface_deviation(tiled, L, n=4000).max < 1e-9
    hull = ConvexParts.from_meshes([trimesh.convex.convex_hull(L.vertices)], "single_hull")
    assert surface_deviation(hull, L, n=4000).parts_to_surface.max() == pytest.approx(0.01, rel=0.02)


def test_distance_to_union_is_exact_on_a_box():
    box = trimesh.creation.box(extents=(0.02, 0.02, 0.02))
    x = np.array([[0.0, 0.0, 0.0], [0.02, 0.0, 0.0], [0.02, 0.02, 0.0]])
    np.testing.assert_allclose(distance_to_union([box], x), [0.0, 0.01, 0.01 * np.sqrt(2)], atol=1e-12)


def test_tolerance_is_a_setting():
    """A coarser tolerance keeps fewer vertices (never under the 64 of CoACD's cap)."""
    sphere = trimesh.creation.icosphere(subdivisions=3, radius=0.04)
    fine = fitted_convex_hull(sphere.vertices, CollisionSettings().surface_tolerance, 64)
    coarse = fitted_convex_hull(sphere.vertices, 2e-3, 64)
    assert 64 <= len(coarse.vertices) < len(fine.vertices)


def test_plane_split_torus_within_tolerance():
    """method split: a torus's parts lie within 0.3 mm of it (CoACD's bridge its hole by millimetres)."""
    from cedex.objects.collision import convex_decomposition

    torus = trimesh.creation.torus(0.03, 0.01, major_sections=24, minor_sections=12)
    parts = convex_decomposition(torus, CollisionSettings(method="split"))
    assert parts.method == "split" and 8 < parts.n_parts <= CollisionSettings().split_max_parts
    dev = surface_deviation(parts, torus, n=20000)
    assert dev.max <= TOL, dev.max
    assert not any(parts.part(i).contains([[0.0, 0.0, 0.0]])[0] for i in range(parts.n_parts))
