"""The human contact file format: round trip, deterministic bytes, every check's message."""

from __future__ import annotations

import dataclasses
import hashlib

import h5py
import numpy as np
import pytest

from cedex.contact.synthetic import primitive_surface, synthetic_human_contacts
from cedex.errors import InputError
from cedex.human_parts import HUMAN_PARTS
from cedex.io.human_contacts import HumanContacts, read_human_contacts, write_human_contacts

N = 128


@pytest.fixture(scope="module")
def maps() -> HumanContacts:
    pts, nrm = primitive_surface("sphere", {"radius": 0.03}, N, 0)
    return synthetic_human_contacts("ball", pts, nrm, 4, seed=0, split="train", points_per_part=80)


def _write(path, hc):
    write_human_contacts(path, hc)
    return path


def _edit(path, name, value=None, attr=False, delete=False):
    with h5py.File(path, "a") as f:
        if attr:
            if delete:
                del f.attrs[name]
            else:
                f.attrs[name] = value
        else:
            del f[name]
            if not delete:
                f[name] = value


def test_round_trip_and_bytes(tmp_path, maps):
    a = _write(tmp_path / "a.h5", maps)
    b = _write(tmp_path / "b.h5", maps)
    assert hashlib.sha256(a.read_bytes()).digest() == hashlib.sha256(b.read_bytes()).digest()
    hc = read_human_contacts(a, n_points=N)
    assert hc.object_id == "ball" and hc.split == "train" and hc.n_maps == 4 and hc.n_points == N
    np.testing.assert_array_equal(hc.contact, maps.contact)
    np.testing.assert_array_equal(hc.part, maps.part)
    assert hc.grasp_type == maps.grasp_type
    assert hc.contact_definition.startswith("contactopt_capsule")
    assert hc.part_one_hot().shape == (4, N, 16)


def test_part_names_in_another_order(tmp_path, maps):
    """A file may list only the parts it uses, in any order; reading maps them to HUMAN_PARTS."""
    names = ["index_distal", "thumb_distal", "palm"]
    part = np.zeros((4, N), dtype=np.int16)
    part[:, : N // 2] = 1  # thumb_distal
    part[:, N // 2:] = 2  # palm
    p = _write(tmp_path / "x.h5", dataclasses.replace(maps, part=part, part_names=tuple(names)))
    hc = read_human_contacts(p)
    assert set(np.unique(hc.part)) == {HUMAN_PARTS.index("thumb_distal"), HUMAN_PARTS.index("palm")}


@pytest.mark.parametrize("field, value, message", [
    ("contact", np.zeros((4, N + 1), np.float32), r"field 'contact': expected shape \(M, N\) with N = 128"),
    ("contact", np.zeros((N,), np.float32), r"field 'contact': expected shape \(M, N\)"),
    ("contact", np.full((4, N), 1.5, np.float32), r"field 'contact': expected finite values in \[0, 1\]"),
    ("part", np.zeros((4, N - 1), np.int8), r"field 'part': expected shape \(M, N\) = \(4, 128\)"),
    ("part", np.full((4, N), 16, np.int8), r"field 'part': expected indices in \[0, 16\)"),
    ("part", np.zeros((4, N), np.float32), r"field 'part': expected integer indices"),
    ("points", np.zeros((N, 2), np.float32), r"field 'points': expected shape \(N, 3\)"),
    ("normals", np.zeros((N - 1, 3), np.float32), r"field 'normals': expected shape \(128, 3\)"),
    ("normals", np.zeros((N, 3), np.float32), r"field 'normals': expected unit vectors"),
])
def test_wrong_shapes_and_values(tmp_path, maps, field, value, message):
    p = _write(tmp_path / "bad.h5", maps)
    _edit(p, field, value)
    with pytest.raises(InputError, match=message) as e:
        read_human_contacts(p)
    assert str(p) in str(e.value)


def test_unknown_part_names(tmp_path, maps):
    p = _write(tmp_path / "bad.h5", maps)
    names = list(HUMAN_PARTS)
    names[3] = "thumb_tip"
    _edit(p, "part_names", np.array(names, dtype=h5py.string_dtype()), attr=True)
    with pytest.raises(InputError, match=r"bad.h5: field 'part_names': expected names among the 16 human parts .*got unknown thumb_tip"):
        read_human_contacts(p)
    with pytest.raises(InputError, match="part_names.*unknown thumb_tip"):
        write_human_contacts(tmp_path / "w.h5", dataclasses.replace(maps, part_names=tuple(names)))
    _edit(p, "part_names", np.array(["palm", "palm"], dtype=h5py.string_dtype()), attr=True)
    with pytest.raises(InputError, match="part_names': expected distinct names"):
        read_human_contacts(p)


def test_missing_fields(tmp_path, maps):
    p = _write(tmp_path / "bad.h5", maps)
    _edit(p, "normals", delete=True)
    with pytest.raises(InputError, match=r"bad.h5: field 'normals': expected a dataset of shape \(128, 3\): unit outward normals, got missing"):
        read_human_contacts(p)
    p = _write(tmp_path / "bad2.h5", maps)
    _edit(p, "licence", attr=True, delete=True)
    with pytest.raises(InputError, match="field 'licence': expected a string attribute, got missing"):
        read_human_contacts(p)
    with pytest.raises(InputError, match=r"field 'points': expected N = 2048 points, got 128"):
        read_human_contacts(_write(tmp_path / "ok.h5", maps), n_points=2048)
    with pytest.raises(InputError, match="no such file"):
        read_human_contacts(tmp_path / "absent.h5")


def test_sampled_contact_file_is_recognised(tmp_path):
    from cedex.io.contacts import ContactMaps, write_contacts

    p = write_contacts(tmp_path / "sampled.h5", ContactMaps(np.zeros((2, N), np.float32), np.zeros((2, N, 16), np.float32)))
    with pytest.raises(InputError, match="field 'format': expected the attribute 'cedex.human_contacts', got missing .*sampled contact file"):
        read_human_contacts(p)


def test_converter_from_posed_hand_vertices(tmp_path):
    """convert_hand_grasps: an object file + posed hand vertices in the source mesh frame."""
    from cedex.contact.convert import convert_hand_grasps
    from cedex.objects.prepare import IngestConfig, prepare_object

    obj = tmp_path / "cube_m.h5"
    rec = prepare_object("builtin:cube_m", obj, object_id="cube_m", config=IngestConfig(n_points=256, sdf_resolution=32))
    # a "hand" of two fingertip blobs touching opposite faces (+x, -x) of the 6 cm cube
    rng = np.random.default_rng(0)
    blob = rng.normal(size=(200, 3))
    blob = 0.008 * blob / np.linalg.norm(blob, axis=1, keepdims=True)
    tips = np.concatenate([blob + [0.038, 0, 0], blob + [-0.038, 0, 0]]) + rec.center  # source frame
    labels = ["thumb_distal"] * 200 + ["index_distal"] * 200
    out = convert_hand_grasps(obj, tips[None], labels, tmp_path / "hc" / "cube_m.h5", source="unit test", licence="MIT", split="test")
    hc = read_human_contacts(out, n_points=256)
    assert hc.object_id == "cube_m" and hc.split == "test" and hc.source == "unit test"
    on = hc.contact[0] > 0.5
    assert on.any()
    x = hc.points[on, 0]
    parts = hc.part[0][on]
    assert np.all(parts[x > 0] == HUMAN_PARTS.index("thumb_distal"))
    assert np.all(parts[x < 0] == HUMAN_PARTS.index("index_distal"))


def test_synthetic_command_writes_readable_files(tmp_path):
    from cedex.cli import main

    assert main(["contact", "synthetic", "--out", str(tmp_path), "--maps", "2", "--n-points", "128",
                 "--random-objects", "3"]) == 0
    files = sorted(tmp_path.glob("*.h5"))
    assert len(files) == 3
    hcs = [read_human_contacts(f, n_points=128) for f in files]
    assert [h.split for h in hcs].count("test") == 1
    assert all(h.contact.max() == pytest.approx(1.0) for h in hcs)  # every grasp touches
