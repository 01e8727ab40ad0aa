"""Benchmark: the six-direction test in MuJoCo against pybullet, on the same grasps, one core.

For each hand, the optimised grasps of bench_sim.py (cached under ``--workdir``)
go through the six-direction test (both profiles, no penetration skip) in
pybullet and in MuJoCo, one process per hand, ``workers=1``. Reported per
engine: grasps/s/core (grasps / CPU seconds of the test), success of each
profile, and the agreement of the two engines per profile. With
``--old-objects DIR`` pybullet also runs on the object files in DIR (e.g. made
with an earlier collision model) for the cost of the collision geometry.
With ``--run RESULTS`` the grasps are a workflow run's own instead (``RESULTS/grasps/{hand}/{id}.h5``
on ``RESULTS/objects/{id}.h5``, every object of the hand unless ``--objects`` names some; ``--grasps``
is then ignored: every grasp of each file). The load average is recorded beside the numbers (a
loaded machine slows a core).

Usage: python tests/benchmarks/bench_sim_mujoco.py [--hands allegro shadow] [--objects cube_m sphere_m]
       [--grasps 8] [--out results/bench/sim_mujoco.json] [--old-objects DIR] [--run RESULTS]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

from bench_sim import add_sim_arguments, grasps_file, object_file, run_hands, workdir_of  # noqa: E402
from per_process import run_per_hand  # noqa: E402


def _timed(engine: str, hand, rec, g, cfg) -> tuple[float, dict]:
    import numpy as np

    from cedex.sim.parallel import simulate_grasps

    quat = g.wrist_quat_wxyz / np.linalg.norm(g.wrist_quat_wxyz, axis=1, keepdims=True)
    c0 = time.process_time()
    res = simulate_grasps(hand, rec, g.wrist_pos, quat, g.q, cfg, workers=1, progress=False, engine=engine)
    return time.process_time() - c0, res


def run_one(hand_name: str, objects: list[str], grasps: int, workdir: Path, old_objects: str | None,
            run: str | None = None) -> dict:
    import tempfile

    import numpy as np
    import torch

    torch.set_num_threads(1)
    from cedex.hands.model import HandModel
    from cedex.io.grasps import read_grasps
    from cedex.objects.record import ObjectRecord
    from cedex.sim.hand_urdf import export_sim_urdfs
    from cedex.sim.protocol import SimConfig
    from cedex.sim.world import HandAsset

    model = HandModel.load(hand_name)
    cfg = SimConfig()
    if run:
        objects = objects or sorted(p.stem for p in (Path(run) / "grasps" / model.name).glob("*.h5"))
    load_before = os.getloadavg()[0]
    cpu = {"pybullet": 0.0, "mujoco": 0.0, "pybullet_old_objects": 0.0}
    flags = {e: {"reference": [], "strict": []} for e in ("pybullet", "mujoco")}
    total = 0
    per_object = {}
    with tempfile.TemporaryDirectory() as tmp:
        hand = HandAsset.from_model(model, export_sim_urdfs(model.tree, tmp, model.name), cfg)
        for obj in objects:
            if run:
                rec = ObjectRecord.load(Path(run) / "objects" / f"{obj}.h5")
                g = read_grasps(Path(run) / "grasps" / model.name / f"{obj}.h5")
            else:
                rec = ObjectRecord.load(object_file(obj, workdir))
                g = read_grasps(grasps_file(hand_name, obj, workdir, grasps))
            row = {"grasps": g.count, "collision_vertices": int(len(rec.collision.vertices))}
            for engine in ("pybullet", "mujoco"):
                s, res = _timed(engine, hand, rec, g, cfg)
                cpu[engine] += s
                row[f"{engine}_cpu_s"] = round(s, 2)
                for prof in ("reference", "strict"):
                    flags[engine][prof].append(res[prof].success)
                    row[f"{engine}_{prof}_success"] = int(res[prof].success.sum())
            if old_objects:
                old = ObjectRecord.load(Path(old_objects) / f"{obj}.h5")
                s, _ = _timed("pybullet", hand, old, g, cfg)
                cpu["pybullet_old_objects"] += s
                row["pybullet_old_objects_cpu_s"] = round(s, 2)
                row["old_collision_vertices"] = int(len(old.collision.vertices))
            total += g.count
            per_object[obj] = row
    out = {"hand": model.name, "dof": model.dof, "objects": list(objects), "grasps": total}
    for engine in ("pybullet", "mujoco"):
        out[f"{engine}_grasps_per_s_per_core"] = round(total / cpu[engine], 2)
        for prof in ("reference", "strict"):
            out[f"{engine}_{prof}_success_rate"] = round(float(np.concatenate(flags[engine][prof]).mean()), 3)
    for prof in ("reference", "strict"):
        agree = np.concatenate(flags["pybullet"][prof]) == np.concatenate(flags["mujoco"][prof])
        out[f"agreement_{prof}"] = round(float(agree.mean()), 3)
    if old_objects:
        out["pybullet_old_objects_grasps_per_s_per_core"] = round(total / cpu["pybullet_old_objects"], 2)
    out.update(per_object=per_object, load_average=[round(load_before, 2), round(os.getloadavg()[0], 2)],
               cpu_count=os.cpu_count())
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_sim_arguments(ap, "results/bench/sim_mujoco.json")
    ap.add_argument("--old-objects", default=None, help="folder of other object files to time pybullet on")
    ap.add_argument("--run", default=None, help="a workflow run's results folder: time its own grasps")
    a = ap.parse_args(argv)
    workdir = workdir_of(a)
    if a.run and "--objects" not in (argv if argv is not None else sys.argv[1:]):
        a.objects = []  # every object of the run
    if a.one:
        print(json.dumps(run_one(a.one, a.objects, a.grasps, workdir, a.old_objects, a.run)))
        return 0
    def describe(r):
        return (f"{r['hand']:<10} {r['grasps']} grasps: pybullet {r['pybullet_grasps_per_s_per_core']:.2f}, "
                f"mujoco {r['mujoco_grasps_per_s_per_core']:.2f} grasps/s/core; success ref pybullet "
                f"{100 * r['pybullet_reference_success_rate']:.0f} % / mujoco {100 * r['mujoco_reference_success_rate']:.0f} %"
                f", agreement ref {100 * r['agreement_reference']:.0f} % strict {100 * r['agreement_strict']:.0f} %")

    extra = ["--old-objects", a.old_objects] if a.old_objects else []
    if a.run:
        run_per_hand(__file__, a.hands, ["--grasps", str(a.grasps), "--out", a.out, "--workdir", str(workdir),
                                         "--run", a.run, *(["--objects", *a.objects] if a.objects else []), *extra],
                     describe, a.out)
    else:
        run_hands(__file__, a, workdir, describe, extra)
    return 0


if __name__ == "__main__":
    sys.exit(main())
