"""``results/stats/{hand}.json`` from the filtered files of one hand."""

from __future__ import annotations

import json
import logging
import math
from collections import Counter
from pathlib import Path

import numpy as np

from .. import metrics as M
from ..errors import InputError
from ..io.atomic import write_text_atomic
from ..io.filtered import FilteredFile, engine_flags, pybullet_flags, read_filtered
from ..io.grasps import GraspKeys
from .reference import SOURCE, reference_success

log = logging.getLogger(__name__)

STATS_VERSION = 1


def _object_id(f: FilteredFile, path: Path) -> str:
    for k in ("filter_object_id", "object_id"):
        if k in f.attrs:
            return str(f.attrs[k])
    return path.stem


def _clean(x):
    """JSON-safe: NaN/inf -> None, numpy scalars -> Python."""
    if isinstance(x, dict):
        return {str(k): _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    if isinstance(x, (np.floating, float)):
        v = float(x)
        return v if math.isfinite(v) else None
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


def hand_stats(hand: str, filtered_paths, ddof: int = 1) -> dict:
    """Success, diversity, penetration, coverage and failure reasons of one hand over its objects."""
    paths = sorted((Path(p) for p in filtered_paths), key=lambda p: str(p))
    if not paths:
        raise InputError(None, "filtered files", f"at least one filtered file of hand '{hand}'", "none")
    first = read_filtered(paths[0])
    # the other files must be of the first one's hand (the config's name of a hand may differ from its spec's)
    keys = GraspKeys(first.grasps.attrs.get("hand"), tuple(first.grasps.joint_names), given=f"the hand of {paths[0]}")
    files = [(paths[0], first)] + [(p, read_filtered(p, keys)) for p in paths[1:]]
    joint_names = first.grasps.joint_names
    objects, per_obj_div, sets = {}, [], []
    reasons: Counter = Counter()
    pen_all, pen_ok = [], []
    covs = []
    contact_distance = None
    for p, f in files:
        g = f.grasps
        oid = _object_id(f, p)
        if oid in objects:
            raise InputError(p, "object_id", f"one filtered file per object of hand '{hand}'", f"'{oid}' twice")
        d = M.diversity(g.wrist_pos, g.wrist_quat_wxyz, g.q, f.success, joint_names, ddof)
        per_obj_div.append(d)
        sets.append((g.wrist_pos, g.wrist_quat_wxyz, g.q, f.success))
        reasons.update(f.failure_reason)
        pen_all.append(f.penetration_m)
        pen_ok.append(f.penetration_m[f.success])
        cov = M.coverage(f.extras["touched"], f.success) if "touched" in f.extras else None
        if cov is not None:
            covs.append(cov)
        contact_distance = f.attrs.get("contact_distance", contact_distance)
        disp = f.displacement_m[f.success]
        objects[oid] = {
            "file": str(p),
            "n_grasps": f.count,
            "n_success": int(f.success.sum()),
            "n_success_strict": int(f.success_strict.sum()),
            "success_rate": M.success_rate(f.success),
            "success_rate_strict": M.success_rate(f.success_strict),
            "diversity": d.all,
            "joint_diversity": d.joints,
            "coverage": cov,
            "penetration_max_m": float(f.penetration_m.max()) if f.count else None,
            "max_displacement_success_m": float(np.nanmax(disp)) if disp.size else None,
        }
    success = np.concatenate([f.success for _, f in files])
    strict = np.concatenate([f.success_strict for _, f in files])
    extra = {"engines": _engines(files), "robustness": _robustness(files), "dexgraspbench": _dexgraspbench(files)}
    pooled = M.pooled_diversity(sets, joint_names, ddof)
    ref = reference_success(hand)
    out = {
        "stats_version": STATS_VERSION,
        "hand": hand,
        "joint_names": list(joint_names),
        "n_objects": len(files),
        "n_grasps": int(success.size),
        "n_success": int(success.sum()),
        "n_success_strict": int(strict.sum()),
        "success_rate": M.success_rate(success),
        "success_rate_strict": M.success_rate(strict),
        "success_rate_mean_over_objects": float(np.mean([o["success_rate"] for o in objects.values()
                                                         if o["success_rate"] is not None]))
        if any(o["success_rate"] is not None for o in objects.values()) else None,
        "diversity": pooled.to_dict(),
        "diversity_mean_over_objects": M.mean_object_diversity(per_obj_div),
        "penetration_m": M.penetration_summary(np.concatenate(pen_all)),
        "penetration_success_m": M.penetration_summary(np.concatenate(pen_ok)),
        "coverage": {"mean": float(np.mean(covs)) if covs else None, "contact_distance_m": contact_distance,
                     "objects": len(covs)},
        "failure_reasons": dict(sorted(reasons.items())),
        "objects": objects,
        "reference": {"success_rate": ref, "source": SOURCE} if ref is not None else None,
        **{k: v for k, v in extra.items() if v is not None},
        "definitions": {
            "success_rate": "successful grasps / grasps, all objects pooled (reference profile; _strict: strict profile)",
            "diversity": "sample std (ddof=%d) over the successful grasps of all objects pooled, of each of "
                         "[wrist xyz (m), wrist Euler XYZ (rad), joints], averaged over dimensions; joints: the joint "
                         "dimensions only" % ddof,
            "coverage": "per object, fraction of its surface points within contact_distance of the hand of at "
                        "least one successful grasp; mean over objects",
            "penetration_m": "per grasp, max over hand surface points of -SDF of the object at the grasp pose (>= 0)",
            "engines": "the files with MuJoCo's results pooled: each engine's success rate and the share of grasps "
                       "where the two flags agree, per profile; disagreements: grasps held in one engine only, counted "
                       "by the other engine's failure reason (the phase it fails in)",
            "dexgraspbench": "the files with DexGraspBench's label pooled (MuJoCo, BODex's protocol): its success rate and "
                             "the share of grasps where it equals pybullet's six-direction reference flag",
            "robustness": "the files with the label pooled: grasps it was measured on (held in pybullet's reference "
                          "test), its mean over them and the share of them with robustness 1",
        },
    }
    return _clean(out)


def _engines(files: list[tuple[Path, FilteredFile]]) -> dict | None:
    """pybullet vs MuJoCo over the files that have MuJoCo's flags (None when none has)."""
    with_mj = [(f, fl) for _, f in files if (fl := engine_flags(f.success, f.success_strict, f.extras)) is not None]
    if not with_mj:
        return None
    cat = {k: np.concatenate([fl[k] for _, fl in with_mj]) for k in with_mj[0][1]}
    # each engine's failure reason per profile (pybullet's reference one is the contract's)
    reasons = {
        "pybullet": np.concatenate([np.asarray(f.failure_reason, str) for f, _ in with_mj]),
        "pybullet_strict": np.concatenate([np.asarray(f.extras["strict/failure_reason"], str) for f, _ in with_mj]),
        "mujoco": np.concatenate([np.asarray(f.extras["mujoco/failure_reason"], str) for f, _ in with_mj]),
        "mujoco_strict": np.concatenate([np.asarray(f.extras["mujoco/strict_failure_reason"], str) for f, _ in with_mj]),
    }
    out = {"files": len(with_mj), "n_grasps": int(cat["mujoco"].size)}
    for suffix in ("", "_strict"):
        pb, mj = cat["pybullet" + suffix], cat["mujoco" + suffix]
        out.update({f"pybullet_success_rate{suffix}": M.success_rate(pb),
                    f"mujoco_success_rate{suffix}": M.success_rate(mj), f"agreement{suffix}": M.success_rate(pb == mj),
                    # where they disagree, the failing engine's reason: which phase the other engine's hold fails in
                    f"disagreements{suffix}": {
                        "held_in_pybullet_only": _counts(reasons["mujoco" + suffix][pb & ~mj]),
                        "held_in_mujoco_only": _counts(reasons["pybullet" + suffix][mj & ~pb])}})
    return out


def _counts(values: np.ndarray) -> dict[str, int]:
    names, n = np.unique(values, return_counts=True)
    return {str(k): int(c) for k, c in zip(names, n)}


def _dexgraspbench(files: list[tuple[Path, FilteredFile]]) -> dict | None:
    """DexGraspBench's label beside the six-direction test's (pybullet reference) over the files that have it."""
    both = [(pybullet_flags(f.success, f.success_strict, f.extras)[0], np.asarray(f.extras["dexgraspbench/success"], bool))
            for _, f in files if "dexgraspbench/success" in f.extras]
    if not both:
        return None
    six, dgb = (np.concatenate(x) for x in zip(*both))
    return {"files": len(both), "n_grasps": int(dgb.size), "success_rate": M.success_rate(dgb),
            "agreement_with_six_direction": M.success_rate(six == dgb)}


def _robustness(files: list[tuple[Path, FilteredFile]]) -> dict | None:
    """The robustness label over the files that have it (None when none has)."""
    labels = [f.extras["robustness"] for _, f in files if "robustness" in f.extras]
    if not labels:
        return None
    r = np.concatenate(labels).astype(np.float64)
    m = r[np.isfinite(r)]
    return {"files": len(labels), "measured": int(m.size), "mean": float(m.mean()) if m.size else None,
            "share_robust": float((m >= 1.0).mean()) if m.size else None}


def write_hand_stats(hand: str, filtered_paths, out: str | Path, ddof: int = 1) -> dict:
    """Compute :func:`hand_stats` and write it as JSON (atomically, sorted keys: same inputs, same bytes)."""
    stats = hand_stats(hand, filtered_paths, ddof)
    write_text_atomic(out, json.dumps(stats, indent=2, sort_keys=True) + "\n")
    log.info("%s: %d objects, %d grasps, success %.1f %% (strict %.1f %%) -> %s", hand, stats["n_objects"],
             stats["n_grasps"], 100 * (stats["success_rate"] or 0), 100 * (stats["success_rate_strict"] or 0), out)
    return stats
