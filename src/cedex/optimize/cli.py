"""``cedex optimize --hand H --object O.h5 [O2.h5 ...] --contacts C.h5 [...] --out G.h5 [...]``."""

from __future__ import annotations


def register(sub) -> None:
    p = sub.add_parser("optimize", help="optimise grasps of one hand on one or more objects (batched together)")
    p.add_argument("--hand", required=True, help="built-in hand name or spec file")
    p.add_argument("--object", required=True, nargs="+", help="object files (results/objects/{object}.h5)")
    p.add_argument("--contacts", required=True, nargs="+", help="contact files, one per object (results/contacts/{object}.h5)")
    p.add_argument("--out", required=True, nargs="+", help="output grasps files, one per object")
    p.add_argument("--config", help="YAML file with an 'optimize:' mapping (or the mapping itself)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override one setting, e.g. --set iterations=100 --set weights.spf=0.05")
    p.add_argument("--threads", type=int, default=1, help="torch CPU threads (default 1: run jobs in parallel instead)")
    p.add_argument("--no-progress", action="store_true")
    p.set_defaults(func=_run, parser=p)


def _config(args):
    from ..settings import stage_settings
    from .config import OptimizeConfig

    return OptimizeConfig.from_dict(stage_settings("optimize", args.config, args.set), args.config)


def _run(args) -> int:
    from ..perturb import set_threads
    from .run import run_optimize_many

    if not len(args.object) == len(args.contacts) == len(args.out):
        args.parser.error(f"--object, --contacts and --out need the same number of files, got "
                          f"{len(args.object)}, {len(args.contacts)} and {len(args.out)}")
    set_threads(args.threads)
    run_optimize_many(args.hand, args.object, args.contacts, args.out, _config(args), progress=not args.no_progress)
    print("\n".join(args.out))
    return 0
