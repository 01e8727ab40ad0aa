"""Benchmark: DexGraspBench's protocol beside the six-direction test in MuJoCo, on the same grasps, one core.

For each hand, the optimised grasps of bench_sim.py (cached under ``--workdir``) go
through MuJoCo's six-direction test (both profiles) and DexGraspBench's test
(:mod:`cedex.sim.dexgraspbench`), one process per hand, ``workers=1``. Reported:
grasps/s/core and CPU seconds of each, the success rates, the agreement of the
benchmark's flag with each six-direction profile, and the benchmark's failure reasons; the
benchmark also with the pre-grasp at the grasp (``pregrasp_open_delta`` 0, key prefix ``dexgraspbench_at_q``).
The load average is recorded beside the numbers (a loaded machine slows a core).

Usage: python tests/benchmarks/bench_dexgraspbench.py [--hands allegro shadow] [--objects cube_m sphere_m]
       [--grasps 8] [--out results/bench/dexgraspbench.json]
"""

from __future__ import annotations

import collections
import os
import sys
import time
from pathlib import Path

from bench_sim import grasps_file, object_file, sim_bench_main  # noqa: E402


def run_one(hand_name: str, objects: list[str], grasps: int, workdir: Path) -> dict:
    import tempfile

    import numpy as np
    import torch

    torch.set_num_threads(1)
    from cedex.hands.model import HandModel
    from cedex.io.grasps import read_grasps
    from cedex.objects.record import ObjectRecord
    from cedex.sim.dexgraspbench import DexGraspBenchConfig, simulate_dexgraspbench
    from cedex.sim.hand_urdf import export_sim_urdfs
    from cedex.sim.parallel import simulate_grasps
    from cedex.sim.protocol import SimConfig
    from cedex.sim.world import HandAsset

    model = HandModel.load(hand_name)
    cfg = SimConfig()
    load_before = os.getloadavg()[0]
    variants = {"dexgraspbench": DexGraspBenchConfig(), "dexgraspbench_at_q": DexGraspBenchConfig(pregrasp_open_delta=0.0)}
    cpu = {"six_direction_mujoco": 0.0, **{k: 0.0 for k in variants}}
    flags = {"reference": [], "strict": [], **{k: [] for k in variants}}
    reasons = {k: collections.Counter() for k in variants}
    total = 0
    with tempfile.TemporaryDirectory() as tmp:
        hand = HandAsset.from_model(model, export_sim_urdfs(model.tree, tmp, model.name), cfg)
        for obj in objects:
            rec = ObjectRecord.load(object_file(obj, workdir))
            g = read_grasps(grasps_file(hand_name, obj, workdir, grasps))
            quat = g.wrist_quat_wxyz / np.linalg.norm(g.wrist_quat_wxyz, axis=1, keepdims=True)
            c0 = time.process_time()
            six = simulate_grasps(hand, rec, g.wrist_pos, quat, g.q, cfg, progress=False, engine="mujoco")
            cpu["six_direction_mujoco"] += time.process_time() - c0
            for prof in ("reference", "strict"):
                flags[prof].append(six[prof].success)
            for k, b in variants.items():
                c1 = time.process_time()
                bench = simulate_dexgraspbench(hand, rec, g.wrist_pos, quat, g.q, cfg, bench=b, progress=False)
                cpu[k] += time.process_time() - c1
                flags[k].append(bench.success)
                reasons[k].update(bench.failure_reason)
            total += g.count
    f = {k: np.concatenate(v) for k, v in flags.items()}
    out = {"hand": model.name, "objects": list(objects), "grasps": total}
    for k, s in cpu.items():
        out[f"{k}_cpu_s"] = round(s, 2)
        out[f"{k}_grasps_per_s_per_core"] = round(total / s, 2)
    for k, v in f.items():
        out[f"{k}_success_rate"] = round(float(v.mean()), 3)
    for k in variants:
        for prof in ("reference", "strict"):
            out[f"{k}_agreement_with_{prof}"] = round(float((f[prof] == f[k]).mean()), 3)
        out[f"{k}_failure_reasons"] = dict(sorted(reasons[k].items()))
    out.update(load_average=[round(load_before, 2), round(os.getloadavg()[0], 2)], cpu_count=os.cpu_count())
    return out


def describe(r: dict) -> str:
    return (f"{r['hand']:<10} {r['grasps']} grasps: MuJoCo six-direction {r['six_direction_mujoco_grasps_per_s_per_core']:.2f}, "
            f"dexgraspbench {r['dexgraspbench_grasps_per_s_per_core']:.2f} grasps/s/core; success six-direction ref "
            f"{100 * r['reference_success_rate']:.0f} % / dexgraspbench {100 * r['dexgraspbench_success_rate']:.0f} %, "
            f"agreement ref {100 * r['dexgraspbench_agreement_with_reference']:.0f} % strict "
            f"{100 * r['dexgraspbench_agreement_with_strict']:.0f} %; pre-grasp at q: "
            f"{100 * r['dexgraspbench_at_q_success_rate']:.0f} %")


if __name__ == "__main__":
    sys.exit(sim_bench_main(__file__, "results/bench/dexgraspbench.json", run_one, describe))
