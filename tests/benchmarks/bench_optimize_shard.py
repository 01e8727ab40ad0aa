"""Benchmark: one optimize shard of the default config, per hand, per-object loop vs one batch.

The first shard of config/config.yaml (its first `shard_size` objects by id, ingested with its
`ingest` settings, `contact.maps` maps each from the shipped CVAE) and each of its hands. The
same objects are optimised twice in one process, back to back: "before" calls `run_optimize`
once per object (what each optimize job did until the shard became one batch), "after" calls
`run_optimize_many` once (the job today: all maps of all objects in batches of `batch_poses`).
Times are process CPU seconds (`time.process_time`, all threads), per kept grasp; the hand
model is built before either is timed (both build it once per job). The two runs' energies are
compared per object. Each hand runs in its own process.

With ``--base DIR`` (a checkout of an earlier commit, e.g. `git archive be1d8cf | tar -x -C DIR`)
it also times the whole optimize job, as the workflow runs it (`workflow/scripts/shard.py
optimize` in a fresh interpreter: start-up, imports, model building, alignment, I/O and the
descent), with that checkout's code and with this one's, back to back: the children's user +
sys CPU seconds per kept grasp, the number the workflow's benchmark files give.

Usage: python tests/benchmarks/bench_optimize_shard.py [--hands allegro ...] [--iterations 200]
       [--penetration-iterations 30] [--maps K] [--set n_init=8 --set top_k=4] [--base DIR]
       [--out results/bench/optimize_shard.json]
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
import time
from pathlib import Path

import yaml
from per_process import run_per_hand  # noqa: E402  (tests/benchmarks is the script's folder)

REPO = Path(__file__).resolve().parents[2]


def _default_config() -> dict:
    return yaml.safe_load((REPO / "config" / "config.yaml").read_text())


def _shard(cfg: dict, maps: int, workdir: Path) -> tuple[list[Path], list[Path]]:
    """The first shard's object and contact files (made once under ``workdir``)."""
    from cedex.contact.sample import sample_to_file
    from cedex.objects.prepare import IngestConfig, prepare_object

    with open(REPO / cfg["objects"], newline="") as f:
        rows = sorted(csv.DictReader(f, delimiter="\t"), key=lambda r: r["object_id"])
    rows = rows[: int(cfg.get("shard_size", 8))]
    ingest = IngestConfig(**{k: v for k, v in cfg.get("ingest", {}).items() if k != "collision"})
    objs, contacts = [], []
    for r in rows:
        obj = workdir / "objects" / f"{r['object_id']}.h5"
        con = workdir / f"contacts_k{maps}" / f"{r['object_id']}.h5"
        obj.parent.mkdir(parents=True, exist_ok=True)
        con.parent.mkdir(parents=True, exist_ok=True)
        if not obj.exists():
            prepare_object(r["path"], obj, object_id=r["object_id"], unit=r["unit"], scale=float(r.get("scale") or 1),
                           config=ingest, base_dir=REPO)
        if not con.exists():
            sample_to_file(obj, con, k=maps, seed=int(cfg["seed"]))
        objs.append(obj)
        contacts.append(con)
    return objs, contacts


def run_one(hand: str, settings: dict, maps: int, workdir: Path) -> dict:
    import numpy as np

    from cedex.hands.model import HandModel
    from cedex.io.grasps import read_grasps
    from cedex.optimize.config import OptimizeConfig
    from cedex.optimize.run import run_optimize, run_optimize_many
    from cedex.perturb import set_threads
    from cedex.tensor_args import TensorArgs

    set_threads(1)
    cfg = OptimizeConfig.from_dict(settings)
    objs, contacts = _shard(_default_config(), maps, workdir)
    HandModel.load(hand, TensorArgs.from_config(cfg.device, cfg.dtype))  # built once, outside both timings
    out = workdir / "grasps" / Path(hand).stem
    out.mkdir(parents=True, exist_ok=True)
    before = [out / f"before_{o.stem}.h5" for o in objs]
    after = [out / f"after_{o.stem}.h5" for o in objs]
    c0, w0 = time.process_time(), time.perf_counter()
    kept = sum(len(run_optimize(hand, o, c, b, cfg, progress=False).energy) for o, c, b in zip(objs, contacts, before))
    c1, w1 = time.process_time(), time.perf_counter()
    run_optimize_many(hand, objs, contacts, after, cfg, progress=False)
    c2, w2 = time.process_time(), time.perf_counter()
    diff = {k: max(float(np.abs(getattr(read_grasps(a), k) - getattr(read_grasps(b), k)).max())
                   for a, b in zip(after, before)) for k in ("energy", "q", "wrist_pos")}
    return {
        "hand": hand, "objects": len(objs), "maps": maps, "n_init": cfg.n_init, "top_k": cfg.top_k,
        "poses": len(objs) * maps * cfg.n_init, "grasps": kept, "batch_poses": cfg.batch_poses,
        "iterations": f"{cfg.iterations} + {cfg.penetration_iterations}", "device": cfg.device,
        "before_cpu_s": round(c1 - c0, 2), "after_cpu_s": round(c2 - c1, 2),
        "before_wall_s": round(w1 - w0, 2), "after_wall_s": round(w2 - w1, 2),
        "before_cpu_s_per_grasp": round((c1 - c0) / kept, 3), "after_cpu_s_per_grasp": round((c2 - c1) / kept, 3),
        "speedup": round((c1 - c0) / (c2 - c1), 2), "max_abs_diff": diff,
    }


def job_seconds(repo: Path, hand: str, settings: dict, objs: list[Path], contacts: list[Path], out: Path) -> float:
    """User + sys CPU seconds of one optimize job of ``repo``'s code over the shard."""
    import os
    import resource
    import subprocess

    out.mkdir(parents=True, exist_ok=True)
    cfg = out / "optimize.yaml"
    cfg.write_text(yaml.safe_dump({"optimize": settings}))
    cmd = [sys.executable, str(repo / "workflow" / "scripts" / "shard.py"), "optimize", "--hand", hand,
           "--config", str(cfg), "--threads", "1", "--object", *map(str, objs), "--contacts", *map(str, contacts),
           "--out", *[str(out / o.name) for o in objs]]
    env = {**os.environ, "PYTHONPATH": str(repo / "src"), "OMP_NUM_THREADS": "1"}
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(cmd, cwd=repo, env=env, check=True, capture_output=True)
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)


def jobs(base: Path, hands: list[str], settings: dict, maps: int, workdir: Path) -> list[dict]:
    """The whole job per hand: ``base``'s code, then this checkout's, back to back."""
    import numpy as np

    from cedex.io.grasps import read_grasps

    objs, contacts = _shard(_default_config(), maps, workdir)
    rows = []
    for hand in hands:
        row = {"hand": hand}
        for name, repo in (("base", base), ("this", REPO)):
            row[f"{name}_job_cpu_s"] = round(job_seconds(repo, hand, settings, objs, contacts, workdir / "jobs" / name / hand), 2)
        kept = sum(read_grasps(workdir / "jobs" / "this" / hand / o.name).count for o in objs)
        row.update(grasps=kept, base_job_cpu_s_per_grasp=round(row["base_job_cpu_s"] / kept, 3),
                   this_job_cpu_s_per_grasp=round(row["this_job_cpu_s"] / kept, 3),
                   max_abs_diff_energy=max(float(np.abs(read_grasps(workdir / "jobs" / "base" / hand / o.name).energy
                                                        - read_grasps(workdir / "jobs" / "this" / hand / o.name).energy).max())
                                           for o in objs))
        print(f"{hand:<10} job: base {row['base_job_cpu_s']:.1f} core-s ({row['base_job_cpu_s_per_grasp']:.3f}/grasp), "
              f"this {row['this_job_cpu_s']:.1f} core-s ({row['this_job_cpu_s_per_grasp']:.3f}/grasp), {kept} grasps; "
              f"max |d energy| {row['max_abs_diff_energy']:.2g}", flush=True)
        rows.append(row)
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--hands", nargs="*", default=None, help="default: the config's hands")
    ap.add_argument("--iterations", type=int, default=200)
    ap.add_argument("--penetration-iterations", type=int, default=30)
    ap.add_argument("--maps", type=int, default=None, help="K maps per object (default: the config's contact.maps)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="an optimize setting")
    ap.add_argument("--base", type=Path, help="a checkout of earlier code: also time whole jobs, its and this one's")
    ap.add_argument("--jobs-only", action="store_true", help="with --base: only the whole jobs")
    ap.add_argument("--out", default="results/bench/optimize_shard.json")
    ap.add_argument("--one", help=argparse.SUPPRESS)
    ap.add_argument("--settings", help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    cfg = _default_config()
    workdir = Path(a.out).parent / "optimize_shard"
    workdir.mkdir(parents=True, exist_ok=True)
    maps = a.maps or int(cfg.get("contact", {}).get("maps", 64))
    if a.one:
        print(json.dumps(run_one(a.one, json.loads(a.settings), maps, workdir)))
        return 0
    settings = {**cfg.get("optimize", {}), "device": cfg.get("device", "cpu"),
                "iterations": a.iterations, "penetration_iterations": a.penetration_iterations}
    for kv in a.set:
        key, _, value = kv.partition("=")
        settings[key] = yaml.safe_load(value)
    _shard(cfg, maps, workdir)  # ingest and sample once, outside the timed children

    def describe(r):
        return (f"{r['hand']:<10} {r['objects']} objects x {r['maps']} maps x {r['n_init']} poses, {r['grasps']} kept, "
                f"{r['iterations']} it: before {r['before_cpu_s']:.1f} core-s ({r['before_cpu_s_per_grasp']:.3f}/grasp), "
                f"after {r['after_cpu_s']:.1f} core-s ({r['after_cpu_s_per_grasp']:.3f}/grasp), x{r['speedup']}; "
                f"max |d energy| {r['max_abs_diff']['energy']:.2g}")

    hands = a.hands or list(cfg["hands"])
    if a.base:
        rows = jobs(a.base.resolve(), hands, settings, maps, workdir)
        Path(a.out).with_name(Path(a.out).stem + "_jobs.json").write_text(json.dumps(rows, indent=2))
        if a.jobs_only:
            return 0
    run_per_hand(__file__, hands, ["--settings", json.dumps(settings), "--out", a.out, "--maps", str(maps)], describe, a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
