"""``cedex stats hand`` (one hand's filtered files -> results/stats/{hand}.json) and
``cedex stats summary`` (hand stats -> results/stats/summary.json and PNG plots)."""

from __future__ import annotations


def register(sub) -> None:
    p = sub.add_parser("stats", help="statistics of filtered grasps: per hand, summary, plots")
    p.set_defaults(func=lambda a: p.print_help())
    ssub = p.add_subparsers(dest="stats_cmd")

    h = ssub.add_parser("hand", help="one hand's stats JSON from its filtered files")
    h.add_argument("--hand", required=True, help="hand name (recorded in the JSON)")
    h.add_argument("--out", required=True, help="output JSON (results/stats/{hand}.json)")
    h.add_argument("--ddof", type=int, default=1, help="delta degrees of freedom of the diversity std (default 1: sample std)")
    h.add_argument("filtered", nargs="+",
                   help="filtered files (results/filtered/{hand}/*.h5), or the shard manifests that list them "
                        "(results/shards/filtered/{hand}/*.json)")
    h.set_defaults(func=_hand)

    s = ssub.add_parser("summary", help="summary over hands, and plots")
    s.add_argument("--out", required=True, help="output JSON (results/stats/summary.json)")
    s.add_argument("--plots", default=None, help="folder for the PNG plots (default: beside --out)")
    s.add_argument("--no-plots", action="store_true")
    s.add_argument("hand_stats", nargs="+", help="hand stats JSON files (results/stats/{hand}.json)")
    s.set_defaults(func=_summary)


def _hand(args) -> int:
    from ..io.manifest import expand_manifests
    from .hand import write_hand_stats

    write_hand_stats(args.hand, expand_manifests(args.filtered), args.out, ddof=args.ddof)
    print(args.out)
    return 0


def _summary(args) -> int:
    from pathlib import Path

    from .summary import write_summary

    plots = None if args.no_plots else (args.plots or str(Path(args.out).parent))
    write_summary(args.hand_stats, args.out, plots)
    print(args.out)
    return 0
