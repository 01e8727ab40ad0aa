"""Benchmark the package step's memory against the number of filtered files.

    python tests/benchmarks/bench_package.py [--sizes 1000 10000] [--out results/bench/package.json]

Builds the dataset tests' small results tree once (tests/dataset/fake_results.py: real object
ingest, real writers, synthetic grasps), replicates its two objects into N objects (object
files copied with their own ``object_id``; contact, grasps and filtered files hard-linked),
then runs ``cedex dataset build`` (export, statistics, card) on each N in its own process and
reports wall time, CPU time and peak RSS (VmHWM). A streaming package step keeps peak memory
flat in N; the card's statistics are accumulated file by file.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from per_process import write_rows  # tests/benchmarks is the script's folder

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tests" / "dataset"))


def replicate(tree: Path, out: Path, n: int, hand: str = "gripper2") -> Path:
    """``out/results`` and ``out/objects.tsv`` with ``n`` objects copied from the tree's two."""
    import h5py

    from fake_results import OBJECTS

    res, dst = tree / "results", out / "results"
    lines = ["object_id\tpath\tunit\tsplit"]
    sources = list(OBJECTS.items())
    for kind in ("objects", "contacts", f"grasps/{hand}", f"filtered/{hand}"):
        (dst / kind).mkdir(parents=True, exist_ok=True)
    for i in range(n):
        src_id, split = sources[i % len(sources)]
        oid = f"obj{i:06d}"
        lines.append(f"{oid}\tbuiltin:{src_id}\tm\t{split}")
        obj = dst / "objects" / f"{oid}.h5"
        shutil.copy(res / "objects" / f"{src_id}.h5", obj)
        with h5py.File(obj, "r+") as f:
            f.attrs["object_id"] = oid
        for kind in ("contacts", f"grasps/{hand}", f"filtered/{hand}"):
            os.link(res / kind / f"{src_id}.h5", dst / kind / f"{oid}.h5")
    (out / "objects.tsv").write_text("\n".join(lines) + "\n")
    return out


def one(root: Path, hand: str) -> dict:
    """Build the dataset of ``root`` in this process; the measurements as a dict."""
    from fake_results import run_cli

    t0, c0 = time.perf_counter(), time.process_time()
    rc = run_cli(["dataset", "build", "--results", str(root / "results"), "--object-list", str(root / "objects.tsv"),
                  "--hands", hand, "--no-progress"])
    if rc != 0:
        raise SystemExit(f"cedex dataset build failed (exit {rc})")
    hwm = next((int(line.split()[1]) for line in Path("/proc/self/status").read_text().splitlines()
                if line.startswith("VmHWM:")), resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
    files = sorted((root / "results" / "dataset").rglob("*.parquet"))
    return {"wall_s": time.perf_counter() - t0, "cpu_s": time.process_time() - c0, "peak_rss_mb": hwm / 1024,
            "parquet_files": len(files), "parquet_mb": sum(p.stat().st_size for p in files) / 2**20}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", type=int, nargs="+", default=[1000, 10000])
    ap.add_argument("--hand", default="gripper2")
    ap.add_argument("--out", type=Path, default=REPO / "results" / "bench" / "package.json")
    ap.add_argument("--one", type=Path, help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.one:
        print(json.dumps(one(a.one, a.hand)))
        return 0
    from fake_results import build

    rows = []
    with tempfile.TemporaryDirectory(prefix="cedex-bench-package-") as tmp:
        (Path(tmp) / "tree").mkdir()
        tree = build(Path(tmp) / "tree")
        for n in a.sizes:
            root = replicate(tree, Path(tmp) / f"n{n}", n, a.hand)
            env = {**os.environ, "OMP_NUM_THREADS": "1"}
            proc = subprocess.run([sys.executable, __file__, "--one", str(root), "--hand", a.hand],
                                  capture_output=True, text=True, env=env)
            if proc.returncode != 0:
                sys.stderr.write(proc.stderr)
                return proc.returncode
            row = {"filtered_files": n, **json.loads(proc.stdout.strip().splitlines()[-1])}
            rows.append(row)
            print(f"{n:>6} filtered files: {row['wall_s']:.1f} s wall, {row['cpu_s']:.1f} CPU s, "
                  f"peak RSS {row['peak_rss_mb']:.0f} MB, {row['parquet_files']} parquet files "
                  f"({row['parquet_mb']:.1f} MB)", flush=True)
            shutil.rmtree(root)
    write_rows(rows, a.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
