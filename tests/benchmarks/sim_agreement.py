"""Agreement and speed of two physics-test settings on the same optimised grasps, per hand.

For every grasps file of a hand (``{object}.h5`` under ``--grasps``, objects under
``--objects``, e.g. a default run's ``results/grasps/{hand}`` and ``results/objects``),
the full filter computation (``filter_grasps``, one process, ``workers=1``) runs with the
``--old`` settings and then with each ``--new`` setting, back to back per object, so
both see the same machine load. Reported per hand and setting: how many success flags
(reference and strict) agree with the old ones, which grasps flipped, and the CPU
seconds (``time.process_time``) of each -> grasps per second per core.

``--old`` / ``--new`` are comma-separated ``sim`` overrides (``cedex filter --set``
syntax), e.g. ``--old substeps=2,stop_at_threshold=false --new substeps=1``; an empty
string is the default ``sim`` config. ``--cache DIR`` keeps the old results (they are
not timed again then: for sweeps, not for timings).

Usage: python tests/benchmarks/sim_agreement.py --hand allegro --grasps results/grasps/allegro
       --objects results/objects --old "..." --new "..." [--new "..."] [--engine pybullet|mujoco] [--out agreement.json]
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def sim_config(overrides: str):
    """A SimConfig from comma-separated KEY=VALUE overrides ('' -> the defaults)."""
    from cedex.overrides import apply_overrides
    from cedex.sim.protocol import SimConfig

    items = [s for s in overrides.split(",") if s.strip()]
    return SimConfig.from_dict(apply_overrides({}, items, "--old/--new"))


def run(model, record, grasps, cfg, urdfs, engine: str | None = None) -> tuple[np.ndarray, np.ndarray, float, int]:
    """(success (G,), success_strict (G,), CPU s, physics steps) of one setting: the whole filter computation
    (``engine`` None: every engine and protocol timed, pybullet's flags compared), or one engine's
    six-direction test alone (its flags, its time; grasps too deep are simulated too)."""
    from cedex.sim.run import filter_grasps, unit_quats

    c0 = time.process_time()
    if engine is None:
        profiles = filter_grasps(model, record, grasps, cfg, urdfs, workers=1, progress=False).profiles
    else:
        from cedex.sim.parallel import simulate_grasps
        from cedex.sim.world import HandAsset

        hand = HandAsset.from_model(model, urdfs, cfg)
        profiles = simulate_grasps(hand, record, grasps.wrist_pos, unit_quats(grasps), grasps.q, cfg, workers=1,
                                   progress=False, engine=engine)
    cpu = time.process_time() - c0
    ref, strict = profiles["reference"], profiles["strict"]
    return ref.success, strict.success, cpu, int(ref.steps.sum() + strict.steps.sum())


def jittered(grasps, sigma: float, name: str):
    """``grasps`` with every wrist shifted by N(0, sigma^2) per axis (seeded by the object's name); itself at 0."""
    if sigma == 0:
        return grasps
    from dataclasses import replace

    rng = np.random.default_rng(int(hashlib.sha1(name.encode()).hexdigest()[:8], 16))
    return replace(grasps, wrist_pos=grasps.wrist_pos + rng.normal(0.0, sigma, grasps.wrist_pos.shape))


def cached_old(cache: Path | None, key: str, compute):
    """The old setting's result, from ``cache`` when there (its CPU time is then NaN)."""
    if cache is None:
        return compute()
    path = cache / f"{hashlib.sha1(key.encode()).hexdigest()[:16]}.npz"
    if path.exists():
        z = np.load(path)
        return z["s"], z["t"], float("nan"), int(z["steps"])
    s, t, cpu, steps = compute()
    cache.mkdir(parents=True, exist_ok=True)
    np.savez(path, s=s, t=t, steps=steps)
    return s, t, cpu, steps


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--hand", required=True)
    ap.add_argument("--grasps", required=True, help="folder of {object}.h5 grasps files of this hand")
    ap.add_argument("--objects", required=True, help="folder of {object}.h5 object files")
    ap.add_argument("--only", nargs="*", help="these objects only")
    ap.add_argument("--old", default="", help="sim overrides of the current setting")
    ap.add_argument("--new", action="append", default=[], help="sim overrides of a candidate (repeatable)")
    ap.add_argument("--jitter", type=float, default=0.0,
                    help="shift the candidates' wrists by this many m (seeded normal per axis): the old setting's "
                         "own sensitivity, the floor of any agreement")
    ap.add_argument("--engine", choices=["pybullet", "mujoco"], default=None,
                    help="compare and time this engine's six-direction test alone (default: the whole filter, "
                         "pybullet's flags)")
    ap.add_argument("--cache", default=None)
    ap.add_argument("--out", default=None)
    a = ap.parse_args(argv)

    import torch

    torch.set_num_threads(1)
    from cedex.hands.model import HandModel
    from cedex.io.grasps import GraspKeys, read_grasps
    from cedex.objects.record import ObjectRecord
    from cedex.sim.hand_urdf import export_sim_urdfs

    model = HandModel.load(a.hand)
    files = sorted(Path(a.grasps).glob("*.h5"))
    if a.only:
        files = [f for f in files if f.stem in a.only]
    old_cfg, new_cfgs = sim_config(a.old), [sim_config(n) for n in a.new]
    cache = Path(a.cache) if a.cache else None
    rows = {n: {"grasps": 0, "cpu_s": 0.0, "old_cpu_s": 0.0, "old_timed_grasps": 0, "timed_cpu_s": 0.0, "steps": 0, "old_steps": 0,
                "ref_flips": [], "strict_flips": [], "old_ref": 0, "old_strict": 0, "new_ref": 0, "new_strict": 0}
            for n in a.new}
    with tempfile.TemporaryDirectory() as tmp:
        urdfs = export_sim_urdfs(model.tree, tmp, model.name)
        for f in files:
            record = ObjectRecord.load(Path(a.objects) / f.name)
            grasps = read_grasps(f, GraspKeys.of(model, record.object_id))
            key = f"{model.name}|{f.resolve()}|{json.dumps(old_cfg.to_dict(), sort_keys=True)}|{a.engine}"
            s0, t0, c0, n0 = cached_old(cache, key, lambda: run(model, record, grasps, old_cfg, urdfs, a.engine))
            shifted = jittered(grasps, a.jitter, f.stem)
            for name, cfg in zip(a.new, new_cfgs):
                s1, t1, c1, n1 = run(model, record, shifted, cfg, urdfs, a.engine)
                r = rows[name]
                r["grasps"] += grasps.count
                r["cpu_s"] += c1
                if c0 == c0:  # timed (not from the cache)
                    r["old_cpu_s"] += c0
                    r["old_timed_grasps"] += grasps.count
                    r["timed_cpu_s"] += c1
                r["steps"] += n1
                r["old_steps"] += n0
                r["ref_flips"] += [f"{f.stem}:{i}:{'+' if s1[i] else '-'}" for i in np.flatnonzero(s0 != s1)]
                r["strict_flips"] += [f"{f.stem}:{i}:{'+' if t1[i] else '-'}" for i in np.flatnonzero(t0 != t1)]
                for k, v in (("old_ref", s0), ("old_strict", t0), ("new_ref", s1), ("new_strict", t1)):
                    r[k] += int(v.sum())
            print(f"{f.stem}: done", file=sys.stderr, flush=True)
    out = []
    for name, r in rows.items():
        G = r["grasps"]
        r.update(hand=model.name, old=a.old, new=name, jitter_m=a.jitter, engine=a.engine or "filter (pybullet flags)",
                 ref_agreement=round(1 - len(r["ref_flips"]) / G, 4),
                 strict_agreement=round(1 - len(r["strict_flips"]) / G, 4),
                 grasps_per_s_per_core=round(G / r["cpu_s"], 2),
                 old_grasps_per_s_per_core=round(r["old_timed_grasps"] / r["old_cpu_s"], 2) if r["old_cpu_s"] else None,
                 speedup_cpu=round(r["old_cpu_s"] / r["timed_cpu_s"], 2) if r["timed_cpu_s"] else None,
                 cpu_s=round(r["cpu_s"], 1), old_cpu_s=round(r["old_cpu_s"], 1))
        out.append(r)
        print(f"{model.name} {a.engine or 'filter'} [{name}] (wrist jitter {a.jitter:g} m) vs [{a.old}]: {G} grasps; agreement ref {100 * r['ref_agreement']:.1f} % "
              f"strict {100 * r['strict_agreement']:.1f} %; success ref {r['old_ref']}->{r['new_ref']} strict "
              f"{r['old_strict']}->{r['new_strict']}; {r['old_grasps_per_s_per_core']} -> {r['grasps_per_s_per_core']} "
              f"grasps/s/core (CPU {r['old_cpu_s']:.1f} -> {r['cpu_s']:.1f} s, x{r['speedup_cpu']} where both timed); physics steps {r['old_steps']} -> {r['steps']}", flush=True)
    if a.out:
        Path(a.out).write_text(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
