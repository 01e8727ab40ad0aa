"""Benchmark: topological merging (the optimize job's alignment) on a run's contact maps, per hand.

For each hand, every object of a run (``RESULTS/objects/{id}.h5``, ``RESULTS/contacts/{id}.h5``)
has its maps aligned as the optimize job does (`cedex.optimize.run.aligned_maps`), one core.
Reported per hand: CPU seconds, the rays cast (``nearest_point_to_rays`` rows) and, with
``--compare``, the same alignment with the six-pass formula it replaced
(|rel|^2 - t (2 s - t |d|^2), t = max(s, 0)) timed back to back, and whether both gave the
same nearest points for every ray (they must: the squared distance is the same float).

Usage: python tests/benchmarks/bench_align.py RESULTS [--hands barrett allegro] [--objects ...]
       [--compare] [--out results/bench/align.json]
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path


def _six_pass(points, origin, dirs, chunk: int = 64):
    """The formula before: (m, N) temporaries, six in-place passes."""
    import torch

    rel = points - origin
    rel_t = rel.T.contiguous()
    n2 = (rel * rel).sum(-1)
    dd = (dirs * dirs).sum(-1, keepdim=True)
    out = torch.empty(dirs.shape[0], dtype=torch.long, device=points.device)
    for a in range(0, dirs.shape[0], chunk):
        s = dirs[a:a + chunk] @ rel_t
        t = s.clamp_min(0.0)
        s.mul_(2.0).sub_(t * dd[a:a + chunk]).mul_(t).neg_().add_(n2)
        out[a:a + chunk] = s.argmin(dim=1)
    return out


def _align_all(model, inputs) -> float:
    from cedex.optimize.run import aligned_maps

    t = time.process_time()
    for points, maps in inputs:
        aligned_maps(model, points, maps.contact, maps.part, "topological")
    return time.process_time() - t


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("results", help="a run's results folder")
    ap.add_argument("--hands", nargs="+", default=["barrett", "allegro", "shadow", "robotiq3f"])
    ap.add_argument("--objects", nargs="+", help="object ids (default: every contacts file)")
    ap.add_argument("--compare", action="store_true", help="also time the formula before and compare")
    ap.add_argument("--out", default="results/bench/align.json")
    a = ap.parse_args()

    import torch

    import cedex.align as align
    from cedex.hands.model import HandModel
    from cedex.io.contacts import read_contacts
    from cedex.objects.record import ObjectRecord

    torch.set_num_threads(1)
    root = Path(a.results)
    ids = a.objects or sorted(p.stem for p in (root / "contacts").glob("*.h5"))
    inputs = []
    for oid in ids:
        rec = ObjectRecord.load(root / "objects" / f"{oid}.h5")
        maps = read_contacts(root / "contacts" / f"{oid}.h5", n_points=rec.points.shape[0], object_id=rec.object_id)
        inputs.append((torch.as_tensor(rec.points, dtype=torch.float64), maps))
    current = align.nearest_point_to_rays
    load = os.getloadavg()[0]
    rows = {}
    for hand in a.hands:
        model = HandModel.load(hand)
        seen: dict[str, list] = {"now": [], "before": []}

        def recording(fn, key):
            def f(points, origin, dirs, chunk: int = 64):
                out = fn(points, origin, dirs, chunk)
                seen[key].append(out)
                return out
            return f

        align.nearest_point_to_rays = recording(current, "now")
        cpu = _align_all(model, inputs)
        row = {"objects": len(inputs), "maps": sum(m.contact.shape[0] for _, m in inputs), "cpu_s": round(cpu, 2),
               "rays": int(sum(o.numel() for o in seen["now"]))}
        if a.compare:
            align.nearest_point_to_rays = recording(_six_pass, "before")
            row["cpu_s_before"] = round(_align_all(model, inputs), 2)
            row["same_nearest_points"] = all(torch.equal(x, y) for x, y in zip(seen["now"], seen["before"]))
        align.nearest_point_to_rays = current
        rows[hand] = row
        print(hand, json.dumps(row), flush=True)
    out = {"results": str(root), "load_average_before": load, "hands": rows}
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.out).write_text(json.dumps(out, indent=1))
    print("wrote", a.out)


if __name__ == "__main__":
    main()
