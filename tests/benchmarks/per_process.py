"""The benchmarks' driver: one subprocess per hand, so each hand's peak RSS is its own.

A benchmark script runs itself with ``--one HAND ...`` in the child, which prints one JSON
row as its last line; the parent collects the rows, prints a line per hand and writes them.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Callable, Iterable


def run_per_hand(script: str, hands: Iterable[str], args: list[str], describe: Callable[[dict], str],
                 out: str | Path) -> list[dict]:
    rows = []
    for hand in hands:
        cmd = [sys.executable, script, "--one", hand, *args]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            sys.stderr.write(proc.stderr)
            raise SystemExit(f"{Path(script).name}: the run for {hand} failed (exit {proc.returncode})")
        row = json.loads(proc.stdout.strip().splitlines()[-1])
        rows.append(row)
        print(describe(row), flush=True)
    return write_rows(rows, out)


def write_rows(rows: list[dict], out: str | Path) -> list[dict]:
    """Write a benchmark's rows as JSON to ``out`` (its folder made) and say where."""
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    Path(out).write_text(json.dumps(rows, indent=2))
    print(f"wrote {out}")
    return rows
