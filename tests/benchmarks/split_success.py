"""Success per hand on one split of a finished run: the table that settings are chosen by.

Settings are tuned on the train objects and the test objects are read once at the end, so a
run's overall numbers (``results/stats``) are not the ones to choose by. This reads the run's
filtered files (``{results}/filtered/{hand}/{object}.h5``) of the objects of one split of the
object list and prints, per hand: grasps, the share held in pybullet's reference and strict
profiles, the ``no_contact`` failures and the diversity of the held grasps (the stats stage's
pooled number, :func:`cedex.stats.hand.hand_stats`, over this split's objects only); then the
mean over hands.

Usage: python tests/benchmarks/split_success.py RESULTS [RESULTS ...] [--split train]
       [--objects config/objects.tsv] [--hands barrett allegro shadow robotiq3f] [--out table.json]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from cedex.objects.object_list import read_object_list
from cedex.stats.hand import hand_stats


def split_success(results: Path, object_ids: list[str], hands: list[str]) -> dict:
    """{hand: {grasps, held, held_strict, no_contact, objects, diversity}} over ``object_ids``
    (those with a filtered file), from the stats stage's own per-hand numbers (``hand_stats``);
    zeros and diversity None for a hand without one."""
    out = {}
    for hand in hands:
        paths = [p for p in (results / "filtered" / hand / f"{oid}.h5" for oid in object_ids) if p.exists()]
        if not paths:
            out[hand] = {"grasps": 0, "held": 0, "held_strict": 0, "no_contact": 0, "objects": 0, "diversity": None}
            continue
        st = hand_stats(hand, paths)
        out[hand] = {"grasps": st["n_grasps"], "held": st["n_success"], "held_strict": st["n_success_strict"],
                     "no_contact": st["failure_reasons"].get("no_contact", 0), "objects": st["n_objects"],
                     "diversity": st["diversity"]["all"]}
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("results", nargs="+", type=Path)
    p.add_argument("--split", default="train")
    p.add_argument("--objects", type=Path, default=Path("config/objects.tsv"))
    p.add_argument("--hands", nargs="+", default=["barrett", "allegro", "shadow", "robotiq3f"])
    p.add_argument("--out", type=Path)
    a = p.parse_args(argv)
    ids = [e.object_id for e in read_object_list(a.objects, check_files=False) if e.split == a.split]
    report = {}
    for res in a.results:
        table = split_success(res, ids, a.hands)
        report[str(res)] = table
        print(f"{res} ({a.split}: {len(ids)} objects)")
        rates = []
        for hand, r in table.items():
            if r["grasps"] == 0:
                print(f"  {hand:10s} no filtered files")
                continue
            ref, strict = 100 * r["held"] / r["grasps"], 100 * r["held_strict"] / r["grasps"]
            rates.append((ref, strict, r["diversity"]))
            print(f"  {hand:10s} {r['grasps']:5d} grasps  hold {ref:5.1f} %  strict {strict:5.1f} %  "
                  f"no_contact {r['no_contact']}  diversity {r['diversity']:.3f}")
        if rates:
            n = len(rates)
            print(f"  mean over hands: hold {sum(x[0] for x in rates) / n:.1f} %, "
                  f"strict {sum(x[1] for x in rates) / n:.1f} %, diversity {sum(x[2] for x in rates) / n:.3f}")
    if a.out:
        a.out.parent.mkdir(parents=True, exist_ok=True)
        a.out.write_text(json.dumps(report, indent=2, sort_keys=True))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
