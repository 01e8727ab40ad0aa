"""Benchmark: what the robustness label costs beside the default filter job, per hand (one core).

For each hand, optimised grasps on a few default objects (bench_sim.py's, cached under
``--workdir``) go through the default filter computation (penetration, touched points, the
six-direction test under both profiles, pybullet) and then through the robustness label
(``sim.robustness`` with ``--perturbations``, on the grasps that held). CPU seconds of this
process (``time.process_time``) for each, and their ratio: the default run's physics time
would be multiplied by 1 + ratio with the label on.

Usage: python tests/benchmarks/bench_robustness.py [--hands allegro shadow] [--objects cube_m sphere_m]
       [--grasps 8] [--perturbations 4] [--out results/bench/robustness.json]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_sim import add_sim_arguments, grasps_file, object_file, resolve_hand, workdir_of  # noqa: E402


def run_hand(hand: str, objects: list[str], grasps: int, perturbations: int, workdir: Path) -> dict:
    import numpy as np
    import torch

    from cedex.hands.model import HandModel
    from cedex.io.grasps import read_grasps
    from cedex.objects.record import ObjectRecord
    from cedex.sim.hand_urdf import export_sim_urdfs
    from cedex.sim.protocol import SimConfig
    from cedex.sim.robustness import RobustnessConfig, grasp_robustness
    from cedex.sim.run import filter_grasps, unit_quats
    from cedex.sim.world import HandAsset

    torch.set_num_threads(1)
    model = HandModel.load(hand)
    cfg, rob = SimConfig(), RobustnessConfig(perturbations=perturbations)
    out = {"hand": model.name, "objects": {}, "filter_cpu_s": 0.0, "robustness_cpu_s": 0.0, "grasps": 0, "held": 0}
    with tempfile.TemporaryDirectory() as tmp:
        urdfs = export_sim_urdfs(model.tree, tmp, model.name, split=True)
        for obj in objects:
            rec = ObjectRecord.load(object_file(obj, workdir))
            g = read_grasps(grasps_file(hand, obj, workdir, grasps))
            c0 = time.process_time()
            res = filter_grasps(model, rec, g, cfg, urdfs, workers=1, progress=False)
            c1 = time.process_time()
            held = res.profiles["reference"].success
            labels = grasp_robustness(HandAsset.from_model(model, urdfs, cfg), rec, g.wrist_pos, unit_quats(g), g.q,
                                      held, cfg, rob, workers=1, progress=False)
            c2 = time.process_time()
            out["objects"][obj] = {"grasps": g.count, "held": int(held.sum()), "filter_cpu_s": round(c1 - c0, 2),
                                   "robustness_cpu_s": round(c2 - c1, 2),
                                   "robustness": [None if np.isnan(x) else float(x) for x in labels]}
            out["filter_cpu_s"] += c1 - c0
            out["robustness_cpu_s"] += c2 - c1
            out["grasps"] += g.count
            out["held"] += int(held.sum())
    out["ratio"] = round(out["robustness_cpu_s"] / out["filter_cpu_s"], 3)
    out["filter_cpu_s"], out["robustness_cpu_s"] = round(out["filter_cpu_s"], 2), round(out["robustness_cpu_s"], 2)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_sim_arguments(ap, "results/bench/robustness.json")
    ap.add_argument("--perturbations", type=int, default=4)
    a = ap.parse_args()
    workdir = workdir_of(a)
    load = os.getloadavg()[0]
    hands = [run_hand(resolve_hand(h), a.objects, a.grasps, a.perturbations, workdir) for h in a.hands]
    report = {"perturbations": a.perturbations, "hands": hands, "load_average": [round(load, 2),
                                                                                 round(os.getloadavg()[0], 2)]}
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.out).write_text(json.dumps(report, indent=2) + "\n")
    for h in hands:
        print(f"{h['hand']}: {h['grasps']} grasps ({h['held']} held): filter {h['filter_cpu_s']} s, "
              f"robustness x{a.perturbations} {h['robustness_cpu_s']} s (ratio {h['ratio']})")


if __name__ == "__main__":
    main()
