"""Checks of synthesised human grasps: thumb opposition."""

from __future__ import annotations

import json

import numpy as np

from ..human_parts import DIGITS, HUMAN_PARTS


def thumb_opposition(points: np.ndarray, contact: np.ndarray, part: np.ndarray, centroid: np.ndarray | None = None,
                     threshold: float = 0.5, weighted: bool = False, min_points: int = 1) -> np.ndarray:
    """Largest angle (degrees) at the object centroid between the thumb's contact centroid
    and another finger's, per map: (M,). NaN where the thumb or every finger has no contact.

    points: (N, 3); contact: (M, N); part: (M, N) indices into HUMAN_PARTS. A digit counts with at
    least ``min_points`` points at or above ``threshold``; ``weighted`` weights its centroid by the
    contact values (the CVAE's evaluation, cedex.contact.evaluate.opposed_maps), else a plain mean.
    """
    centroid = points.mean(0) if centroid is None else centroid
    digit_of = np.array([next((i for i, d in enumerate(DIGITS) if n.startswith(d)), -1) for n in HUMAN_PARTS])
    out = np.full(contact.shape[0], np.nan)

    def centre_of(sel, m):
        if not weighted:
            return points[sel].mean(0) - centroid
        w = contact[m][sel]
        return (points[sel] * w[:, None]).sum(0) / w.sum() - centroid

    for m in range(contact.shape[0]):
        on = contact[m] >= threshold
        digit = digit_of[part[m]]
        thumb = on & (digit == 0)
        if thumb.sum() < max(1, min_points):
            continue
        t = centre_of(thumb, m)
        best = np.nan
        for d in range(1, len(DIGITS)):
            sel = on & (digit == d)
            if sel.sum() < max(1, min_points):
                continue
            f = centre_of(sel, m)
            cos = float(t @ f / max(np.linalg.norm(t) * np.linalg.norm(f), 1e-12))
            ang = float(np.degrees(np.arccos(np.clip(cos, -1, 1))))
            best = ang if np.isnan(best) else max(best, ang)
        out[m] = best
    return out


def evaluate_files(paths) -> dict:
    """The synthesis acceptance numbers of human contact files written by ``cedex human synthesize``.

    Per object and in total: attempts, attempts that held in the physics test, kept maps,
    and the fraction of kept maps whose thumb opposes another finger (angle above 90 degrees).
    """
    from pathlib import Path

    from ..errors import InputError
    from ..io.human_contacts import read_human_contacts

    files: list[Path] = []
    for p in paths:
        p = Path(p)
        files += sorted(p.glob("*.h5")) if p.is_dir() else [p]
    if not files:
        raise InputError(None, "files", "at least one human contact file (.h5)", "none")
    per_object, totals = {}, {"attempts": 0, "simulated": 0, "passed": 0, "kept": 0, "opposed": 0}
    for f in files:
        hc = read_human_contacts(f)
        if "attempts" not in hc.attrs or "passed" not in hc.attrs:
            raise InputError(f, "attempts", "a file written by `cedex human synthesize` (attempts, passed attributes)",
                             "no such attributes")
        attempts = sum(json.loads(hc.attrs["attempts"]).values())
        passed = sum(json.loads(hc.attrs["passed"]).values())
        # simulated: the attempts that realised their type (only those go to the physics test);
        # files from before that change simulated every attempt
        simulated = sum(json.loads(hc.attrs["simulated"]).values()) if "simulated" in hc.attrs else attempts
        part = np.array([HUMAN_PARTS.index(n) for n in hc.part_names])[hc.part] if hc.n_maps else hc.part
        ang = thumb_opposition(hc.points, hc.contact, part)
        opposed = int(np.sum(ang > 90.0))
        per_object[hc.object_id] = {"attempts": attempts, "simulated": simulated, "passed": passed, "kept": hc.n_maps, "thumb_opposed": opposed,
                                    "split": hc.split}
        totals["attempts"] += attempts
        totals["simulated"] += simulated
        totals["passed"] += passed
        totals["kept"] += hc.n_maps
        totals["opposed"] += opposed
    total = {
        "objects": len(files),
        "attempts": totals["attempts"],
        "simulated": totals["simulated"],
        "passed": totals["passed"],
        "kept": totals["kept"],
        # of the simulated attempts (those that realised their type), the share that held
        "pass_rate": totals["passed"] / max(totals["simulated"], 1),
        "kept_rate": totals["kept"] / max(totals["attempts"], 1),
        "thumb_opposed_fraction": totals["opposed"] / max(totals["kept"], 1),
    }
    return {"objects": per_object, "total": total}
