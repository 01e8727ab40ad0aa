"""Atomic writes: a writer killed halfway leaves nothing the next write of its target does not remove."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

from cedex.io.atomic import atomic_dir, atomic_path, remove_stale_temporaries, staging_dir


def _killed_writer(target: Path, directory: bool = False) -> None:
    """A process that starts writing ``target`` and is SIGKILLed before it renames (a power cut)."""
    what = "atomic_dir" if directory else "atomic_path"
    fill = "(tmp / 'part').write_text('half')" if directory else "tmp.write_text('half')"
    code = textwrap.dedent(f"""
        import os, signal
        from cedex.io.atomic import {what}
        with {what}({str(target)!r}) as tmp:
            {fill}
            os.kill(os.getpid(), signal.SIGKILL)
    """)
    p = subprocess.run([sys.executable, "-c", code], check=False)
    assert p.returncode == -signal.SIGKILL


def _entries(folder: Path) -> list[str]:
    return sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*"))


def test_a_killed_writers_leftover_goes_with_the_next_write(tmp_path):
    target = tmp_path / "cube_s.h5"
    _killed_writer(target)
    assert not target.exists()
    left = _entries(tmp_path)
    assert left and all(e.startswith(".tmp-cube_s.h5.d") for e in left)
    with atomic_path(target) as tmp:
        tmp.write_text("whole")
    assert target.read_text() == "whole"
    assert _entries(tmp_path) == ["cube_s.h5"]


def test_a_killed_directory_writer_and_a_replaced_directory_leave_only_the_target(tmp_path):
    target = tmp_path / "dataset"
    with atomic_dir(target) as tmp:
        (tmp / "a").write_text("1")
    _killed_writer(target, directory=True)
    assert (target / "a").read_text() == "1"  # the killed writer did not touch the published folder
    with atomic_dir(target) as tmp:
        (tmp / "b").write_text("2")
    assert _entries(tmp_path) == ["dataset", "dataset/b"]


def test_a_live_writers_temporary_is_left_alone(tmp_path):
    target = tmp_path / "x.h5"
    live = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        stage = staging_dir(target)
        stage.mkdir()
        theirs = stage / f"{live.pid}-abc.h5"
        theirs.write_text("in progress")
        dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                              capture_output=True, text=True, check=True).stdout.strip()
        stale = stage / f"{dead}-def.h5"
        stale.write_text("abandoned")
        assert remove_stale_temporaries(target) == [stale]
        with atomic_path(target) as tmp:
            tmp.write_text("mine")
        assert theirs.read_text() == "in progress" and target.read_text() == "mine"
    finally:
        live.kill()
        live.wait()
    assert remove_stale_temporaries(target) == [theirs]
    assert _entries(tmp_path) == ["x.h5"]


def test_a_failed_write_keeps_the_old_target_and_leaves_nothing(tmp_path):
    target = tmp_path / "s.json"
    target.write_text("old")
    try:
        with atomic_path(target) as tmp:
            tmp.write_text("new, half")
            raise RuntimeError("the writer failed")
    except RuntimeError:
        pass
    assert target.read_text() == "old"
    assert _entries(tmp_path) == ["s.json"]
    assert os.listdir(tmp_path) == ["s.json"]
