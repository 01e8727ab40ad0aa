"""Stale locks of a killed run are cleared (cedex.run_lock); a live run's and unrecorded locks are kept."""

from __future__ import annotations

import os
import subprocess

from cedex.run_lock import clear_stale_locks, forget_run, record_run


def _locked(meta):
    (meta / "locks").mkdir(parents=True)
    (meta / "locks" / "0.input.lock").write_text("results/objects/a.h5\n")


def _dead_pid() -> int:
    p = subprocess.Popen(["true"])
    p.wait()
    return p.pid


def test_lock_of_a_dead_run_is_cleared(tmp_path):
    meta = tmp_path / ".snakemake"
    _locked(meta)
    record_run(meta, _dead_pid())
    assert clear_stale_locks(meta)
    assert not (meta / "locks").exists() and not (meta / "cedex_run.pid").exists()


def test_lock_of_a_live_run_is_kept(tmp_path):
    meta = tmp_path / ".snakemake"
    _locked(meta)
    record_run(meta, os.getpid())
    assert not clear_stale_locks(meta)
    assert (meta / "locks" / "0.input.lock").is_file()


def test_lock_without_a_record_is_left_to_snakemake(tmp_path):
    meta = tmp_path / ".snakemake"
    _locked(meta)
    record_run(meta, _dead_pid())
    forget_run(meta)
    assert not clear_stale_locks(meta)
    assert (meta / "locks" / "0.input.lock").is_file()
