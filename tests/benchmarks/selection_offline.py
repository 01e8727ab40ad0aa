"""Benchmark: the selection rules judged on every candidate's physics test.

Input: filtered files whose optimiser kept every candidate (``--set top_k=<n_init>`` with
``selection: quality``, so the file holds every grasp's pre-simulation tests under
``quality/*``, ``untouched_parts`` included). For each hand it reports how often candidates
that pass the mapped-part rule (every mapped part within ``selection_contact_distance`` of the
object) hold and fail with ``no_contact``, against those that do not, and the success of the
``--top-k`` grasps per map each selection would have kept (``{rule}_kept_success`` in the reference
profile, ``{rule}_kept_success_strict`` in the strict one):

- ``energy``: the lowest energies (the paper's rule);
- ``depth_then_energy``: deeper than ``selection_max_penetration`` last, then the energy;
- ``quality_without_step``: the quality order without the mapped-part level and without the
  penetration step (links in contact alone as the contact score);
- ``quality_without_rule``: the quality order without the mapped-part level (the default,
  ``selection_mapped_parts: false``);
- ``quality``: the quality order with it;
- ``pooled``: ``quality_without_rule`` with ``selection_pool: object`` (a map with fewer than
  ``--top-k`` passing candidates fills its rest from the object's other maps' passing ones).

``--friction`` judges force closure at another friction, from the recorded closure margin (as
``selection_friction`` would). ``--penetration-steps`` and ``--max-penetrations`` (m) add the pooled
rule at each pair of other ``selection_penetration_step`` and ``selection_max_penetration`` values
(rows ``pooled_step{S}_max{P}``).

Usage: python tests/benchmarks/selection_offline.py FILTERED.h5 [...] [--top-k 2] [--friction MU]
       [--penetration-steps 0.002 0.001] [--max-penetrations 0.01 0.004] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import math
from collections import defaultdict
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import torch

from cedex.io.filtered import read_filtered
from cedex.optimize.quality import GraspQuality, passes_selection, pooled_top_k, selection_key


def _kept(key: np.ndarray, maps: np.ndarray, top_k: int) -> np.ndarray:
    """(G,) bool: the ``top_k`` lowest keys of each map (stable order)."""
    kept = np.zeros(len(key), dtype=bool)
    for k in np.unique(maps):
        idx = np.nonzero(maps == k)[0]
        kept[idx[np.argsort(key[idx], kind="stable")[:top_k]]] = True
    return kept


def _pooled(key: np.ndarray, passing: np.ndarray, maps: np.ndarray, top_k: int) -> np.ndarray:
    """(G,) bool: the grasps :func:`pooled_top_k` keeps, the file's candidates grouped by map."""
    ids = np.unique(maps)
    rows = np.stack([np.nonzero(maps == k)[0] for k in ids])  # (K, M) file indices
    chosen = pooled_top_k(torch.as_tensor(key[rows]), torch.as_tensor(passing[rows]), top_k).reshape(-1).numpy()
    kept = np.zeros(len(key), dtype=bool)
    kept[rows.reshape(-1)[chosen]] = True
    return kept


def evaluate_file(path: Path, top_k: int, friction: float | None = None, steps: Sequence[float] = (),
                  max_penetrations: Sequence[float] = ()) -> dict:
    """One file's candidates: rule pass/fail, success, no_contact, and each rule's kept set."""
    ff = read_filtered(path)
    g = ff.grasps
    q = g.groups.get("quality", {})
    if "untouched_parts" not in q:
        raise SystemExit(f"{path}: no quality/untouched_parts (optimise with selection: quality)")
    cfg = json.loads(g.attrs["config"])
    t = lambda k: torch.as_tensor(q[k])  # noqa: E731
    energy = torch.as_tensor(g.energy, dtype=torch.float64)
    closure = t("force_closure") if friction is None else t("closure_margin") > -math.sin(math.atan(friction))
    with_rule = GraspQuality(t("penetration_m"), t("links_in_contact"), t("closure_margin"), closure,
                             t("untouched_parts"))
    without = GraspQuality(with_rule.penetration, with_rule.links_in_contact, with_rule.closure_margin,
                           with_rule.force_closure)
    deep = (with_rule.penetration > cfg["selection_max_penetration"]).numpy()
    span = float(np.ptp(g.energy)) + 1.0 if len(g.energy) else 1.0
    keys = {
        "energy": g.energy.astype(np.float64),
        "depth_then_energy": g.energy.astype(np.float64) + 2.0 * span * deep,
        "quality_without_step": selection_key(energy, without, cfg["selection_max_penetration"], None).numpy(),
        "quality_without_rule": selection_key(energy, without, cfg["selection_max_penetration"],
                                              cfg["selection_penetration_step"]).numpy(),
        "quality": selection_key(energy, with_rule, cfg["selection_max_penetration"],
                                 cfg["selection_penetration_step"]).numpy(),
    }
    pooled = _pooled(keys["quality_without_rule"], passes_selection(without, cfg["selection_max_penetration"]).numpy(),
                     g.contact_index, top_k)
    variants = {}
    if steps or max_penetrations:  # the pooled rule at other depths (the file's own where one list is empty)
        for st in steps or [cfg["selection_penetration_step"]]:
            for mp in max_penetrations or [cfg["selection_max_penetration"]]:
                key = selection_key(energy, without, mp, st).numpy()
                variants[f"pooled_step{st:g}_max{mp:g}"] = _pooled(key, passes_selection(without, mp).numpy(), g.contact_index, top_k)
    reason = np.array(ff.failure_reason)
    return {"hand": g.attrs["hand"], "success": ff.success, "success_strict": np.asarray(ff.success_strict, bool),
            "no_contact": reason == "no_contact",
            "passes": q["untouched_parts"] == 0,
            "kept": {**{n: _kept(k, g.contact_index, top_k) for n, k in keys.items()}, "pooled": pooled, **variants}}


def summarise(files: list[dict]) -> dict:
    by = defaultdict(list)
    for f in files:
        by[f["hand"]].append(f)
    out = {}
    for hand, fs in sorted(by.items()):
        cat = lambda k: np.concatenate([f[k] for f in fs])  # noqa: E731
        s, st, nc, ok = cat("success"), cat("success_strict"), cat("no_contact"), cat("passes")
        row = {"candidates": int(len(s)), "pass_rule": int(ok.sum()),
               "success_if_pass": float(s[ok].mean()) if ok.any() else None,
               "success_if_fail": float(s[~ok].mean()) if (~ok).any() else None,
               "no_contact_if_pass": float(nc[ok].mean()) if ok.any() else None,
               "no_contact_if_fail": float(nc[~ok].mean()) if (~ok).any() else None}
        for name in fs[0]["kept"]:
            kept = np.concatenate([f["kept"][name] for f in fs])
            row[f"{name}_kept_success"] = float(s[kept].mean())
            row[f"{name}_kept_success_strict"] = float(st[kept].mean())
            row[f"{name}_kept_no_contact"] = int(nc[kept].sum())
            row[f"{name}_kept"] = int(kept.sum())
        out[hand] = row
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("filtered", nargs="+", type=Path)
    ap.add_argument("--top-k", type=int, default=2, help="grasps kept per map")
    ap.add_argument("--friction", type=float, help="force closure at this friction (default: the file's)")
    ap.add_argument("--penetration-steps", type=float, nargs="*", default=[], help="other selection_penetration_step values (m)")
    ap.add_argument("--max-penetrations", type=float, nargs="*", default=[], help="other selection_max_penetration values (m)")
    ap.add_argument("--json", type=Path)
    a = ap.parse_args()
    summary = summarise([evaluate_file(p, a.top_k, a.friction, a.penetration_steps, a.max_penetrations) for p in a.filtered])
    print(json.dumps(summary, indent=1))
    if a.json:
        a.json.write_text(json.dumps(summary, indent=1))


if __name__ == "__main__":
    main()
