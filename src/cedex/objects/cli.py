"""``cedex objects ...``: ingest meshes into ``results/objects/{object}.h5`` files."""

from __future__ import annotations

import argparse
import logging
import sys

log = logging.getLogger(__name__)


def register(sub) -> None:
    p = sub.add_parser("objects", help="object ingest: meshes -> points, SDF, mass, collision model")
    p.set_defaults(func=lambda a: p.print_help())
    osub = p.add_subparsers(dest="objects_cmd")

    pp = osub.add_parser("prepare", help="ingest one mesh into an object file")
    pp.add_argument("mesh", help="mesh file (obj, stl, ply, off, glb), builtin:NAME or pybullet_data:REL")
    pp.add_argument("out", help="output .h5")
    _ingest_args(pp)
    pp.add_argument("--unit", default="m", choices=("m", "cm", "mm"), help="unit of the mesh file")
    pp.add_argument("--scale", type=float, default=1.0, help="extra scale factor applied after the unit")
    pp.add_argument("--object-id", default=None, help="id recorded in the file (default: the file stem)")
    pp.set_defaults(func=_cmd_prepare)

    ld = osub.add_parser("list-defaults", help="print the embedded default object set")
    ld.set_defaults(func=_cmd_list_defaults)

    wd = osub.add_parser("write-default-list", help="write the default object list TSV")
    wd.add_argument("out", help="output .tsv")
    wd.set_defaults(func=_cmd_write_default_list)

    wp = osub.add_parser("write-prior-list", help="write the contact prior's training object list TSV "
                         "(default-list train objects, pybullet_data random_urdfs, random primitives)")
    wp.add_argument("out", help="output .tsv")
    wp.add_argument("--random-urdfs", type=int, default=180, help="pybullet_data random_urdfs objects (180)")
    wp.add_argument("--primitives", type=int, default=100, help="random primitives (100)")
    wp.add_argument("--seed", type=int, default=0)
    wp.add_argument("--no-default-train", action="store_true", help="leave out the default list's train objects")
    wp.set_defaults(func=_cmd_write_prior_list)

    cl = osub.add_parser("check-list", help="validate an object list TSV (exit 1 on errors)")
    cl.add_argument("list", help="object list .tsv")
    cl.set_defaults(func=_cmd_check_list)

    pl = osub.add_parser("prepare-list", help="ingest every object of a list (skips files already there)")
    pl.add_argument("list", help="object list .tsv")
    pl.add_argument("outdir", help="folder for {object_id}.h5")
    pl.add_argument("--only", nargs="+", default=None, metavar="ID", help="only these object ids")
    pl.add_argument("--force", action="store_true", help="redo objects whose file exists")
    _ingest_args(pl)
    pl.set_defaults(func=_cmd_prepare_list)


def _ingest_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--n-points", type=int, default=None, help="surface points (default 2048)")
    p.add_argument("--sdf-resolution", type=int, default=None, help="SDF grid size R (default 64)")
    p.add_argument("--density", type=float, default=None, help="kg/m^3 (default 500)")
    p.add_argument("--seed", type=int, default=None, help="global seed (default 0)")
    p.add_argument("--collision", choices=("auto", "coacd", "voxel", "voxel_fit", "split", "hull"), default=None,
                   help="convex decomposition: auto (default: CoACD for closed meshes, voxels for thin shells)")


def _config(args):
    from dataclasses import replace

    from .prepare import IngestConfig

    cfg = IngestConfig()
    kw = {}
    if args.n_points is not None:
        kw["n_points"] = args.n_points
    if args.sdf_resolution is not None:
        kw["sdf_resolution"] = args.sdf_resolution
    if args.density is not None:
        kw["density"] = args.density
    if args.seed is not None:
        kw["seed"] = args.seed
    if args.collision is not None:
        kw["collision"] = replace(cfg.collision, method=args.collision)
    return replace(cfg, **kw)


def _cmd_prepare(args) -> int:
    from .prepare import prepare_object

    rec = prepare_object(args.mesh, args.out, object_id=args.object_id, unit=args.unit, scale=args.scale,
                         config=_config(args))
    print(f"{rec.object_id}: {rec.watertight_method}, volume {rec.volume * 1e6:.1f} cm^3, mass {rec.mass * 1e3:.1f} g, "
          f"{rec.collision.n_parts} convex parts ({rec.collision.method}) -> {args.out}")
    return 0


def _cmd_list_defaults(args) -> int:
    from .defaults import default_objects, default_split

    objs = default_objects()
    split = default_split([o.object_id for o in objs])
    for o in objs:
        print(f"{o.object_id}\t{o.path}\t{o.unit}\t{o.scale:g}\t{split[o.object_id]}")
    return 0


def _cmd_write_default_list(args) -> int:
    from .defaults import write_default_object_list

    path = write_default_object_list(args.out)
    print(path)
    return 0


def _cmd_write_prior_list(args) -> int:
    from .prior_list import write_prior_list

    path = write_prior_list(args.out, n_random_urdfs=args.random_urdfs, n_primitives=args.primitives,
                            seed=args.seed, include_default_train=not args.no_default_train)
    print(path)
    return 0


def _cmd_check_list(args) -> int:
    from .object_list import check_object_list

    errors = check_object_list(args.list)
    for e in errors:
        print(f"error: {e}", file=sys.stderr)
    if errors:
        return 1
    print(f"{args.list}: ok")
    return 0


def _cmd_prepare_list(args) -> int:
    from pathlib import Path

    from tqdm import tqdm

    from ..errors import InputError
    from ..io.schema import validate_object_file
    from .object_list import read_object_list
    from .prepare import prepare_entry

    entries = read_object_list(args.list)
    if args.only:
        known = {e.object_id for e in entries}
        unknown = [o for o in args.only if o not in known]
        if unknown:
            raise InputError(args.list, "--only", "object ids of the list", ", ".join(unknown))
        entries = [e for e in entries if e.object_id in set(args.only)]
    cfg = _config(args)
    outdir = Path(args.outdir)
    done = skipped = 0
    for e in tqdm(entries, desc="objects", unit="obj"):
        out = outdir / f"{e.object_id}.h5"
        if out.exists() and not args.force:
            try:
                validate_object_file(out)
                skipped += 1
                continue
            except InputError as err:
                log.warning("redoing %s: %s", out, err)
        prepare_entry(e, outdir, cfg)
        done += 1
    print(f"{done} prepared, {skipped} already there -> {outdir}")
    return 0
