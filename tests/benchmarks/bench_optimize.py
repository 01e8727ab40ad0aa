"""Benchmark: 64 grasps x 200 iterations on N = 2048 object points, per hand.

One contact map (a thumb patch opposing an index patch on a 6 cm cube from the
default object set) x 64 initial poses. Each hand runs in its own process (peak
RSS is that hand's). The timed run has no profiler attached; a short second run
(20 + 5 iterations) writes a cProfile and a torch.profiler table beside the JSON,
so the numbers say where the time goes.

Usage: python tests/benchmarks/bench_optimize.py [--hands allegro ...] [--threads 1]
       [--device cpu] [--iterations 200] [--grasps 64] [--out results/bench/optimize.json]
"""

from __future__ import annotations

import argparse
import cProfile
import io
import json
import pstats
import resource
import sys
import time
from pathlib import Path

from per_process import run_per_hand  # noqa: E402  (tests/benchmarks is the script's folder)


def _object(workdir: Path) -> Path:
    from cedex.objects.prepare import prepare_object

    path = workdir / "cube_m.h5"
    if not path.exists():
        prepare_object("builtin:cube_m", path, object_id="cube_m")
    return path


def opposing_patches(points, half: float):
    """A thumb patch at +x and an index patch at -x (1.5 cm discs beyond 0.8 ``half``): the
    benchmarks' contact map on object points (N, 3) -> (points (N, 3), contact (N,), part (N, 16))."""
    import torch

    from cedex.human_parts import HUMAN_PARTS

    pts = torch.as_tensor(points, dtype=torch.float64)
    r = torch.linalg.norm(pts[:, 1:], dim=1)
    plus, minus = (pts[:, 0] > 0.8 * half) & (r < 0.015), (pts[:, 0] < -0.8 * half) & (r < 0.015)
    part = torch.zeros(pts.shape[0], 16, dtype=torch.float64)
    part[plus, HUMAN_PARTS.index("thumb_distal")] = 1
    part[minus, HUMAN_PARTS.index("index_distal")] = 1
    return pts, (plus | minus).double(), part


def run_one(hand: str, threads: int, device: str, iterations: int, grasps: int, workdir: Path) -> dict:
    import numpy as np
    import torch

    torch.set_num_threads(threads)
    from cedex.align import align_contacts, spec_mapping
    from cedex.hands.model import HandModel
    from cedex.objects.record import ObjectRecord
    from cedex.optimize.config import OptimizeConfig
    from cedex.optimize.optimizer import optimize_grasps
    from cedex.tensor_args import TensorArgs

    ta = TensorArgs.from_config(device)
    rec = ObjectRecord.load(_object(workdir))
    pts, contact, part = opposing_patches(rec.points, float(np.abs(rec.points).max()))
    model = HandModel.load(hand, ta)
    maps = [align_contacts(pts, contact, part, spec_mapping(model.spec))]
    cfg = OptimizeConfig(n_init=grasps, iterations=iterations, top_k=8, device=device)
    sdf = rec.sdf(ta)
    # warm-up: a few iterations so one-off costs (allocator, first kernels) are not timed
    optimize_grasps(model, pts, sdf, maps, cfg.with_(iterations=3, penetration_iterations=1))
    if ta.device.type == "cuda":
        torch.cuda.synchronize()
        torch.cuda.reset_peak_memory_stats()
    t0 = time.perf_counter()
    res = optimize_grasps(model, pts, sdf, maps, cfg)  # the timed run: no profiler attached
    if ta.device.type == "cuda":
        torch.cuda.synchronize()
    wall = time.perf_counter() - t0
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    # where the time goes: our functions (cProfile) and torch's operators (torch.profiler),
    # on a separate run of 20 + 5 iterations
    short = cfg.with_(iterations=20, penetration_iterations=5)
    prof = cProfile.Profile()
    prof.enable()
    optimize_grasps(model, pts, sdf, maps, short)
    prof.disable()
    s = io.StringIO()
    pstats.Stats(prof, stream=s).sort_stats("cumulative").print_stats(25)
    from torch.profiler import ProfilerActivity, profile

    with profile(activities=[ProfilerActivity.CPU]) as tp:
        optimize_grasps(model, pts, sdf, maps, short)
    prof_path = workdir / f"optimize_profile_{Path(hand).stem}.txt"
    prof_path.write_text(f"{hand}: {grasps} grasps, 20 + 5 iterations, {threads} thread(s)\n\n"
                         + s.getvalue() + "\n\ntorch operators\n"
                         + tp.key_averages().table(sort_by="self_cpu_time_total", row_limit=30))
    row = {
        "hand": hand,
        "device": str(ta.device),
        "threads": threads,
        "grasps": grasps,
        "iterations": iterations + cfg.penetration_iterations,
        "object_points": int(pts.shape[0]),
        "dof": model.dof,
        "surface_points": int(model.surface_local.shape[0]),
        "keypoint_pairs": int(model.keypoint_pairs.shape[0]),
        "wall_s": round(wall, 2),
        "s_per_64_grasps": round(wall * 64 / grasps, 2),
        "ms_per_iteration": round(1e3 * wall / (iterations + cfg.penetration_iterations), 2),
        "peak_rss_mib": round(rss, 1),
        "best_energy": float(res.energy.min()),
        "profile": str(prof_path),
    }
    if ta.device.type == "cuda":
        row["peak_gpu_mib"] = round(torch.cuda.max_memory_allocated() / 2**20, 1)
    return row


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--hands", nargs="*", default=None)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--iterations", type=int, default=200)
    ap.add_argument("--grasps", type=int, default=64)
    ap.add_argument("--out", default="results/bench/optimize.json")
    ap.add_argument("--one", help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    workdir = Path(a.out).parent
    workdir.mkdir(parents=True, exist_ok=True)
    if a.one:
        print(json.dumps(run_one(a.one, a.threads, a.device, a.iterations, a.grasps, workdir)))
        return 0
    from cedex.hands.registry import builtin_names

    _object(workdir)
    def describe(r):
        return (f"{r['hand']:<14} {r['grasps']} grasps x {r['iterations']} it: {r['wall_s']:6.2f} s "
                f"({r['ms_per_iteration']:.1f} ms/it), peak RSS {r['peak_rss_mib']:.0f} MiB, "
                f"P={r['surface_points']} pairs={r['keypoint_pairs']}  [{r['device']}, {r['threads']} thread(s)]")

    run_per_hand(__file__, a.hands or builtin_names(),
                 ["--threads", str(a.threads), "--device", a.device, "--iterations", str(a.iterations),
                  "--grasps", str(a.grasps), "--out", a.out], describe, a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
