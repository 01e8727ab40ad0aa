"""``cedex hands list | show | check | export-urdf | primitivize | onboard``."""

from __future__ import annotations

import json
import sys


def register(sub) -> None:
    p = sub.add_parser("hands", help="hand specs and models")
    hs = p.add_subparsers(dest="hands_cmd", required=True)

    q = hs.add_parser("list", help="built-in hands, one name per line")
    q.set_defaults(func=_list)

    q = hs.add_parser("show", help="DOF, joints and limits, parts, human-to-robot mapping")
    q.add_argument("name", help="built-in hand name or spec file")
    q.add_argument("--json", action="store_true", help="machine-readable output")
    q.set_defaults(func=_show)

    q = hs.add_parser("check", help="validate a hand spec and its model; exit 1 when wrong")
    q.add_argument("spec", help="spec file (or built-in name)")
    q.set_defaults(func=_check)

    q = hs.add_parser("export-urdf", help="write DIR/NAME.urdf (and meshes): the model the simulator uses")
    q.add_argument("name", help="built-in hand name or spec file")
    q.add_argument("dir", help="output folder")
    q.add_argument("--density", type=float, default=1000.0, help="link density for inertials, kg/m^3")
    q.set_defaults(func=_export)

    q = hs.add_parser("primitivize", help="write a built-in spec with primitive shapes fitted to a mesh model")
    q.add_argument("spec", help="spec file whose model is a URDF or MJCF")
    q.add_argument("out", help="output spec file")
    q.add_argument("--name", help="name of the new hand (default: the spec's)")
    q.set_defaults(func=_primitivize)

    q = hs.add_parser("onboard", help="derive a commented hand spec (and its validation report) from a URDF or MJCF")
    q.add_argument("model", help="URDF (.urdf) or MJCF (.xml) file of the hand")
    q.add_argument("--out", required=True, help="spec file to write (the report goes beside it: SPEC.report.md)")
    q.add_argument("--wrist-link", help="the palm link (default: the first link with two or more moving chains)")
    q.add_argument("--thumb", help="a link or joint of the thumb's chain (default: the chain that opposes the others)")
    q.add_argument("--name", help="hand name (default: from the model file name)")
    q.add_argument("--no-report", action="store_true", help="write the spec only")
    q.add_argument("--primitives", action="store_true",
                   help="replace the model's collision meshes by fitted boxes and capsules (cedex hands primitivize); "
                        "the mesh spec is kept beside it as SPEC.mesh.yaml")
    q.add_argument("--grasp-check", action="store_true",
                   help="the report also runs the method on a sphere and a cube and gives the share of grasps that hold "
                        "(minutes on a CPU core)")
    q.set_defaults(func=_onboard)


def _list(args) -> int:
    from .registry import builtin_names

    for n in builtin_names():
        print(n)
    return 0


def _show(args) -> int:
    from .model import HandModel

    info = HandModel.load(args.name).describe()
    if args.json:
        json.dump(info, sys.stdout, indent=2)
        print()
        return 0
    print(f"{info['name']}: {info['description']}")
    print(f"  spec: {info['spec']}")
    print(f"  model: {info['model']}   wrist link: {info['wrist_link']}")
    print(f"  DOF: {info['dof']}   links: {len(info['links'])}   surface points: {info['surface_points']}"
          f"   keypoints: {info['keypoints']}")
    print("  joints (lower, upper) rad:")
    for j in info["joints"]:
        print(f"    {j['name']:<28} {j['lower']:+.4f} {j['upper']:+.4f}  closing {j['closing']:+d}")
    for c in info["coupled_joints"]:
        print(f"    {c['joint']:<28} = {c['multiplier']:.6g} * {c['leader']} + {c['offset']:.6g}")
    for n, v in info["locked_joints"].items():
        print(f"    {n:<28} locked at {v:+.4f}")
    print("  parts (links <- human parts):")
    for p in info["parts"]:
        print(f"    {p['name']:<22} {', '.join(p['links'])}  <-  {', '.join(p['human']) or '-'}")
    dropped = [h for h, r in info["human_to_robot"].items() if r is None]
    if dropped:
        print(f"  human parts with no robot part: {', '.join(dropped)}")
    return 0


def _check(args) -> int:
    from ..errors import CedexError
    from .model import HandModel
    from .registry import load_spec

    try:
        spec = load_spec(args.spec)
        model = HandModel(spec)
    except CedexError as e:
        print(f"{args.spec}: INVALID\n  {e}", file=sys.stderr)
        return 1
    dropped = [h for h, r in spec.human_to_robot().items() if r is None]
    print(f"{spec.file}: OK ({model.name}: {model.dof} DOF, {len(model.link_names)} links, "
          f"{len(model.part_names)} parts, {model.surface_local.shape[0]} surface points)")
    if dropped:
        print(f"  note: human parts with no robot part (their contact is dropped): {', '.join(dropped)}")
    return 0


def _export(args) -> int:
    from .export import export_urdf

    path = export_urdf(args.name, args.dir, density=args.density)
    print(path)
    return 0


def _primitivize(args) -> int:
    from .primitivize import dump_spec, primitivize_spec
    from .registry import load_spec

    spec = load_spec(args.spec)
    data, fits = primitivize_spec(spec, args.name)
    header = (
        f"# Generated by `cedex hands primitivize` from {spec.file.name}"
        f" ({spec.model_path.name if spec.model_path else 'built-in'}).\n"
        "# Kinematics copied exactly; each mesh replaced by the best-overlapping box or capsule.\n"
    )
    dump_spec(data, args.out, header)
    for k, v in fits.items():
        print(f"{k:<40} IoU {v:.3f}")
    print(args.out)
    return 0


def _onboard(args) -> int:
    from ..errors import CedexError
    from .onboard import onboard
    from .onboard_spec import write_spec

    try:
        ob = onboard(args.model, wrist_link=args.wrist_link, thumb=args.thumb)
        if args.primitives:
            from pathlib import Path

            from .onboard_spec import spec_name, write_primitive_spec

            out = Path(args.out)
            name = args.name or spec_name(out)  # both files name the hand after OUT
            mesh = write_spec(ob, out.with_name(out.stem + ".mesh.yaml"), name)
            fits = write_primitive_spec(mesh, out, name)
            print(f"{mesh} (the model's meshes); {len(fits)} meshes fitted with primitives in {out}")
        else:
            out = write_spec(ob, args.out, args.name)
    except CedexError as e:
        print(f"{args.model}: cannot onboard\n  {e}", file=sys.stderr)
        return 1
    print(out)
    if not args.no_report:
        from .grasp_check import GraspCheckSettings
        from .onboard_report import write_report

        print(write_report(out, grasp_check=GraspCheckSettings() if args.grasp_check else None))
    return 0
