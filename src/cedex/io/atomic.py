"""Atomic outputs: write to a temporary name beside the target, then rename.

A job killed halfway leaves at most a ``.tmp-NAME.d`` folder that no later run trusts; the next
write of the same target removes it. Temporaries are named after their writer's pid, and only
those of writers that are no longer alive are removed, so a concurrent writer's is left alone.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from pathlib import Path
from typing import Iterator


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's live process
        return True
    return True


def staging_dir(target: str | Path) -> Path:
    """``.tmp-NAME.d`` beside ``target``: where its writers stage their temporaries, one per writer
    named after its pid, so a later write looks at this small folder only (not at a folder of
    100 000 siblings) to find the leftovers of writers that died."""
    target = Path(target)
    return target.parent / f".tmp-{target.name}.d"


def remove_stale_temporaries(target: str | Path) -> list[Path]:
    """Remove what writers of ``target`` that are no longer alive (jobs killed halfway) left in its
    staging folder, and the folder itself when nothing else is in it. Returns the removed paths."""
    stage = staging_dir(target)
    removed: list[Path] = []
    if not stage.is_dir():
        return removed
    for p in sorted(stage.iterdir()):
        pid = p.name.split("-", 1)[0]
        if pid.isdigit() and (int(pid) == os.getpid() or _pid_alive(int(pid))):
            continue
        if p.is_dir() and not p.is_symlink():
            shutil.rmtree(p, ignore_errors=True)
        else:
            p.unlink(missing_ok=True)
        removed.append(p)
    _remove_if_empty(stage)
    return removed


def _remove_if_empty(stage: Path) -> None:
    try:
        stage.rmdir()
    except OSError:  # a live writer's temporary is in it, or it is gone already
        pass


def _staged(target: Path, make) -> Path:
    """A new temporary for ``target`` made by ``make(prefix, dir)`` in its staging folder (retried
    where a concurrent writer removed the emptied folder in between)."""
    remove_stale_temporaries(target)
    stage = staging_dir(target)
    for attempt in range(3):
        stage.mkdir(parents=True, exist_ok=True)
        try:
            return Path(make(f"{os.getpid()}-", str(stage)))
        except FileNotFoundError:
            if attempt == 2:
                raise
    raise AssertionError("unreachable")


def _publish_mode(path: Path, directory: bool) -> None:
    """mkstemp/mkdtemp create private files (0600/0700); give the result the usual mode."""
    os.chmod(path, (0o777 if directory else 0o666) & ~_umask())


@contextlib.contextmanager
def atomic_path(target: str | Path, suffix: str | None = None) -> Iterator[Path]:
    """Yield a temporary file path; on success it replaces ``target`` atomically."""
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)

    def make(prefix: str, folder: str) -> str:
        fd, tmp = tempfile.mkstemp(prefix=prefix, suffix=suffix or target.suffix, dir=folder)
        os.close(fd)
        return tmp

    tmp_path = _staged(target, make)
    try:
        yield tmp_path
        if tmp_path.exists():
            _publish_mode(tmp_path, directory=False)
        os.replace(tmp_path, target)
    finally:
        if tmp_path.exists():
            tmp_path.unlink()
        _remove_if_empty(tmp_path.parent)


@contextlib.contextmanager
def atomic_dir(target: str | Path) -> Iterator[Path]:
    """Yield a temporary directory; on success it replaces directory ``target``."""
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = _staged(target, lambda prefix, folder: tempfile.mkdtemp(prefix=prefix, dir=folder))
    try:
        yield tmp
        _publish_mode(tmp, directory=True)
        if target.exists():
            old = staging_dir(target) / f"{os.getpid()}-old"
            os.replace(target, old)
            os.replace(tmp, target)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(tmp, target)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
        _remove_if_empty(tmp.parent)


def write_text_atomic(target: str | Path, text: str) -> None:
    with atomic_path(target) as tmp:
        tmp.write_text(text)
