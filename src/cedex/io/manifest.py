"""Shard manifests: the one file a shard job declares to the workflow for the per-object files it wrote.

A shard job writes one file per object (``objects/{object}.h5``, ``grasps/{hand}/{object}.h5``, ...);
naming each of them to Snakemake costs it per file when it builds the DAG, which at 10^5 objects
is most of the build. The job's declared output is therefore this manifest,
``shards/{stage}/[{hand}/]{shard}.json``, written last and atomically: the per-object files it lists
(path, size, sha256) all exist with those bytes. Consumers read the files it lists; a manifest
whose files went missing or changed size no longer holds and is removed
(:func:`remove_stale_manifests`), so the workflow reruns its job.

    {"format": "cedex-shard-manifest", "version": 1, "stage": "grasps", "shard": "s00000",
     "files": [{"path": "results/grasps/allegro/cube_m.h5", "bytes": 123, "sha256": "..."}, ...]}
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Iterable, Sequence

from ..digest import file_sha256
from ..errors import InputError
from .atomic import write_text_atomic

_SHARD_NAME = re.compile(r"s\d{5,}\.json")
FORMAT = "cedex-shard-manifest"
VERSION = 1


def write_manifest(path: str | Path, files: Sequence[str | Path], *, stage: str, shard: str) -> None:
    """Write the manifest of ``files`` (in the given order; each must exist) to ``path``, atomically."""
    rows = []
    for f in files:
        p = Path(f)
        if not p.is_file():
            raise InputError(p, None, f"a file written by the {stage} shard {shard}", "no such file")
        rows.append({"path": str(f), "bytes": p.stat().st_size, "sha256": file_sha256(p)})
    doc = {"format": FORMAT, "version": VERSION, "stage": stage, "shard": shard, "files": rows}
    write_text_atomic(path, json.dumps(doc, indent=1, sort_keys=True) + "\n")


def _load(path: Path) -> dict:
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(path, None, "a shard manifest (JSON)", "no such file") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise InputError(path, None, "a shard manifest (JSON)", f"unreadable ({e})") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise InputError(path, "format", f"'{FORMAT}'", doc.get("format") if isinstance(doc, dict) else type(doc).__name__)
    if doc.get("version") != VERSION:
        raise InputError(path, "version", str(VERSION), doc.get("version"))
    files = doc.get("files")
    if not isinstance(files, list) or not all(isinstance(r, dict) and isinstance(r.get("path"), str)
                                              and isinstance(r.get("bytes"), int) for r in files):
        raise InputError(path, "files", "a list of {path, bytes, sha256}", type(files).__name__)
    return doc


def read_manifest(path: str | Path) -> list[str]:
    """The files a manifest lists, in its order."""
    return [r["path"] for r in _load(Path(path))["files"]]


def is_manifest(path: str | Path) -> bool:
    """Whether ``path`` names a shard manifest: ``.../shards/{stage}/[{hand}/]sNNNNN.json``."""
    p = Path(path)
    return bool(_SHARD_NAME.fullmatch(p.name)) and "shards" in p.parts[-4:-2]


def expand_manifests(paths: Iterable[str | Path]) -> list[str]:
    """``paths`` with every shard manifest replaced by the files it lists (other paths kept as given)."""
    out: list[str] = []
    for p in paths:
        out.extend(read_manifest(p) if is_manifest(p) else [str(p)])
    return out


def stale_reason(path: str | Path) -> str | None:
    """Why a manifest no longer holds (a listed file is missing or has another size; the manifest
    itself unreadable), or None while it holds. Only sizes are compared: no file is read."""
    try:
        doc = _load(Path(path))
    except InputError as e:
        return str(e)
    for r in doc["files"]:
        try:
            size = Path(r["path"]).stat().st_size
        except OSError:
            return f"{r['path']} is missing"
        if size != r["bytes"]:
            return f"{r['path']} has {size} bytes, the manifest says {r['bytes']}"
    return None


def remove_stale_manifests(roots: Iterable[str | Path]) -> list[tuple[Path, str]]:
    """Remove every manifest under ``roots`` (``**/*.json``) that no longer holds, so that the
    workflow reruns the job that wrote it; returns (manifest, reason) of those removed."""
    removed = []
    for root in roots:
        root = Path(root)
        if not root.is_dir():
            continue
        for m in sorted(root.rglob("*.json")):
            if not is_manifest(m) or any(part.startswith(".tmp-") for part in m.relative_to(root).parts):
                continue  # another JSON file (the tables, timings), or a writer's temporary (cedex.io.atomic)
            reason = stale_reason(m)
            if reason is not None:
                m.unlink(missing_ok=True)
                removed.append((m, reason))
    return removed
