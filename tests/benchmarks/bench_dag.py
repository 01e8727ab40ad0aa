"""Benchmark the DAG build against the number of objects: ``snakemake -n all`` on a synthetic list.

    python tests/benchmarks/bench_dag.py [--sizes 2000 10000] [--shard-size 4] [--out results/bench/dag.json]

Writes an object list of N rows (ids ``obj000000``..., every row the built-in ``cube_s`` mesh,
half train and half test) and a config overlay that points the default run at it (its own
results folder), then times ``snakemake -n all`` in a fresh process per N: wall time, CPU time and
the peak RSS of the Snakemake process (its ``ru_maxrss`` as a child), and the number of jobs
the dry run plans. A DAG whose jobs are per shard grows in jobs with the shards, not the objects.
"""

from __future__ import annotations

import argparse
import os
import re
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from per_process import write_rows  # tests/benchmarks is the script's folder

REPO = Path(__file__).resolve().parents[2]


def write_inputs(folder: Path, n: int, shard_size: int | None = None) -> Path:
    """The object list and the config overlay for ``n`` objects (and ``shard_size``, else the
    default config's); returns the overlay."""
    rows = ["object_id\tpath\tunit\tsplit"]
    rows += [f"obj{i:06d}\tbuiltin:cube_s\tm\t{'train' if i % 2 else 'test'}" for i in range(n)]
    objects = folder / f"objects_{n}.tsv"
    objects.write_text("\n".join(rows) + "\n")
    overlay = folder / f"dag_{n}.yaml"
    overlay.write_text(f"objects: {objects}\nresults: {folder / f'results_{n}'}\n"
                       + (f"shard_size: {shard_size}\n" if shard_size else ""))
    return overlay


def dry_run(overlay: Path) -> dict:
    env = {**os.environ, "XDG_CACHE_HOME": str(REPO / ".cache")}
    t0 = time.perf_counter()
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    proc = subprocess.run(["snakemake", "-n", "all", "--quiet", "rules", "--configfile", str(overlay)], cwd=REPO,
                          capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        sys.stderr.write(proc.stdout[-3000:] + proc.stderr[-3000:])
        raise SystemExit(f"snakemake -n all failed for {overlay} (exit {proc.returncode})")
    total = re.search(r"^total\s+(\d+)", proc.stdout + proc.stderr, re.M)
    return {"wall_s": wall, "cpu_s": (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime),
            "peak_rss_mb": after.ru_maxrss / 1024, "jobs": int(total[1]) if total else None}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", type=int, nargs="+", default=[2000, 10000])
    ap.add_argument("--shard-size", type=int, help="objects per shard (default: the default config's)")
    ap.add_argument("--out", type=Path, default=REPO / "results" / "bench" / "dag.json")
    a = ap.parse_args(argv)
    rows = []
    with tempfile.TemporaryDirectory(prefix="cedex-bench-dag-") as tmp:
        for n in a.sizes:
            row = {"objects": n, "shard_size": a.shard_size or "default", **dry_run(write_inputs(Path(tmp), n, a.shard_size))}
            rows.append(row)
            print(f"{n:>7} objects, shard_size {row['shard_size']}: {row['wall_s']:.1f} s wall, {row['cpu_s']:.1f} CPU s, peak RSS "
                  f"{row['peak_rss_mb']:.0f} MB (the largest child so far), {row['jobs']} jobs", flush=True)
    write_rows(rows, a.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
