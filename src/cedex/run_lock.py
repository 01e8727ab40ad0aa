"""Stale Snakemake locks: a run killed hard (kill -9, a lost node) leaves ``.snakemake/locks``
behind, and the next run refuses to start until ``snakemake --unlock``.

The workflow records the main Snakemake process's id when a run starts (``onstart``) and forgets
it when the run ends; when the workflow is loaded again and locks exist whose recorded run is no
longer alive, they are stale and removed, so the same command resumes. Locks of a live run, or
locks without a record (a Snakemake run of another kind), are left to Snakemake.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

RUN_FILE = "cedex_run.pid"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def record_run(meta: str | Path = ".snakemake", pid: int | None = None) -> None:
    """Note the running Snakemake's process id (called once the run holds its locks)."""
    meta = Path(meta)
    meta.mkdir(parents=True, exist_ok=True)
    (meta / RUN_FILE).write_text(f"{pid or os.getpid()}\n")


def forget_run(meta: str | Path = ".snakemake") -> None:
    (Path(meta) / RUN_FILE).unlink(missing_ok=True)


def clear_stale_locks(meta: str | Path = ".snakemake") -> bool:
    """Remove ``meta/locks`` when the run that recorded itself is dead; True when removed."""
    meta = Path(meta)
    locks, run = meta / "locks", meta / RUN_FILE
    if not run.is_file() or not locks.is_dir() or not any(locks.iterdir()):
        return False
    try:
        pid = int(run.read_text().split()[0])
    except (ValueError, IndexError):
        return False
    if _alive(pid):
        return False
    shutil.rmtree(locks)
    run.unlink(missing_ok=True)
    return True
