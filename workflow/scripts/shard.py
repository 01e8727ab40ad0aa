"""Run one `cedex` stage over the objects of a shard, in one process.

    python shard.py contacts --checkpoint CK.pt -k K --seed S [--threads N] \
        --object O1.h5 O2.h5 --out C1.h5 C2.h5
    python shard.py optimize --hand H --config CFG [--threads N] \
        --object O1.h5 O2.h5 --contacts C1.h5 C2.h5 --out G1.h5 G2.h5
    python shard.py filter --hand H --config CFG [--workers N] [--trajectory F1.h5] \
        --object O1.h5 O2.h5 --grasps G1.h5 G2.h5 --out F1.h5 F2.h5
    python shard.py human --config CFG --seed S [--workers N] \
        --object O1.h5 O2.h5 --out H1.h5 H2.h5 --report R1.json R2.json
    python shard.py manifest --manifest M.json --out F1.h5 F2.h5

With ``--manifest M.json`` (results/shards/{stage}/[{hand}/]{shard}.json, cedex.io.manifest) the
job writes, once every object has finished, the manifest of its outputs: the one file the
workflow declares for the shard. The ``manifest`` stage only writes that manifest (of files
another command wrote: the object ingest).

The i-th object goes with the i-th contacts/grasps file and the i-th output. For contacts,
filter and human each object is exactly one `cedex contact sample` / `cedex filter` /
`cedex human synthesize` call (same arguments, same output file, written atomically); optimize
is one `cedex optimize` call over all the shard's objects, whose contact maps are optimised
together in batches (the config's `batch_poses`), one grasps file per object. The calls go
through `cedex.cli.main` so that the interpreter, torch and the hand model load once per shard
instead of once per object. `--trajectory` lists the outputs whose physics test also records
the object's trajectory.

With ``--cache DIR`` an object that fails does not stop a per-object shard: the others still run,
each finished file is also kept in DIR (cedex.shard_cache) under a key of its command, input bytes
and the cedex source, and the job exits 1 naming the failed objects. Snakemake then deletes the
job's outputs, but the rerun (after the bad input is fixed) restores the finished ones from DIR
instead of computing them again; DIR's entries of a shard go when the whole shard has finished.
(Optimize is one computation over the shard: its readers check every input before it starts.)
"""

from __future__ import annotations

import argparse
import sys
import time


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("stage", choices=("contacts", "optimize", "filter", "human", "manifest"))
    p.add_argument("--hand", help="optimize, filter: built-in hand name or spec file")
    p.add_argument("--config", help="optimize, filter: the stage's settings YAML")
    p.add_argument("--checkpoint", help="contacts: the CVAE checkpoint")
    p.add_argument("-k", type=int, help="contacts: maps per object")
    p.add_argument("--seed", type=int, default=0, help="contacts: the run's seed")
    p.add_argument("--threads", type=int, default=1, help="contacts, optimize: torch threads")
    p.add_argument("--workers", type=int, default=1, help="filter: physics worker processes")
    p.add_argument("--trajectory", nargs="*", default=[], metavar="OUT",
                   help="filter: outputs whose physics test also records the trajectory")
    p.add_argument("--object", nargs="+", default=[], help="object files")
    p.add_argument("--contacts", nargs="+", help="optimize: contact files")
    p.add_argument("--grasps", nargs="+", help="filter: grasps files")
    p.add_argument("--out", nargs="+", required=True, help="output files")
    p.add_argument("--report", nargs="+", help="human: the attempt/pass/keep counts of each object (JSON)")
    p.add_argument("--cache", help="folder that keeps finished objects across a failed job (cedex.shard_cache)")
    p.add_argument("--manifest", help="the shard's manifest, written once every output exists (cedex.io.manifest)")
    args = p.parse_args(argv)

    if args.stage == "manifest":
        if not args.manifest:
            p.error("manifest: --manifest is required")
        return _write_manifest(args.manifest, args.out)
    if not args.object:
        p.error(f"{args.stage}: --object is required")

    if args.stage == "contacts":
        if not (args.checkpoint and args.k):
            p.error("contacts: --checkpoint and -k are required")
        second = args.object
    elif args.stage == "human":
        if not (args.config and args.report and len(args.report) == len(args.out)):
            p.error("human: --config and one --report per output are required")
        second = args.object
    else:
        if not (args.hand and args.config):
            p.error(f"{args.stage}: --hand and --config are required")
        second = args.contacts if args.stage == "optimize" else args.grasps
    if not second or not len(args.object) == len(second) == len(args.out):
        p.error(f"{args.stage}: --object, --{'contacts' if args.stage == 'optimize' else 'grasps'} "
                "and --out need the same number of files")

    from pathlib import Path

    from cedex.cli import main as cedex
    from cedex.shard_cache import ShardCache, entry_key

    if args.stage == "optimize":
        rc = _call(cedex, ["optimize", "--hand", args.hand, "--object", *args.object, "--contacts", *second,
                           "--out", *args.out, "--config", args.config, "--threads", str(args.threads),
                           "--no-progress"], "1/1", f"{len(args.out)} grasps files")
        return rc or _write_manifest(args.manifest, args.out)
    cache = ShardCache(args.cache) if args.cache else None
    keys, failed = [], []
    n = len(args.out)
    for i, (obj, src, out) in enumerate(zip(args.object, second, args.out)):
        if args.stage == "contacts":
            cmd = ["contact", "sample", "--checkpoint", args.checkpoint, "--object", obj, "--out", out,
                   "-k", str(args.k), "--seed", str(args.seed), "--threads", str(args.threads)]
        elif args.stage == "human":
            cmd = ["human", "synthesize", "--object", obj, "--out", out, "--config", args.config, "--split", "train",
                   "--seed", str(args.seed), "--workers", str(args.workers), "--threads", str(args.threads),
                   "--report", args.report[i], "--no-progress"]
        else:
            cmd = ["filter", "--hand", args.hand, "--grasps", src, "--object", obj, "--out", out,
                   "--config", args.config, "--workers", str(args.workers), "--no-progress"]
            if out in args.trajectory:
                cmd.append("--trajectory")
        if cache is None:
            rc = _call(cedex, cmd, f"{i + 1}/{n}", out)
        else:
            outs = [out, args.report[i]] if args.stage == "human" else [out]
            key = entry_key(cmd, [a for a in cmd if a not in outs and Path(a).is_file()])
            keys.append(key)
            if cache.restore(key, outs):
                print(f"[{i + 1}/{n}] {out}: restored from {cache.folder} (finished by a failed run)", flush=True)
                continue
            rc = _call(cedex, cmd, f"{i + 1}/{n}", out)
            if rc == 0:
                cache.keep(key, outs)
        if rc:
            if cache is None:
                return rc
            failed.append(out)
    if failed:
        print(f"{len(failed)} of {n} objects failed ({', '.join(failed)}); the {n - len(failed)} finished ones are kept "
              f"in {args.cache} for the rerun", file=sys.stderr, flush=True)
        return 1
    if cache is not None:
        cache.forget(keys)
    return _write_manifest(args.manifest, [*args.out, *(args.report or [])])


def _write_manifest(path: str | None, files: list[str]) -> int:
    """The shard's manifest of ``files`` (none without ``--manifest``); its stage and shard are
    read from its path, ``.../shards/{stage}/[{hand}/]{shard}.json``."""
    if not path:
        return 0
    from pathlib import Path

    from cedex.errors import CedexError
    from cedex.io.manifest import write_manifest

    parts = Path(path).parts
    stage = parts[len(parts) - 1 - parts[::-1].index("shards") + 1] if "shards" in parts else "?"
    try:
        write_manifest(path, files, stage=stage, shard=Path(path).stem)
    except CedexError as e:
        print(f"error: {e}", file=sys.stderr, flush=True)
        return 1
    print(f"manifest {path}: {len(files)} files", flush=True)
    return 0


def _call(cedex, cmd: list[str], step: str, what: str) -> int:
    """One `cedex` command, logged with its exit status and wall time."""
    t0 = time.perf_counter()
    print(f"[{step}] cedex {' '.join(cmd)}", flush=True)
    rc = cedex(cmd)
    print(f"[{step}] {what}: exit {rc}, {time.perf_counter() - t0:.1f} s", flush=True)
    return rc


if __name__ == "__main__":
    sys.exit(main())
