"""Benchmark: the agnostic setting (GenDexGrasp's contact loss) against the aligned one, back to back.

The same batch both ways: one contact map (a thumb patch opposing an index patch on the 6 cm
cube of the default object set, N = 2048 points with their normals) x ``--grasps`` initial
poses of one hand, ``--iterations`` + ``--penetration-iterations`` steps. Core-seconds
(process CPU time) per setting; a one-step warm-up of each first. Prints one JSON line.

Usage: python tests/benchmarks/bench_agnostic.py [--hand allegro] [--grasps 16]
       [--iterations 40] [--penetration-iterations 10] [--threads 1] [--device cpu]
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

from bench_optimize import _object, opposing_patches  # noqa: E402  (tests/benchmarks is the script's folder)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hand", default="allegro")
    ap.add_argument("--grasps", type=int, default=16)
    ap.add_argument("--iterations", type=int, default=40)
    ap.add_argument("--penetration-iterations", type=int, default=10)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--device", default="cpu")
    args = ap.parse_args(argv)

    import torch

    torch.set_num_threads(args.threads)
    from cedex.align import align_contacts, hand_agnostic_maps, spec_mapping
    from cedex.hands.model import HandModel
    from cedex.objects.record import ObjectRecord
    from cedex.optimize.config import OptimizeConfig
    from cedex.optimize.optimizer import optimize_grasps
    from cedex.tensor_args import TensorArgs

    with tempfile.TemporaryDirectory(prefix="cedex-bench-agnostic-") as tmp:
        rec = ObjectRecord.load(_object(Path(tmp)))
    ta = TensorArgs.from_config(args.device)
    model = HandModel.load(args.hand, ta)
    pts, contact, part = opposing_patches(rec.points, float(abs(rec.points).max()))
    normals = torch.as_tensor(rec.normals, dtype=torch.float64)
    maps = {"aligned": [align_contacts(pts, contact, part, spec_mapping(model.spec))],
            "agnostic": [hand_agnostic_maps(contact, model.part_names)]}
    sdf = rec.sdf(ta)
    row = {"hand": model.name, "device": str(ta.device), "threads": args.threads, "grasps": args.grasps,
           "iterations": args.iterations, "penetration_iterations": args.penetration_iterations,
           "object_points": int(pts.shape[0])}
    for setting in ("aligned", "agnostic"):
        cfg = OptimizeConfig(n_init=args.grasps, top_k=1, iterations=args.iterations,
                             penetration_iterations=args.penetration_iterations, alignment=setting,
                             device=args.device, selection="energy")
        optimize_grasps(model, pts, sdf, maps[setting], cfg.with_(iterations=1, penetration_iterations=1),
                        seed_keys=("bench",), object_normals=normals)
        c0, t0 = time.process_time(), time.perf_counter()
        res = optimize_grasps(model, pts, sdf, maps[setting], cfg, seed_keys=("bench",), object_normals=normals)
        row[f"{setting}_cpu_s"] = round(time.process_time() - c0, 2)
        row[f"{setting}_wall_s"] = round(time.perf_counter() - t0, 2)
        row[f"{setting}_energy_min"] = float(res.all_energy.min())
    row["agnostic_over_aligned_cpu"] = round(row["agnostic_cpu_s"] / max(row["aligned_cpu_s"], 1e-9), 1)
    print(json.dumps(row))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
