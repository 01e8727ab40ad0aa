"""The contact prior's object list and the parametric primitives it uses."""

from __future__ import annotations

import numpy as np
import pytest

from cedex.errors import MeshError
from cedex.objects.defaults import builtin_mesh, default_objects, default_split, parse_primitive
from cedex.objects.object_list import check_object_list, read_object_list
from cedex.objects.prior_list import prior_list_rows, write_prior_list


@pytest.mark.parametrize("name,extents,volume", [
    ("box(0.05,0.08,0.03)", (0.05, 0.08, 0.03), 0.05 * 0.08 * 0.03),
    ("cylinder(0.02,0.1)", (0.04, 0.04, 0.1), np.pi * 0.02**2 * 0.1),
    ("capsule(0.01,0.05)", (0.02, 0.02, 0.07), np.pi * 0.01**2 * 0.05 + 4 / 3 * np.pi * 0.01**3),
    ("torus(0.04,0.01)", (0.1, 0.1, 0.02), 2 * np.pi**2 * 0.04 * 0.01**2),
    ("cone(0.02,0.05)", (0.04, 0.04, 0.05), np.pi * 0.02**2 * 0.05 / 3),
    ("ellipsoid(0.02,0.03,0.04)", (0.04, 0.06, 0.08), 4 / 3 * np.pi * 0.02 * 0.03 * 0.04),
])
def test_parametric_primitives_have_their_size_and_volume(name, extents, volume):
    m = builtin_mesh(name)
    assert m.is_watertight
    np.testing.assert_allclose(m.extents, extents, rtol=0.01)
    np.testing.assert_allclose(m.bounds.mean(axis=0), 0.0, atol=1e-9)  # centred
    assert m.volume == pytest.approx(volume, rel=0.03)  # tessellation: within 3 %


def test_named_primitives_are_unchanged_and_bad_forms_are_refused():
    assert parse_primitive("cube_m") == ("box", {"extents": (0.06, 0.06, 0.06)})
    for bad in ("box(0.05,0.08)", "box(0.05,0.08,-1)", "blob(0.1)", "torus(0.01,0.02)", "box(a,b,c)", "box0.05"):
        assert parse_primitive(bad) is None
        with pytest.raises(MeshError, match="KIND"):
            builtin_mesh(bad)


def test_object_list_names_the_bad_primitive_row(tmp_path):
    p = tmp_path / "o.tsv"
    p.write_text("object_id\tpath\tunit\tsplit\nok\tbuiltin:box(0.05,0.08,0.03)\tm\ttrain\nbad\tbuiltin:box(1)\tm\ttrain\n")
    errors = check_object_list(p)
    assert len(errors) == 1 and "row 3" in str(errors[0]) and "builtin:box(1)" in str(errors[0])


def test_prior_list_is_seeded_large_and_holds_no_default_test_object(tmp_path):
    rows = prior_list_rows(n_random_urdfs=40, n_primitives=30, seed=3)
    assert rows == prior_list_rows(n_random_urdfs=40, n_primitives=30, seed=3)
    assert rows != prior_list_rows(n_random_urdfs=40, n_primitives=30, seed=4)
    defaults = default_objects()
    split = default_split([o.object_id for o in defaults])
    n_train = sum(s == "train" for s in split.values())
    assert len(rows) == n_train + 40 + 30
    path = write_prior_list(tmp_path / "prior.tsv", n_random_urdfs=40, n_primitives=30, seed=3)
    entries = read_object_list(path)
    assert len({e.object_id for e in entries}) == len(entries) and all(e.split == "train" for e in entries)
    test_paths = {o.path for o in defaults if split[o.object_id] == "test"}
    assert not test_paths & {e.path for e in entries}
    for e in entries:
        if e.object_id.startswith("prim_"):
            ext = np.sort(builtin_mesh(e.path[len("builtin:"):]).extents)
            across = 0.12 if "cone" in e.object_id else 0.09  # a cone narrows toward its apex
            assert 0.01 <= ext[0] <= across + 1e-9 and ext[-1] <= 0.25 + 1e-9  # graspable across, 2-25 cm long


def test_a_procedural_mesh_that_does_not_load_is_replaced_by_the_next_one():
    """pybullet_data's random_urdfs/168 has NaN vertices (the ingest refuses it); the seed-0 list
    would draw it and takes 169 instead, keeping its size."""
    from cedex.objects.prior_list import _loads_finite

    assert not _loads_finite(168) and _loads_finite(169)
    rows = prior_list_rows(n_random_urdfs=180, n_primitives=0, seed=0, include_default_train=False)
    ids = [r.split("\t")[0] for r in rows]
    assert len(ids) == len(set(ids)) == 180
    assert "pb_random_168" not in ids and "pb_random_169" in ids
