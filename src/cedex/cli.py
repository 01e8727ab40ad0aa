"""The ``cedex`` command line. Each concept registers its own sub-commands."""

from __future__ import annotations

import argparse
import logging
import sys

from .errors import CedexError

_GROUPS = ("cedex.hands.cli", "cedex.objects.cli", "cedex.optimize.cli", "cedex.dataset.cli", "cedex.audit.cli",
           "cedex.sim.cli", "cedex.stats.cli", "cedex.contact.cli", "cedex.human.cli",
           "cedex.settings_cli")


def build_parser() -> argparse.ArgumentParser:
    import importlib

    parser = argparse.ArgumentParser(prog="cedex", description=__doc__)
    parser.add_argument("-v", "--verbose", action="store_true", help="log at DEBUG level")
    sub = parser.add_subparsers(dest="group", required=True)
    for mod in _GROUPS:
        importlib.import_module(mod).register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    logging.basicConfig(
        level=logging.DEBUG if args.verbose else logging.INFO,
        format="%(asctime)s %(levelname)s %(name)s: %(message)s",
    )
    try:
        rc = args.func(args)
    except CedexError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    return int(rc or 0)


if __name__ == "__main__":
    sys.exit(main())
