"""``cedex config check``: a run config checked as the workflow checks it, before a run.

Snakemake parses ``--configfile`` files itself, before the workflow loads, and reports a YAML
error there without the file or the line; this command names both (and runs the schema and the
stages' checks across fields, as a dry run would).
"""

from __future__ import annotations

from pathlib import Path

DEFAULT_CONFIG = Path("config/config.yaml")


def register(sub) -> None:
    p = sub.add_parser("config", help="check a workflow config")
    ps = p.add_subparsers(dest="config_cmd", required=True)
    c = ps.add_parser("check", help="check config files as the workflow would merge them; exit 1 when wrong")
    c.add_argument("files", nargs="*", type=Path, help="--configfile files, lowest precedence first")
    c.add_argument("--no-default", action="store_true",
                   help=f"do not start from {DEFAULT_CONFIG} (read by the Snakefile when it exists)")
    c.set_defaults(func=_check)


def _check(args) -> int:
    from .settings import check_run_files

    files = list(args.files)
    if not args.no_default and DEFAULT_CONFIG.is_file() and DEFAULT_CONFIG.resolve() not in [f.resolve() for f in files]:
        files.insert(0, DEFAULT_CONFIG)
    if not files:
        print(f"no config file given and no {DEFAULT_CONFIG} here")
        return 1
    check_run_files(files)
    print(f"OK: {', '.join(map(str, files))}")
    return 0
