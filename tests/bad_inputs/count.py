"""Count the corpus's verdicts per category: ``python -m tests.bad_inputs.count [DIR]``."""

from __future__ import annotations

import sys
import tempfile
from collections import Counter
from pathlib import Path

from .cases import all_cases, run, verdict
from .valid import build

VERDICTS = ("accepted", "traceback", "unnamed", "good")


def main(argv: list[str]) -> int:
    root = Path(argv[0]) if argv else Path(tempfile.mkdtemp(prefix="bad-inputs-"))
    valid = build(root / "valid")
    per: dict[str, Counter] = {}
    for i, case in enumerate(all_cases()):
        tmp = root / f"case{i:03d}"
        tmp.mkdir(parents=True, exist_ok=True)
        bad = case.build(tmp, valid)
        v = verdict(bad, run(bad, tmp))
        per.setdefault(case.category, Counter())[v] += 1
        print(f"{v:9s} {case.id}", flush=True)
    total = Counter()
    print(f"\n{'category':12s} {'cases':>5s} " + " ".join(f"{v:>9s}" for v in VERDICTS))
    for cat, c in per.items():
        total += c
        print(f"{cat:12s} {sum(c.values()):5d} " + " ".join(f"{c[v]:9d}" for v in VERDICTS))
    print(f"{'total':12s} {sum(total.values()):5d} " + " ".join(f"{total[v]:9d}" for v in VERDICTS))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
