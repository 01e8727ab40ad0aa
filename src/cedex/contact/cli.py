"""``cedex contact train|sample|evaluate|info|synthetic``: the contact CVAE's commands."""

from __future__ import annotations

import json


def register(sub) -> None:
    p = sub.add_parser("contact", help="the human contact CVAE: train, sample, evaluate")
    cs = p.add_subparsers(dest="contact_cmd", required=True)

    t = cs.add_parser("train", help="train the CVAE on human contact files")
    t.add_argument("--data", nargs="+", required=True, metavar="DIR_OR_FILE",
                   help="human contact files, folders of them (*.h5) or glob patterns")
    t.add_argument("--out", required=True, help="checkpoint to write (.pt); OUT.log, OUT.losses.png, OUT.eval.json beside it")
    t.add_argument("--config", help="YAML file with a 'contact:' mapping (model/train/eval) or the mapping itself")
    t.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override one setting, e.g. --set train.lr=5e-4 --set model.latent_contact=8")
    t.add_argument("--epochs", type=int, help="epochs (default: train.epochs)")
    t.add_argument("--steps", type=int, help="optimiser steps (replaces --epochs)")
    t.add_argument("--log", help="log file (default OUT.log)")
    t.add_argument("--threads", type=int, help="torch CPU threads (default: torch's)")
    t.add_argument("--no-progress", action="store_true")
    t.set_defaults(func=_train)

    s = cs.add_parser("sample", help="sample K contact maps for one object -> results/contacts/{object}.h5")
    s.add_argument("--checkpoint", help="checkpoint (default: the one shipped in the package)")
    s.add_argument("--object", required=True, help="object file (results/objects/{object}.h5)")
    s.add_argument("--out", required=True, help="output contact file; '{object}' is replaced by the object id")
    s.add_argument("-k", type=int, default=64, help="maps to sample (default 64)")
    s.add_argument("--seed", type=int, default=0)
    s.add_argument("--threads", type=int, default=1, help="torch CPU threads (default 1: run jobs in parallel instead)")
    s.set_defaults(func=_sample)

    e = cs.add_parser("evaluate", help="the acceptance numbers of a checkpoint on human contact files")
    e.add_argument("--checkpoint", help="checkpoint (default: the shipped one)")
    e.add_argument("--data", nargs="+", required=True, metavar="DIR_OR_FILE")
    e.add_argument("-k", type=int, help="maps sampled per object (default: the checkpoint's eval.samples)")
    e.add_argument("--json", help="also write the report here")
    e.add_argument("--threads", type=int)
    e.set_defaults(func=_evaluate)

    i = cs.add_parser("info", help="what a checkpoint holds: config, hashes, training data, evaluation")
    i.add_argument("--checkpoint", help="checkpoint (default: the shipped one)")
    i.add_argument("--json", action="store_true")
    i.set_defaults(func=_info)

    y = cs.add_parser("synthetic", help="write constructed human contact files (primitives x capsule patches) for trials")
    y.add_argument("--out", required=True, help="folder for {object}.h5 files")
    y.add_argument("--maps", type=int, default=32, help="maps per object")
    y.add_argument("--n-points", type=int, default=2048)
    y.add_argument("--random-objects", type=int, default=0,
                   help="instead of the 11 built-in primitives, this many random ones (15%% split test)")
    y.add_argument("--seed", type=int, default=0)
    y.set_defaults(func=_synthetic)


def _config(args):
    from ..settings import stage_settings
    from .config import ContactConfig

    return ContactConfig.from_dict(stage_settings("contact", args.config, args.set), args.config)


def _threads(n):
    from ..perturb import set_threads

    set_threads(n)


def _train(args) -> int:
    from .train import train

    _threads(args.threads)
    res = train(args.data, args.out, _config(args), epochs=args.epochs, steps=args.steps,
                progress=not args.no_progress, log_path=args.log)
    ev = res.evaluation
    print(f"{res.checkpoint}  ({res.steps} steps, {res.seconds:.0f} s, {res.steps_per_s:.2f} steps/s)")
    if ev.get("objects"):
        print(f"held-out: reconstruction L1 {ev['recon_l1']:.4f} vs baseline {ev['baseline_l1']:.4f} "
              f"({100 * ev['improvement']:.0f}% below); diversity {ev['diversity']:.3f}; "
              f"part coherence {ev['sample_coherence']:.2f}")
    print(f"log {res.log}  curves {res.plot}  report {res.report}")
    return 0


def _sample(args) -> int:
    from .sample import sample_to_file

    _threads(args.threads)
    print(sample_to_file(args.object, args.out, args.checkpoint, k=args.k, seed=args.seed))
    return 0


def _evaluate(args) -> int:
    from dataclasses import replace

    from ..io.atomic import write_text_atomic
    from .checkpoint import load_checkpoint
    from .data import expand_data_args, load_objects
    from .evaluate import acceptance, evaluate

    _threads(args.threads)
    ck = load_checkpoint(args.checkpoint)
    objs, _ = load_objects(expand_data_args(args.data), ck.config.model)
    ecfg = ck.config.eval if args.k is None else replace(ck.config.eval, samples=args.k)
    rep = evaluate(ck.model, objs, float(ck.stats.get("contact_mean", 0.0)), ecfg, rule=ck.config.sample)
    rep["acceptance"] = acceptance(rep)
    text = json.dumps(rep, indent=2)
    if args.json:
        write_text_atomic(args.json, text)
    print(text)
    return 0


def _info(args) -> int:
    from .checkpoint import load_checkpoint

    ck = load_checkpoint(args.checkpoint)
    info = {
        "path": str(ck.path), "sha256": ck.sha256, "model_hash": ck.model_hash, "data_hash": ck.data_hash,
        "config": ck.config.to_dict(), "stats": ck.stats, "data_files": ck.data_files,
        "evaluation": {k: v for k, v in ck.evaluation.items() if k != "per_object"},
    }
    if args.json:
        print(json.dumps(info, indent=2))
    else:
        print(f"{ck.path}\n  model {ck.model_hash[:16]}  data {ck.data_hash[:16]}  "
              f"{ck.stats.get('parameters', '?')} parameters, {ck.stats.get('steps', '?')} steps")
        print(f"  trained on {len(ck.data_files)} files; evaluation: {json.dumps(info['evaluation'])}")
    return 0


def _synthetic(args) -> int:
    import numpy as np

    from .synthetic import DEFAULT_PRIMITIVES, random_primitive, write_synthetic_dataset

    prims = DEFAULT_PRIMITIVES
    if args.random_objects:
        rng = np.random.default_rng(args.seed)
        n = args.random_objects
        n_test = max(1, round(0.15 * n)) if n > 1 else 0
        prims = tuple(random_primitive(f"syn_{i:03d}", rng, "test" if i >= n - n_test else "train") for i in range(n))
    for p in write_synthetic_dataset(args.out, prims, n_maps=args.maps, n_points=args.n_points, seed=args.seed):
        print(p)
    return 0
