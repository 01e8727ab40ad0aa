"""``cedex filter --hand H --grasps G.h5 --object O.h5 --out F.h5``: the physics test of one hand x object."""

from __future__ import annotations


def register(sub) -> None:
    p = sub.add_parser("filter", help="validate grasps in pybullet (six-direction test; MuJoCo beside it with "
                                      "--set engines=[pybullet,mujoco]) and write the filtered file")
    p.add_argument("--hand", required=True, help="built-in hand name or spec file")
    p.add_argument("--grasps", required=True, help="grasps file (results/grasps/{hand}/{object}.h5)")
    p.add_argument("--object", required=True, help="object file (results/objects/{object}.h5)")
    p.add_argument("--out", required=True, help="output filtered file (results/filtered/{hand}/{object}.h5)")
    p.add_argument("--workers", type=int, default=1, help="worker processes (results do not depend on it)")
    p.add_argument("--urdf", help="the hand's URDF from 'cedex hands export-urdf', simulated as one body (default: "
                                  "exported on the fly, one body per finger chain: the same dynamics, faster)")
    p.add_argument("--config", help="YAML file with a 'sim:' mapping (or the mapping itself)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override one setting, e.g. --set solver_iterations=100 --set strict.object_friction=0.8")
    p.add_argument("--trajectory", action="store_true",
                   help="also record the reference run's object pose and joints every control step (trajectory/*)")
    p.add_argument("--no-progress", action="store_true")
    p.set_defaults(func=_run)


def _config(args):
    """(SimConfig, RobustnessConfig) of ``--config`` and ``--set``."""
    from ..settings import stage_settings
    from .robustness import sim_settings

    return sim_settings(stage_settings("sim", args.config, args.set), args.config)


def _run(args) -> int:
    import torch

    from .run import run_filter

    torch.set_num_threads(1)
    config, robustness = _config(args)
    run_filter(args.hand, args.grasps, args.object, args.out, config, workers=args.workers, urdf=args.urdf,
               progress=not args.no_progress, trajectory=args.trajectory, robustness=robustness)
    print(args.out)
    return 0
