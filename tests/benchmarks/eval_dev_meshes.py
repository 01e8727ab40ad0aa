"""Benchmark: reference success per hand on real-world object meshes (issue 13, section 3).

The meshes are evaluation data only (../shared/assets/objects/dev: GraspXL's, not this project's;
never train or tune on them): this script writes an object list naming them where they lie (every
row split ``test``) and a config beside it under ``--results``, runs the workflow's stages up to
the per-hand statistics (`snakemake --cores C --configfile CFG -- <stats targets>`, resumable:
rerun the same command after a stop), and prints reference / strict success and the failure
reasons per hand, written to ``RESULTS/dev_eval.json``.

Usage: python tests/benchmarks/eval_dev_meshes.py [--dev-dir ../shared/assets/objects/dev]
           [--results results/dev_eval] [--limit N] [--cores 2] [--hands barrett allegro shadow robotiq3f]
           [--configfile extra.yaml ...] [--dry-run]
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
from pathlib import Path


def write_inputs(dev_dir: Path, results: Path, limit: int | None, hands: list[str]) -> tuple[Path, list[str]]:
    meshes = sorted(p for p in dev_dir.iterdir() if p.suffix.lower() in (".obj", ".stl", ".ply", ".off", ".glb"))
    if limit:
        meshes = meshes[:limit]
    if not meshes:
        sys.exit(f"{dev_dir}: no mesh files")
    results.mkdir(parents=True, exist_ok=True)
    rows = ["object_id\tpath\tunit\tsplit\tnote"]
    ids = []
    for m in meshes:
        oid = "dev_" + re.sub(r"[^A-Za-z0-9_.-]", "_", m.stem)[:48]
        ids.append(oid)
        rows.append(f"{oid}\t{m.resolve()}\tm\ttest\tevaluation only ({m.parent.name}/{m.name})")
    objects = results / "objects.tsv"
    objects.write_text("\n".join(rows) + "\n")
    cfg = results / "config.yaml"
    cfg.write_text(
        "# written by tests/benchmarks/eval_dev_meshes.py: the default run's settings on evaluation meshes\n"
        f"results: {results}\nobjects: {objects}\nhands: [{', '.join(hands)}]\n"
    )
    return cfg, ids


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--dev-dir", type=Path, default=Path("../shared/assets/objects/dev"))
    p.add_argument("--results", type=Path, default=Path("results/dev_eval"))
    p.add_argument("--limit", type=int, default=None, help="the first N meshes (sorted by name)")
    p.add_argument("--cores", type=int, default=2)
    p.add_argument("--hands", nargs="+", default=["barrett", "allegro", "shadow", "robotiq3f"])
    p.add_argument("--configfile", nargs="*", default=[], help="more config files, after the generated one")
    p.add_argument("--dry-run", action="store_true")
    args = p.parse_args()
    cfg, ids = write_inputs(args.dev_dir, args.results, args.limit, args.hands)
    targets = [str(args.results / "stats" / f"{h}.json") for h in args.hands]
    cmd = ["snakemake", "--cores", str(args.cores), "--configfile", str(cfg), *args.configfile,
           *(["-n"] if args.dry_run else []), "--", *targets]
    print(" ".join(cmd), flush=True)
    subprocess.run(cmd, check=True)
    if args.dry_run:
        return
    out = {"meshes": len(ids), "dev_dir": str(args.dev_dir), "hands": {}}
    print(f"{len(ids)} meshes of {args.dev_dir} (reference / strict success, failure reasons)")
    for h, t in zip(args.hands, targets):
        s = json.loads(Path(t).read_text())
        out["hands"][h] = {k: s[k] for k in ("n_grasps", "success_rate", "success_rate_strict", "failure_reasons")}
        print(f"  {h:10s} {s['n_grasps']:5d} grasps  {100 * s['success_rate']:5.1f} %  "
              f"{100 * s['success_rate_strict']:5.1f} %  {s['failure_reasons']}")
    (args.results / "dev_eval.json").write_text(json.dumps(out, indent=1, sort_keys=True) + "\n")


if __name__ == "__main__":
    main()
