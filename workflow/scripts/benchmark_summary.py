"""Per-stage time of a finished run from Snakemake's benchmark files.

    python workflow/scripts/benchmark_summary.py [BENCHMARKS_DIR] [--json OUT]

For each stage (the first folder under results/benchmarks/, shard suffixes merged): jobs, the sum of
the jobs' wall times (job-seconds), the longest job, and the stage's span on the clock (first
job start to last job end; a job's end is its benchmark file's modification time, its start
that minus its wall time), plus the whole run's span.
"""

from __future__ import annotations

import argparse
import csv
import json
import re
import sys
from pathlib import Path


def summarize(root: Path) -> dict:
    stages: dict[str, dict] = {}
    for f in sorted(root.rglob("*.tsv")):
        rel = f.relative_to(root)
        if len(rel.parts) < 2:
            continue
        stage = re.sub(r"_s\d{5}$", "", rel.parts[0])
        with open(f) as fh:
            rows = list(csv.DictReader(fh, delimiter="\t"))
        if not rows:
            continue
        s = float(rows[-1]["s"])
        end = f.stat().st_mtime
        st = stages.setdefault(stage, {"jobs": 0, "job_s": 0.0, "max_job_s": 0.0, "start": end - s, "end": end,
                                       "max_rss_mb": 0.0})
        st["jobs"] += 1
        st["job_s"] += s
        st["max_job_s"] = max(st["max_job_s"], s)
        st["start"] = min(st["start"], end - s)
        st["end"] = max(st["end"], end)
        try:
            st["max_rss_mb"] = max(st["max_rss_mb"], float(rows[-1]["max_rss"]))
        except (KeyError, ValueError):
            pass
    if not stages:
        return {"stages": {}, "span_s": 0.0}
    t0 = min(v["start"] for v in stages.values())
    t1 = max(v["end"] for v in stages.values())
    out = {}
    for k, v in sorted(stages.items(), key=lambda kv: kv[1]["start"]):
        out[k] = {"jobs": v["jobs"], "job_s": round(v["job_s"], 1), "max_job_s": round(v["max_job_s"], 1),
                  "span_s": round(v["end"] - v["start"], 1), "starts_at_s": round(v["start"] - t0, 1),
                  "max_rss_mb": round(v["max_rss_mb"], 0)}
    return {"stages": out, "span_s": round(t1 - t0, 1)}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("benchmarks", nargs="?", default="results/benchmarks")
    p.add_argument("--json", help="also write the summary here")
    args = p.parse_args(argv)
    res = summarize(Path(args.benchmarks))
    print(f"{'stage':<20} {'jobs':>5} {'job-s':>9} {'max job s':>10} {'span s':>8} {'starts at s':>12} {'max RSS MB':>11}")
    for k, v in res["stages"].items():
        print(f"{k:<20} {v['jobs']:>5} {v['job_s']:>9.1f} {v['max_job_s']:>10.1f} {v['span_s']:>8.1f} "
              f"{v['starts_at_s']:>12.1f} {v['max_rss_mb']:>11.0f}")
    print(f"run span (first job start to last job end): {res['span_s']:.1f} s")
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
