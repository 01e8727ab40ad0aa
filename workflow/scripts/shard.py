"""Run one `cedex` stage over the objects of a shard, in one process.

    python shard.py contacts --checkpoint CK.pt -k K --seed S [--threads N] \
        --object O1.h5 O2.h5 --out C1.h5 C2.h5
    python shard.py optimize --hand H --config CFG [--threads N] \
        --object O1.h5 O2.h5 --contacts C1.h5 C2.h5 --out G1.h5 G2.h5
    python shard.py filter --hand H --config CFG [--workers N] [--trajectory F1.h5] \
        --object O1.h5 O2.h5 --grasps G1.h5 G2.h5 --out F1.h5 F2.h5

The i-th object goes with the i-th contacts/grasps file and the i-th output. For contacts and
filter each object is exactly one `cedex contact sample` / `cedex filter` call (same arguments,
same output file, written atomically); optimize is one `cedex optimize` call over all the
shard's objects, whose contact maps are optimised together in batches (the config's
`batch_poses`), one grasps file per object. The calls go through `cedex.cli.main` so that the
interpreter, torch and the hand model load once per shard instead of once per object.
`--trajectory` lists the outputs whose physics test also records the object's trajectory.
"""

from __future__ import annotations

import argparse
import sys
import time


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("stage", choices=("contacts", "optimize", "filter"))
    p.add_argument("--hand", help="optimize, filter: built-in hand name or spec file")
    p.add_argument("--config", help="optimize, filter: the stage's settings YAML")
    p.add_argument("--checkpoint", help="contacts: the CVAE checkpoint")
    p.add_argument("-k", type=int, help="contacts: maps per object")
    p.add_argument("--seed", type=int, default=0, help="contacts: the run's seed")
    p.add_argument("--threads", type=int, default=1, help="contacts, optimize: torch threads")
    p.add_argument("--workers", type=int, default=1, help="filter: physics worker processes")
    p.add_argument("--trajectory", nargs="*", default=[], metavar="OUT",
                   help="filter: outputs whose physics test also records the trajectory")
    p.add_argument("--object", nargs="+", required=True, help="object files")
    p.add_argument("--contacts", nargs="+", help="optimize: contact files")
    p.add_argument("--grasps", nargs="+", help="filter: grasps files")
    p.add_argument("--out", nargs="+", required=True, help="output files")
    args = p.parse_args(argv)

    if args.stage == "contacts":
        if not (args.checkpoint and args.k):
            p.error("contacts: --checkpoint and -k are required")
        second = args.object
    else:
        if not (args.hand and args.config):
            p.error(f"{args.stage}: --hand and --config are required")
        second = args.contacts if args.stage == "optimize" else args.grasps
    if not second or not len(args.object) == len(second) == len(args.out):
        p.error(f"{args.stage}: --object, --{'contacts' if args.stage == 'optimize' else 'grasps'} "
                "and --out need the same number of files")

    from cedex.cli import main as cedex

    if args.stage == "optimize":
        return _call(cedex, ["optimize", "--hand", args.hand, "--object", *args.object, "--contacts", *second,
                             "--out", *args.out, "--config", args.config, "--threads", str(args.threads),
                             "--no-progress"], "1/1", f"{len(args.out)} grasps files")
    n = len(args.out)
    for i, (obj, src, out) in enumerate(zip(args.object, second, args.out)):
        if args.stage == "contacts":
            cmd = ["contact", "sample", "--checkpoint", args.checkpoint, "--object", obj, "--out", out,
                   "-k", str(args.k), "--seed", str(args.seed), "--threads", str(args.threads)]
        else:
            cmd = ["filter", "--hand", args.hand, "--grasps", src, "--object", obj, "--out", out,
                   "--config", args.config, "--workers", str(args.workers), "--no-progress"]
            if out in args.trajectory:
                cmd.append("--trajectory")
        rc = _call(cedex, cmd, f"{i + 1}/{n}", out)
        if rc:
            return rc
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
