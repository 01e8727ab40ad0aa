"""Diagnosis: why the physics test's closing does not reach the object (failure ``no_contact``).

For every grasp of the given filtered files (``cedex filter`` output; its grasps part is the
optimised grasp), the hand's kinematics on the object's SDF at the optimised q, at the
controller's q_close (the spec's close delta) and at q_after_close (where pybullet's drives
left the joints after the 1 s closing), per robot part:

- ``d_q``, ``d_close``, ``d_after``: the part's nearest surface point's signed distance to the
  object (m; < 0 inside) at those three joint vectors;
- ``delta_needed``: the smallest close delta (fraction of each closing joint's way to its
  closing limit, swept in steps of 0.01, ignoring collisions) at which the part comes within
  ``--touch`` of the object (NaN: it never does, e.g. a palm or a finger that closes past it);
- whether the drives reached q_close (``reached``: every joint within 0.01 rad of its target);
- ``mapped``: the parts with contact targets in the grasp's aligned map (the file's
  ``aligned/*``, the optimiser's rule: :func:`cedex.optimize.quality.mapped_parts`).

Summary per hand and failure reason: the grasps' nearest part at q, at q_close and after
closing, the object's motion while closing (pushed away: ``close_displacement_m``), how many
no-contact grasps the spec's close delta leaves short, and, over the mapped parts away from
the object at q, their distance and the close delta that brings them to it.

Usage: python tests/benchmarks/diagnose_no_contact.py FILTERED.h5 [...] [--touch 0.002] [--json out.json]
(each file's hand and object come from its attributes; the object file from --objects DIR/{object}.h5)
"""

from __future__ import annotations

import argparse
import json
from collections import defaultdict
from pathlib import Path

import numpy as np
import torch

from cedex.align import AlignedMaps
from cedex.hands.model import HandModel
from cedex.io.filtered import read_filtered
from cedex.objects.record import ObjectRecord
from cedex.optimize.config import OptimizeConfig
from cedex.optimize.energies import build_contact_targets
from cedex.optimize.quality import mapped_parts
from cedex.rotations import quat_wxyz_to_matrix
from cedex.sim.protocol import controller_targets
from cedex.tensor_args import TensorArgs

DELTAS = np.round(np.arange(0.0, 1.0001, 0.01), 2)


def part_distances(model: HandModel, sdf, pos: np.ndarray, quat_wxyz: np.ndarray, q: np.ndarray) -> np.ndarray:
    """(B, Bp) each part's nearest surface point's object SDF (m) for B joint vectors q (B, D) at one wrist pose."""
    f64 = lambda a: torch.as_tensor(np.asarray(a), dtype=torch.float64)  # noqa: E731
    B = q.shape[0]
    rot = quat_wxyz_to_matrix(f64(quat_wxyz))[None].expand(B, 3, 3)
    pose = model.forward(f64(pos)[None].expand(B, 3), rot, f64(q))
    d = sdf.query(model.surface_positions(pose))  # (B, P)
    part = model.surface.part
    out = torch.full((B, len(model.part_names)), float("inf"), dtype=torch.float64)
    out = out.scatter_reduce(1, part[None].expand(B, -1), d.double(), reduce="amin", include_self=True)
    return out.numpy()


def file_mapped_parts(model: HandModel, record, grasps) -> np.ndarray:
    """(G, Bp) bool: each grasp's mapped parts, from the file's aligned maps and its optimiser config."""
    cfg = json.loads(grasps.attrs["config"])
    aligned = grasps.groups["aligned"]
    t = lambda a: torch.as_tensor(a, dtype=torch.float64)  # noqa: E731
    maps = [AlignedMaps(t(c), t(p), t(p).T, tuple(model.part_names)) for c, p in zip(aligned["contact"], aligned["part"])]
    targets = build_contact_targets(model, t(record.points), maps, torch.as_tensor(grasps.contact_index),
                                    cfg.get("contact_threshold", OptimizeConfig.contact_threshold))
    return mapped_parts(targets, grasps.count, len(model.part_names)).numpy()


def diagnose_file(path: Path, objects: Path, touch: float) -> list[dict]:
    ff = read_filtered(path)
    g = ff.grasps
    hand, obj = g.attrs["hand"], g.attrs["object_id"]
    model = HandModel.load(hand, TensorArgs(dtype=torch.float64))
    record = ObjectRecord.load(objects / f"{obj}.h5")
    sdf = record.sdf(TensorArgs(dtype=torch.float64))
    lo, hi = model.limits_np
    closing = model.closing_direction.double().numpy()
    # the deltas the test used (recorded since the attributes exist; older files: the spec's)
    close = float(ff.attrs.get("close_delta", model.spec.controller_close))
    opened = float(ff.attrs.get("open_delta", model.spec.controller_open))
    names = list(model.part_names)
    mapped = file_mapped_parts(model, record, g)
    rows = []
    for i in range(g.count):
        q = g.q[i].astype(np.float64)
        _, q_close = controller_targets(q, lo, hi, closing, opened, close)
        sweep = np.stack([controller_targets(q, lo, hi, closing, 0.0, float(a))[1] for a in DELTAS])  # (S, D)
        d_sweep = part_distances(model, sdf, g.wrist_pos[i], g.wrist_quat_wxyz[i], sweep)  # (S, Bp)
        d3 = part_distances(model, sdf, g.wrist_pos[i], g.wrist_quat_wxyz[i],
                            np.stack([q, q_close, np.nan_to_num(ff.q_after_close[i], nan=0.0)]))
        hit = d_sweep < touch
        needed = np.where(hit.any(0), DELTAS[np.argmax(hit, 0)], np.nan)  # (Bp,)
        after = ff.q_after_close[i]
        moved = closing != 0
        rows.append({
            "hand": hand, "object": obj, "grasp": i, "reason": ff.failure_reason[i],
            "contact_index": int(g.contact_index[i]), "mapped": mapped[i].tolist(),
            "close_displacement_m": float(ff.extras["close_displacement_m"][i]),
            "parts": names, "d_q": d3[0].tolist(), "d_close": d3[1].tolist(),
            "d_after": d3[2].tolist() if np.all(np.isfinite(after)) else None,
            "delta_needed": needed.tolist(),
            "reached": bool(np.all(np.abs(after[moved] - q_close[moved]) < 0.01)) if np.all(np.isfinite(after)) else None,
            "close_delta": close,
            "untouched_parts": (int(g.groups["quality"]["untouched_parts"][i])
                                if "untouched_parts" in g.groups.get("quality", {}) else None),
        })
    return rows


def summarise(rows: list[dict]) -> dict:
    """Per hand x failure reason: medians of the nearest part's distance at q / q_close / after closing,
    how many grasps the spec's close delta leaves short, and the delta that reaches 90 % of them."""
    out = defaultdict(dict)
    by = defaultdict(list)
    for r in rows:
        by[(r["hand"], r["reason"] if r["reason"] == "no_contact" else ("ok" if r["reason"] == "ok" else "other"))].append(r)
    for (hand, reason), rs in sorted(by.items()):
        nearest = lambda k: [min(r[k]) for r in rs if r[k] is not None]  # noqa: E731
        need = np.array([np.nanmin(r["delta_needed"]) if np.isfinite(r["delta_needed"]).any() else np.inf for r in rs])
        close = rs[0]["close_delta"]
        out[hand][reason] = {
            "grasps": len(rs),
            "nearest_at_q_mm_median": 1e3 * float(np.median(nearest("d_q"))),
            "nearest_at_q_close_mm_median": 1e3 * float(np.median(nearest("d_close"))),
            "nearest_after_close_mm_median": 1e3 * float(np.median(nearest("d_after"))) if nearest("d_after") else None,
            "nearest_at_q_mm": [round(1e3 * v, 1) for v in nearest("d_q")],
            "drives_reached_q_close": sum(bool(r["reached"]) for r in rs),
            "short_with_spec_delta": int(np.sum(need > close)),
            "never_within_reach": int(np.sum(~np.isfinite(need))),
            "delta_reaching_90pct": float(np.quantile(need[np.isfinite(need)], 0.9)) if np.isfinite(need).any() else None,
            "close_displacement_mm_median": 1e3 * float(np.nanmedian([r["close_displacement_m"] for r in rs])),
            "pushed_away_over_5mm": sum(1 for r in rs if r["close_displacement_m"] > 0.005),
            "untouched_mapped": _untouched_mapped(rs, close),
        }
    return dict(out)


def _untouched_mapped(rows: list[dict], close: float) -> dict:
    """Over the grasps' mapped parts farther than 3 mm from the object at q (the optimiser's rule):
    how many, per grasp and in all, their median distance, and how many closing brings to the object."""
    d, need, per_grasp, mapped = [], [], [], 0
    for r in rows:
        far = [b for b, m in enumerate(r["mapped"]) if m and r["d_q"][b] >= 0.003]
        mapped += sum(r["mapped"])
        per_grasp.append(len(far))
        d += [r["d_q"][b] for b in far]
        need += [r["delta_needed"][b] for b in far]
    need = np.array(need, dtype=float)
    return {
        "mapped_parts": mapped, "untouched": len(d), "grasps_with_any": int(np.sum(np.array(per_grasp) > 0)),
        "distance_mm_median": 1e3 * float(np.median(d)) if d else None,
        "distance_mm_p90": 1e3 * float(np.quantile(d, 0.9)) if d else None,
        "reached_with_spec_delta": int(np.sum(need <= close)),
        "reached_with_delta_0.2": int(np.sum(need <= 0.2)),
        "reached_with_delta_0.5": int(np.sum(need <= 0.5)),
        "never_reached": int(np.sum(~np.isfinite(need))),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("filtered", nargs="+", type=Path)
    ap.add_argument("--objects", type=Path, required=True, help="folder of the object files ({object}.h5)")
    ap.add_argument("--touch", type=float, default=0.002, help="m: a part this close touches")
    ap.add_argument("--json", type=Path, help="write every grasp's row and the summary here")
    a = ap.parse_args()
    rows = [r for p in a.filtered for r in diagnose_file(p, a.objects, a.touch)]
    summary = summarise(rows)
    print(json.dumps({h: {k: {kk: vv for kk, vv in v.items() if kk != "nearest_at_q_mm"} for k, v in s.items()}
                      for h, s in summary.items()}, indent=1))
    if a.json:
        a.json.write_text(json.dumps({"summary": summary, "grasps": rows}, indent=1))


if __name__ == "__main__":
    main()
