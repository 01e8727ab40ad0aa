"""Finished objects of a failed shard job, kept for its rerun.

Snakemake deletes every output of a failed job, and a shard job (workflow/scripts/shard.py) has
one output per object: one bad object would throw away the others' finished work. The shard
script therefore keeps each object's finished file under a key of everything that made it (the
command, the bytes of every input file, the cedex source) in a cache folder beside the results,
reuses it when the rerun asks for the same key, and empties its entries once the whole shard has
finished. A changed input, setting or source file changes the key, so a stale file is never
reused.
"""

from __future__ import annotations

import functools
import hashlib
import os
import shutil
from pathlib import Path
from typing import Iterable, Sequence

from .digest import file_sha256


@functools.lru_cache(maxsize=1)
def source_digest() -> str:
    """sha256 over the files cedex runs from (its code, schemas and built-in hand specs)."""
    from .resources import hand_specs_dir, schemas_dir

    h = hashlib.sha256()
    for root in (Path(__file__).resolve().parent, hand_specs_dir(), schemas_dir()):
        for p in sorted(root.rglob("*")):
            if p.is_file() and "__pycache__" not in p.parts and p.suffix != ".pyc":
                h.update(f"{root.name}/{p.relative_to(root)}".encode())
                h.update(file_sha256(p).encode())
    return h.hexdigest()


def entry_key(argv: Sequence[str], inputs: Iterable[str | Path]) -> str:
    """The key of one object's output: its command line, its input files' bytes and the source."""
    h = hashlib.sha256()
    h.update("\0".join(argv).encode())
    for p in inputs:
        h.update(b"\0" + str(p).encode() + b"=" + file_sha256(p).encode())
    h.update(source_digest().encode())
    return h.hexdigest()


class ShardCache:
    """Entries ``DIR/KEY.N``: the finished files of one object of a shard job (N-th output)."""

    def __init__(self, folder: str | Path):
        self.folder = Path(folder)

    def path(self, key: str, n: int = 0) -> Path:
        return self.folder / f"{key}.{n}"

    def restore(self, key: str, outs: Sequence[str | Path]) -> bool:
        """Copy the entry's files to ``outs`` (each atomically) when it has them all; whether it had."""
        if not all(self.path(key, n).is_file() for n in range(len(outs))):
            return False
        for n, out in enumerate(outs):
            out = Path(out)
            out.parent.mkdir(parents=True, exist_ok=True)
            tmp = out.with_name(f".{out.name}.restore")
            shutil.copyfile(self.path(key, n), tmp)
            os.replace(tmp, out)
        return True

    def keep(self, key: str, outs: Sequence[str | Path]) -> None:
        """Keep an object's finished outputs (hard links where the file system allows, else copies)."""
        self.folder.mkdir(parents=True, exist_ok=True)
        for n, out in enumerate(outs):
            dst = self.path(key, n)
            tmp = dst.with_name(f".{dst.name}.tmp")
            tmp.unlink(missing_ok=True)
            try:
                os.link(out, tmp)
            except OSError:
                shutil.copyfile(out, tmp)
            os.replace(tmp, dst)

    def forget(self, keys: Iterable[str]) -> None:
        """Drop these entries (the shard finished: its outputs are Snakemake's again)."""
        for k in keys:
            for p in self.folder.glob(f"{k}.*"):
                p.unlink(missing_ok=True)
        try:
            self.folder.rmdir()  # only when empty
        except OSError:
            pass
