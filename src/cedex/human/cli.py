"""``cedex human synthesize|evaluate``: the anthropomorphic hand's grasps as human contact files."""

from __future__ import annotations

import json
import logging


def register(sub) -> None:
    p = sub.add_parser("human", help="synthesise human-hand grasps (the CVAE's training data) and check them")
    hs = p.add_subparsers(dest="human_cmd", required=True)

    s = hs.add_parser("synthesize", help="one object file -> one human contact file of the grasps that held")
    s.add_argument("--object", required=True, help="object file (results/objects/{object}.h5)")
    s.add_argument("--out", required=True, help="human contact file to write (results/human_contacts/{object}.h5)")
    s.add_argument("--config", help="YAML file with a 'human:' mapping (or the mapping itself)")
    s.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override one setting, e.g. --set n_init=16 --set weights.touch=5")
    s.add_argument("--split", choices=("train", "test"), help="the object list's split, recorded in the file")
    s.add_argument("--seed", type=int, help="seed (default: the config's, 0)")
    s.add_argument("--workers", type=int, help="physics-test processes (results do not depend on it)")
    s.add_argument("--threads", type=int, default=1, help="torch CPU threads (default 1)")
    s.add_argument("--report", help="also write the attempt/pass/keep counts here (JSON)")
    s.add_argument("--no-progress", action="store_true")
    s.set_defaults(func=_synthesize)

    e = hs.add_parser("evaluate", help="acceptance numbers of human contact files: pass rate, thumb opposition")
    e.add_argument("files", nargs="+", help="human contact files or folders of them")
    e.add_argument("--json", help="also write the report here")
    e.set_defaults(func=_evaluate)


def _config(args):
    from ..settings import stage_settings
    from .synthesize import SynthesisConfig

    data = stage_settings("human", args.config, args.set, ignore=("seed", "workers"))  # set by the run
    if args.seed is not None:
        data["seed"] = args.seed
    if args.workers is not None:
        data["workers"] = args.workers
    return SynthesisConfig.from_dict(data, args.config)


def _synthesize(args) -> int:
    from ..perturb import set_threads
    from ..io.atomic import write_text_atomic
    from .synthesize import synthesize_to_file

    set_threads(args.threads)
    res = synthesize_to_file(args.object, args.out, _config(args), split=args.split, progress=not args.no_progress)
    if args.report:  # counts only: the report sits among the results, the time goes to the log
        write_text_atomic(args.report, json.dumps(
            {"attempts": res.attempts, "simulated": res.simulated, "passed": res.passed, "kept": res.kept, "failures": res.failures},
            indent=1, sort_keys=True) + "\n")
    logging.getLogger(__name__).info("%s in %.1f s", args.out, res.seconds)
    print(args.out)
    return 0


def _evaluate(args) -> int:
    from ..io.atomic import write_text_atomic
    from .evaluate import evaluate_files

    report = evaluate_files(args.files)
    text = json.dumps(report, indent=1, sort_keys=True)
    if args.json:
        write_text_atomic(args.json, text + "\n")
    t = report["total"]
    print(f"{t['objects']} objects: {t['attempts']} attempts, {t['simulated']} realised their type and were simulated, "
          f"{t['passed']} of them held ({100 * t['pass_rate']:.1f} %), {t['kept']} kept, thumb opposed (>90 deg) in {100 * t['thumb_opposed_fraction']:.1f} % of kept")
    return 0
