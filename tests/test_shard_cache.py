"""A shard job with one bad object still finishes the others, and its rerun restores them instead
of computing them again (workflow/scripts/shard.py --cache, cedex.shard_cache)."""

from __future__ import annotations

import importlib.util
import shutil

import pytest

from cedex.shard_cache import ShardCache, entry_key

from .bad_inputs.cases import truncated
from .bad_inputs.valid import REPO, build


def _shard_main():
    spec = importlib.util.spec_from_file_location("shard", REPO / "workflow" / "scripts" / "shard.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.main


@pytest.fixture(scope="module")
def valid(tmp_path_factory):
    return build(tmp_path_factory.mktemp("valid"))


def test_key_follows_the_inputs_bytes_and_the_command(tmp_path):
    a = tmp_path / "a.h5"
    a.write_bytes(b"one")
    k = entry_key(["filter", str(a)], [a])
    assert entry_key(["filter", str(a)], [a]) == k  # a function of its inputs only
    assert entry_key(["filter", str(a), "--workers", "2"], [a]) != k
    a.write_bytes(b"two")
    assert entry_key(["filter", str(a)], [a]) != k


def test_restore_copies_and_forget_empties(tmp_path):
    out = tmp_path / "out.h5"
    out.write_bytes(b"result")
    report = tmp_path / "out.json"
    report.write_text("{}")
    cache = ShardCache(tmp_path / "cache")
    cache.keep("k", [out, report])
    out.unlink()  # what Snakemake does to the outputs of a failed job
    report.unlink()
    assert not cache.restore("other", [out]) and not out.exists()
    assert not cache.restore("k", [out, report, tmp_path / "third"])  # an entry restores whole or not at all
    assert cache.restore("k", [out, report]) and out.read_bytes() == b"result" and report.read_text() == "{}"
    cache.forget(["k"])
    assert not (tmp_path / "cache").exists()


def test_failed_object_keeps_the_others_for_the_rerun(valid, tmp_path, capsys):
    shard = _shard_main()
    sim = tmp_path / "sim.yaml"
    sim.write_text("sim:\n  close_duration: 0.1\n  force_duration: 0.05\n")
    grasps = [tmp_path / f"g{i}.h5" for i in range(3)]
    for g in grasps:
        shutil.copy2(valid.grasps, g)
    truncated(valid.grasps, grasps[1])
    outs = [tmp_path / "out" / f"f{i}.h5" for i in range(3)]
    cache = tmp_path / "cache"
    argv = ["filter", "--hand", str(valid.hand), "--config", str(sim), "--cache", str(cache),
            "--object", *[str(valid.object)] * 3, "--grasps", *map(str, grasps), "--out", *map(str, outs)]

    assert shard(argv) == 1
    err = capsys.readouterr().err
    assert "1 of 3 objects failed" in err and str(outs[1]) in err
    assert outs[0].is_file() and outs[2].is_file() and not outs[1].exists()  # the third ran after the failure
    first = {i: outs[i].read_bytes() for i in (0, 2)}
    assert len(list(cache.glob("*.0"))) == 2
    for o in outs:
        o.unlink(missing_ok=True)  # Snakemake deletes a failed job's outputs

    shutil.copy2(valid.grasps, grasps[1])  # the user fixes the bad input
    assert shard(argv) == 0
    log = capsys.readouterr().out
    assert log.count("restored from") == 2 and f"{outs[1]}: exit 0" in log
    assert {i: outs[i].read_bytes() for i in (0, 2)} == first
    assert outs[1].read_bytes() == first[0]  # same grasps, same object: same bytes
    assert not cache.exists()  # the shard finished: nothing left behind under results/
