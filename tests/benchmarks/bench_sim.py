"""Benchmark: grasps validated per second per core by the physics test, per hand.

For each hand, optimised grasps on a few default objects (a thumb patch opposing
an index patch, as in bench_optimize.py; generated once and cached under
``--workdir``) go through the full filter computation of one process: initial
penetration, touched points, and the six-direction test under both profiles
(``workers=1``: one core). Each hand runs in its own process, with a cProfile
of the physics test written beside the JSON, so the numbers say where the time
goes (profiled in a separate pass, so the profiler's overhead is not timed).
grasps/s/core = grasps / (CPU seconds of that process); the load average is
recorded beside it (on a shared machine other jobs slow a core down too).

Usage: python tests/benchmarks/bench_sim.py [--hands allegro shadow] [--objects cube_m cylinder_m ...]
       [--grasps 16] [--out results/bench/sim.json]
"""

from __future__ import annotations

import argparse
import cProfile
import io
import json
import os
import pstats
import resource
import sys
import time
from pathlib import Path

from per_process import run_per_hand  # noqa: E402  (tests/benchmarks is the script's folder)

DEFAULT_OBJECTS = ("cube_m", "cylinder_m", "sphere_m", "box_m")
FALLBACK_SPECS = {"allegro": "tests/hand_specs/allegro_urdf.yaml", "shadow": "tests/hand_specs/shadow_urdf.yaml",
                  "barrett": "tests/hand_specs/barrett_urdf.yaml", "robotiq3f": "tests/hand_specs/robotiq3f_urdf.yaml"}


def resolve_hand(hand: str) -> str:
    """A built-in hand if it loads, else the real-URDF test spec of that name."""
    from cedex.hands.model import HandModel

    try:
        HandModel.load(hand)
        return hand
    except Exception:
        if hand in FALLBACK_SPECS and Path(FALLBACK_SPECS[hand]).exists():
            return FALLBACK_SPECS[hand]
        raise


def object_file(obj: str, workdir: Path) -> Path:
    from cedex.objects.prepare import prepare_object

    path = workdir / "objects" / f"{obj}.h5"
    if not path.exists():
        prepare_object(f"builtin:{obj}", path, object_id=obj)
    return path


def grasps_file(hand: str, obj: str, workdir: Path, grasps: int) -> Path:
    """Optimised grasps of ``hand`` on ``obj`` (cached): 2 x grasps initial poses, the best ``grasps`` kept."""
    import numpy as np
    import torch

    from cedex.align import align_contacts, spec_mapping
    from cedex.hands.model import HandModel
    from cedex.human_parts import HUMAN_PARTS
    from cedex.io.grasps import write_grasps
    from cedex.objects.record import ObjectRecord
    from cedex.optimize.config import OptimizeConfig
    from cedex.optimize.optimizer import optimize_grasps

    model = HandModel.load(hand)
    path = workdir / "grasps" / model.name / f"{obj}_{grasps}.h5"
    if path.exists():
        return path
    rec = ObjectRecord.load(object_file(obj, workdir))
    pts = torch.as_tensor(rec.points, dtype=torch.float64)
    half = float(np.abs(rec.points[:, 0]).max())
    r = torch.linalg.norm(pts[:, 1:], dim=1)
    plus, minus = (pts[:, 0] > 0.8 * half) & (r < 0.015), (pts[:, 0] < -0.8 * half) & (r < 0.015)
    contact = (plus | minus).double()
    part = torch.zeros(pts.shape[0], 16, dtype=torch.float64)
    part[plus, HUMAN_PARTS.index("thumb_distal")] = 1
    part[minus, HUMAN_PARTS.index("index_distal")] = 1
    maps = [align_contacts(pts, contact, part, spec_mapping(model.spec))]
    cfg = OptimizeConfig(n_init=2 * grasps, top_k=grasps)
    res = optimize_grasps(model, pts, rec.sdf(model.tensor_args), maps, cfg, seed_keys=(model.name, obj))
    write_grasps(path, res, hand=model.name, object_id=obj, joint_names=model.joint_names,
                 part_names=model.part_names, aligned_contact=maps[0].contact.numpy()[None],
                 aligned_part=maps[0].part.numpy()[None], config=cfg.to_dict(), seed=cfg.seed)
    return path


def _first(g):
    """The first grasp of a grasps file, as a one-grasp GraspFile."""
    from dataclasses import replace

    one = {k: getattr(g, k)[:1] for k in ("wrist_pos", "wrist_quat_wxyz", "q", "energy", "contact_index", "init_index")}
    return replace(g, **one, energy_terms={k: v[:1] for k, v in g.energy_terms.items()})


def run_one(hand: str, objects: list[str], grasps: int, workdir: Path) -> dict:
    import tempfile

    import numpy as np
    import torch

    torch.set_num_threads(1)
    from cedex.hands.model import HandModel
    from cedex.io.grasps import read_grasps
    from cedex.objects.record import ObjectRecord
    from cedex.sim.hand_urdf import export_sim_urdfs
    from cedex.sim.protocol import SimConfig
    from cedex.sim.run import filter_grasps

    model = HandModel.load(hand)
    cfg = SimConfig()
    jobs = [(obj, ObjectRecord.load(object_file(obj, workdir)), read_grasps(grasps_file(hand, obj, workdir, grasps)))
            for obj in objects]
    per_object, total, cpu, wall = {}, 0, 0.0, 0.0
    steps = 0
    load_before = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        urdfs = export_sim_urdfs(model.tree, tmp, model.name)
        export_s = time.perf_counter() - t0
        # warm-up: one grasp, so one-off costs (pybullet's file caches, first allocations) are not timed
        filter_grasps(model, jobs[0][1], _first(jobs[0][2]), cfg, urdfs, workers=1, progress=False)
        for obj, rec, g in jobs:
            c0, w0 = time.process_time(), time.perf_counter()
            res = filter_grasps(model, rec, g, cfg, urdfs, workers=1, progress=False)
            c1, w1 = time.process_time(), time.perf_counter()
            ref, strict = res.profiles["reference"], res.profiles["strict"]
            per_object[obj] = {
                "grasps": g.count, "cpu_s": round(c1 - c0, 2), "wall_s": round(w1 - w0, 2),
                "success": int(ref.success.sum()), "success_strict": int(strict.success.sum()),
                "failure_reasons": {k: int(v) for k, v in zip(*np.unique(ref.failure_reason, return_counts=True))},
                "physics_steps": int(ref.steps.sum() + strict.steps.sum()),
            }
            total += g.count
            cpu += c1 - c0
            wall += w1 - w0
            steps += per_object[obj]["physics_steps"]
        # the profile (separately: cProfile's own overhead stays out of the timing), first object
        prof = cProfile.Profile()
        prof.enable()
        filter_grasps(model, jobs[0][1], jobs[0][2], cfg, urdfs, workers=1, progress=False)
        prof.disable()
    s = io.StringIO()
    pstats.Stats(prof, stream=s).sort_stats("tottime").print_stats(15)
    prof_path = workdir / f"sim_profile_{model.name}.txt"
    prof_path.write_text(s.getvalue())
    succ = sum(o["success"] for o in per_object.values())
    return {
        "hand": model.name,
        "spec": hand,
        "dof": model.dof,
        "objects": list(objects),
        "grasps": total,
        "cpu_s": round(cpu, 2),
        "wall_s": round(wall, 2),
        "grasps_per_s_per_core": round(total / cpu, 2) if cpu > 0 else None,
        "grasps_per_s_wall": round(total / wall, 2) if wall > 0 else None,
        "us_per_physics_step": round(1e6 * cpu / steps, 1) if steps else None,
        "physics_steps": steps,
        "success_rate": round(succ / total, 3) if total else None,
        "success_rate_strict": round(sum(o["success_strict"] for o in per_object.values()) / total, 3) if total else None,
        "urdf_export_s": round(export_s, 2),
        "per_object": per_object,
        "peak_rss_mib": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1),
        "load_average": [round(load_before, 2), round(os.getloadavg()[0], 2)],
        "cpu_count": os.cpu_count(),
        "profile": str(prof_path),
    }


def add_sim_arguments(ap: argparse.ArgumentParser, out: str) -> None:
    """The options the physics benchmarks share (hands, objects, grasps per object, output, cache)."""
    ap.add_argument("--hands", nargs="*", default=["allegro", "shadow"])
    ap.add_argument("--objects", nargs="*", default=list(DEFAULT_OBJECTS))
    ap.add_argument("--grasps", type=int, default=16, help="grasps per object")
    ap.add_argument("--out", default=out)
    ap.add_argument("--workdir", default=None, help="cache of objects and grasps (default: beside --out)")
    ap.add_argument("--one", help=argparse.SUPPRESS)


def workdir_of(a: argparse.Namespace) -> Path:
    """The cache folder of objects and grasps (made if missing)."""
    workdir = Path(a.workdir or Path(a.out).parent)
    workdir.mkdir(parents=True, exist_ok=True)
    return workdir


def run_hands(script: str, a: argparse.Namespace, workdir: Path, describe, extra: list[str] = ()) -> None:
    """Prepare the objects once, then run ``script --one HAND`` per hand and write ``a.out``."""
    for obj in a.objects:
        object_file(obj, workdir)
    run_per_hand(script, [resolve_hand(h) for h in a.hands],
                 ["--objects", *a.objects, "--grasps", str(a.grasps), "--out", a.out, "--workdir", str(workdir),
                  *extra], describe, a.out)


def sim_bench_main(script: str, out: str, run_one, describe, argv=None) -> int:
    """The main of a physics benchmark: ``--one HAND`` prints ``run_one(hand, objects, grasps, workdir)`` as
    JSON (the per-hand process), else every hand runs in its own process and ``describe`` prints its row."""
    ap = argparse.ArgumentParser(description=sys.modules["__main__"].__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    add_sim_arguments(ap, out)
    a = ap.parse_args(argv)
    workdir = workdir_of(a)
    if a.one:
        print(json.dumps(run_one(a.one, a.objects, a.grasps, workdir)))
        return 0
    run_hands(script, a, workdir, describe)
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_sim_arguments(ap, "results/bench/sim.json")
    a = ap.parse_args(argv)
    workdir = workdir_of(a)
    if a.one:
        print(json.dumps(run_one(a.one, a.objects, a.grasps, workdir)))
        return 0
    def describe(r):
        return (f"{r['hand']:<14} {r['grasps']} grasps on {len(r['objects'])} objects: {r['cpu_s']:.1f} CPU s -> "
                f"{r['grasps_per_s_per_core']:.2f} grasps/s/core ({r['us_per_physics_step']:.0f} us/physics step), "
                f"success {100 * r['success_rate']:.0f} % (strict {100 * r['success_rate_strict']:.0f} %)")

    run_hands(__file__, a, workdir, describe)
    return 0


if __name__ == "__main__":
    sys.exit(main())
