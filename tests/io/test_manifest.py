"""Shard manifests (cedex.io.manifest): what a shard job declares for the per-object files it wrote."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest

from cedex.errors import InputError
from cedex.io.manifest import (expand_manifests, is_manifest, read_manifest, remove_stale_manifests, stale_reason,
                               write_manifest)


def _files(root: Path, n: int = 3) -> list[str]:
    out = []
    for i in range(n):
        p = root / "grasps" / "allegro" / f"obj{i}.h5"
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_bytes(bytes(range(i + 1)) * 7)
        out.append(str(p))
    return out


def _manifest(root: Path, shard: str = "s00000") -> Path:
    return root / "shards" / "grasps" / "allegro" / f"{shard}.json"


def test_lists_the_files_in_order_with_their_sizes_and_hashes(tmp_path):
    files = _files(tmp_path)[::-1]  # not sorted: the order given is kept
    m = _manifest(tmp_path)
    write_manifest(m, files, stage="grasps", shard="s00000")
    assert read_manifest(m) == files
    rows = json.loads(m.read_text())["files"]
    for r, f in zip(rows, files):
        data = Path(f).read_bytes()
        assert r["bytes"] == len(data) and r["sha256"] == hashlib.sha256(data).hexdigest()
    first = m.read_bytes()
    write_manifest(m, files, stage="grasps", shard="s00000")
    assert m.read_bytes() == first  # the same files give the same bytes
    Path(files[0]).write_bytes(b"other bytes")
    write_manifest(m, files, stage="grasps", shard="s00000")
    assert m.read_bytes() != first


def test_a_missing_file_is_not_listed_but_named(tmp_path):
    files = _files(tmp_path)
    Path(files[1]).unlink()
    with pytest.raises(InputError, match="obj1.h5"):
        write_manifest(_manifest(tmp_path), files, stage="grasps", shard="s00000")
    assert not _manifest(tmp_path).exists()


def test_holds_until_a_file_goes_missing_or_changes_size(tmp_path):
    files = _files(tmp_path)
    m = _manifest(tmp_path)
    write_manifest(m, files, stage="grasps", shard="s00000")
    assert stale_reason(m) is None
    Path(files[2]).write_bytes(Path(files[2]).read_bytes()[:-1])  # truncated
    assert "obj2.h5 has" in stale_reason(m)
    write_manifest(m, files, stage="grasps", shard="s00000")
    Path(files[0]).unlink()
    assert stale_reason(m) == f"{files[0]} is missing"
    m.write_text("{not json")
    assert "unreadable" in stale_reason(m)


def test_bad_manifests_name_the_file_and_field(tmp_path):
    m = _manifest(tmp_path)
    m.parent.mkdir(parents=True)
    m.write_text(json.dumps({"format": "something else", "files": []}))
    with pytest.raises(InputError, match=r"s00000\.json: field 'format'"):
        read_manifest(m)
    m.write_text(json.dumps({"format": "cedex-shard-manifest", "version": 1, "files": [{"path": 3}]}))
    with pytest.raises(InputError, match="field 'files'"):
        read_manifest(m)
    with pytest.raises(InputError, match="no such file"):
        read_manifest(tmp_path / "shards" / "grasps" / "allegro" / "s00009.json")


def test_only_stale_manifests_are_removed(tmp_path):
    files = _files(tmp_path, 4)
    good, bad = _manifest(tmp_path, "s00000"), _manifest(tmp_path, "s00001")
    write_manifest(good, files[:2], stage="grasps", shard="s00000")
    write_manifest(bad, files[2:], stage="grasps", shard="s00001")
    Path(files[3]).unlink()
    other = tmp_path / "paper" / "tables.json"  # not a manifest: left alone, even though it does not parse as one
    other.parent.mkdir(parents=True)
    other.write_text("{}")
    temp = tmp_path / "shards" / "grasps" / "allegro" / ".tmp-s00002.json.d" / "123-x.json"  # a writer's temporary
    temp.parent.mkdir(parents=True)
    temp.write_text("")
    removed = remove_stale_manifests([tmp_path / "shards", tmp_path / "paper", tmp_path / "absent"])
    assert [m for m, _ in removed] == [bad] and "obj3.h5 is missing" in removed[0][1]
    assert good.exists() and other.exists() and temp.exists() and not bad.exists()


def test_expand_replaces_manifests_by_their_files(tmp_path):
    files = _files(tmp_path)
    m = _manifest(tmp_path)
    write_manifest(m, files[1:], stage="grasps", shard="s00000")
    assert expand_manifests([files[0], str(m)]) == [files[0], *files[1:]]
    assert is_manifest(m) and is_manifest("results/shards/objects/s00012.json")
    assert not is_manifest("results/paper/tables.json") and not is_manifest("results/shards/objects/s1.h5")
    assert not is_manifest("/data/shards/run/paper/timing/s00000.json")  # 'shards' too far up
