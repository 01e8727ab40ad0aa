"""paper.contact.files: maps taken from existing contact / human contact files instead of the CVAE."""

from __future__ import annotations

from dataclasses import replace

import h5py
import numpy as np
import pytest

from cedex.errors import InputError
from cedex.paper.units import copy_contacts
from tests.paper.fake import make_config, units_of


def test_maps_copied_evenly_and_checked(tmp_path):
    from cedex.io.contacts import read_contacts
    from cedex.objects.prepare import IngestConfig, prepare_object

    obj = tmp_path / "cube_s.h5"
    rec = prepare_object("builtin:cube_s", obj, object_id="cube_s", config=IngestConfig(n_points=128, sdf_resolution=16).with_(
        collision=replace(IngestConfig().collision, method="hull")))
    N = rec.points.shape[0]
    src = tmp_path / "maps" / "cube_s.h5"
    src.parent.mkdir()
    M = 5
    with h5py.File(src, "w") as f:  # a human contact file: part as indices into part_names
        f["points"] = rec.points
        f["contact"] = np.tile(np.linspace(0.2, 1, M, dtype=np.float32)[:, None], (1, N))
        f["part"] = np.tile(np.arange(M)[:, None] % 2, (1, N))
        f.attrs["part_names"] = ["thumb_distal", "index_distal"]
    out = tmp_path / "contacts" / "cube_s.h5"
    info = copy_contacts(str(src), str(obj), str(out), k=3)
    assert info["source_maps"] == [0, 2, 4]
    maps = read_contacts(out, n_points=N)
    assert maps.count == 3 and np.allclose(maps.contact[:, 0], [0.2, 0.6, 1.0])
    assert maps.part.shape == (3, N, 16) and np.allclose(maps.part.sum(-1), 1.0)
    with pytest.raises(InputError, match="at least paper.contact.k = 6 maps"):
        copy_contacts(str(src), str(obj), str(tmp_path / "x.h5"), k=6)
    with h5py.File(src, "a") as f:
        f["points"][...] = rec.points + 0.01
    with pytest.raises(InputError, match="points"):
        copy_contacts(str(src), str(obj), str(tmp_path / "x.h5"), k=3)


def test_plan_with_files_needs_no_checkpoint(tmp_path):
    maps = tmp_path / "maps"
    maps.mkdir()
    (maps / "cube_s.h5").write_bytes(b"maps of cube_s")
    cfg = make_config(tmp_path, hands=["allegro"], contact={"files": str(maps), "k": 2, "checkpoint": "/no/such.pt"})
    with pytest.raises(InputError, match="sphere_s"):  # every object needs its file
        units_of(cfg, tmp_path / "out")
    (maps / "sphere_s.h5").write_bytes(b"maps of sphere_s")
    _, units = units_of(cfg, tmp_path / "out")
    c = [u for u in units if u.kind == "contacts"]
    assert [u.args["source"] for u in c] == [str(maps / "cube_s.h5"), str(maps / "sphere_s.h5")]
    assert all(u.key["checkpoint_sha256"] is None and u.key["source_sha256"] for u in c)
