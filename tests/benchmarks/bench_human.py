"""Benchmark: seconds per object of the human grasp synthesis (the CVAE's training data).

Runs ``synthesize_to_file`` on a few objects in one process, as a shard job of the workflow does
(the hand models are built once), and reports CPU seconds per object (first object, with the
models' build, and the rest) with the attempts held and kept. ``--profile`` also writes a
cProfile of the whole run. CPU time, not wall time: on a shared machine other jobs stretch the
wall clock, not the core-seconds.

Usage: python tests/benchmarks/bench_human.py [--objects cylinder_m cube_m sphere_m] [--out bench_human.json]
"""

from __future__ import annotations

import argparse
import cProfile
import json
import os
import tempfile
import time
from pathlib import Path


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--objects", nargs="+", default=["cylinder_m", "cube_m", "sphere_m"])
    p.add_argument("--out", default="bench_human.json")
    p.add_argument("--profile", action="store_true")
    args = p.parse_args()
    import torch

    torch.set_num_threads(1)
    from cedex.human.synthesize import SynthesisConfig, synthesize_to_file
    from cedex.objects.prepare import prepare_object

    rows, prof = [], cProfile.Profile() if args.profile else None
    with tempfile.TemporaryDirectory() as d:
        for o in args.objects:
            obj = Path(d) / f"{o}.h5"
            prepare_object(f"builtin:{o}", obj)
            t0, w0 = time.process_time(), time.perf_counter()
            if prof:
                prof.enable()
            res = synthesize_to_file(obj, Path(d) / f"{o}.human.h5", SynthesisConfig(), progress=False)
            if prof:
                prof.disable()
            rows.append({"object": o, "cpu_s": time.process_time() - t0, "wall_s": time.perf_counter() - w0,
                         "attempts": sum(res.attempts.values()), "held": sum(res.passed.values()),
                         "kept": sum(res.kept.values())})
            print(json.dumps(rows[-1]), flush=True)
    out = {"objects": rows, "load_average": os.getloadavg(),
           "cpu_s_first": rows[0]["cpu_s"],
           "cpu_s_rest_mean": sum(r["cpu_s"] for r in rows[1:]) / max(1, len(rows) - 1)}
    Path(args.out).write_text(json.dumps(out, indent=1) + "\n")
    if prof:
        prof.dump_stats(str(Path(args.out).with_suffix(".prof")))
    print(json.dumps({k: v for k, v in out.items() if k != "objects"}))


if __name__ == "__main__":
    main()
