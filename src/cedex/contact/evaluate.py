"""The contact CVAE's acceptance numbers (issue 5) on held-out objects.

- reconstruction: L1 between a map and its reconstruction (decoded from the posterior mean),
  against the constant-mean baseline (every point predicted as the training data's mean
  contact value); the target is ``improvement = 1 - recon / baseline >= 0.30``;
- diversity: mean pairwise L1 between the maps sampled for one object (target > 0.05);
- part coherence: for each map and each part with at least ``min_points`` contacted points
  (contact >= threshold, most probable part), the fraction of those points within
  ``radius`` (3 cm) of the part's contact-weighted centroid (target >= 0.8);
- density (issue 13): the share of points with contact >= 0.5 in sampled maps, within 25 % of
  the held-out data's;
- opposition (issue 13): the share of sampled maps in which the thumb's contact centroid and
  another finger's are more than 90 degrees apart seen from the object's centre (a map that
  only one side of the object touches cannot be a grasp); target >= 0.8.
"""

from __future__ import annotations

import numpy as np
import torch

from ..human_parts import HUMAN_PARTS
from ..rotations import random_rotations
from ..seeding import torch_generator
from .config import EvalConfig, SampleConfig
from .data import ObjectMaps, make_batch
from .model import ContactCVAE


def mean_pairwise_l1(contact) -> float:
    """Mean over pairs a < b of mean_i |c_a[i] - c_b[i]| for maps (K, N)."""
    c = torch.as_tensor(np.asarray(contact), dtype=torch.float64)
    K, N = c.shape
    if K < 2:
        return 0.0
    d = torch.cdist(c[None], c[None], p=1)[0] / N
    return float(d.sum() / (K * (K - 1)))


def part_coherence(points, contact, part, threshold: float = 0.5, radius: float = 0.03, min_points: int = 3) -> dict:
    """Coherence of maps (K, N) with parts (K, N) indices or (K, N, P) probabilities on points (N, 3).

    Returns ``mean_fraction`` (over map x part pairs), ``coherent_share`` (pairs with a fraction
    of at least 0.8), ``pairs`` and ``per_part`` (name -> mean fraction).
    """
    pts = np.asarray(points, np.float64)
    c = np.asarray(contact, np.float64)
    p = np.asarray(part)
    if p.ndim == 3:
        p = p.argmax(-1)
    fracs, per_part = [], {}
    for k in range(c.shape[0]):
        on = c[k] >= threshold
        for b in np.unique(p[k][on]):
            sel = on & (p[k] == b)
            if sel.sum() < min_points:
                continue
            w = c[k][sel]
            centroid = (pts[sel] * w[:, None]).sum(0) / w.sum()
            f = float((np.linalg.norm(pts[sel] - centroid, axis=1) <= radius).mean())
            fracs.append(f)
            per_part.setdefault(HUMAN_PARTS[int(b)] if int(b) < len(HUMAN_PARTS) else str(int(b)), []).append(f)
    return {
        "mean_fraction": float(np.mean(fracs)) if fracs else float("nan"),
        "coherent_share": float(np.mean(np.asarray(fracs) >= 0.8)) if fracs else float("nan"),
        "pairs": len(fracs),
        "per_part": {k: float(np.mean(v)) for k, v in sorted(per_part.items())},
    }


def opposed_maps(points, contact, part, threshold: float = 0.5, min_points: int = 3,
                 angle_deg: float = 90.0) -> np.ndarray:
    """(K,) bool for maps (K, N) with parts (K, N) indices or (K, N, P) probabilities on points
    (N, 3): the thumb's contacted points (contact >= threshold, at least ``min_points``) and
    another finger's have contact-weighted centroids more than ``angle_deg`` apart seen from the
    object's centre (the centre of its points' bounding box; cedex.human.evaluate.thumb_opposition)."""
    from ..human.evaluate import thumb_opposition

    pts = np.asarray(points, np.float64)
    p = np.asarray(part)
    if p.ndim == 3:
        p = p.argmax(-1)
    ang = thumb_opposition(pts, np.asarray(contact, np.float64), p, centroid=0.5 * (pts.min(0) + pts.max(0)),
                           threshold=threshold, weighted=True, min_points=min_points)
    return np.nan_to_num(ang, nan=-1.0) > angle_deg


def _one_hot(part: torch.Tensor, n: int) -> torch.Tensor:
    return torch.nn.functional.one_hot(part, n).to(torch.float32)


def _device(model: torch.nn.Module) -> torch.device:
    return next(model.parameters()).device


@torch.no_grad()
def object_features(model: ContactCVAE, obj: ObjectMaps, rotation: torch.Tensor | None = None) -> torch.Tensor:
    b = make_batch([obj], [torch.arange(0)], None if rotation is None else rotation[None])
    dev = _device(model)
    return model.features(b.points.to(dev), b.normals.to(dev), b.geometry.to(dev))


@torch.no_grad()
def reconstruction(model: ContactCVAE, objs: list[ObjectMaps], train_mean: float, max_maps: int | None = None,
                   chunk: int = 32, rotate_seed: int | None = None) -> dict:
    """Reconstruction L1 (posterior mean) vs the constant-mean baseline, and part accuracy on
    contacted points, over the (first ``max_maps``) maps of each object."""
    model.eval()
    rec_sum = base_sum = 0.0
    count = 0
    acc_num = acc_den = 0.0
    per_object = {}
    g = torch_generator(rotate_seed, "contact-eval-rotation") if rotate_seed is not None else None
    for o in objs:
        R = random_rotations(1, g, dtype=torch.float64)[0] if g is not None else None
        feat = object_features(model, o, R)
        m = o.n_maps if max_maps is None else min(max_maps, o.n_maps)
        r_o = b_o = 0.0
        for s in range(0, m, chunk):
            c = o.contact[s:min(m, s + chunk)][None].to(feat.device)
            pt = o.part[s:min(m, s + chunk)][None].to(feat.device)
            rc, rp = model.reconstruct(feat, c, _one_hot(pt, model.cfg.n_parts))
            r_o += float((rc - c).abs().sum())
            b_o += float((c - train_mean).abs().sum())
            w = c
            acc_num += float(((rp.argmax(-1) == pt).float() * w).sum())
            acc_den += float(w.sum())
        n = m * o.contact.shape[1]
        per_object[o.object_id] = {"recon_l1": r_o / n, "baseline_l1": b_o / n}
        rec_sum += r_o
        base_sum += b_o
        count += n
    recon = rec_sum / max(count, 1)
    base = base_sum / max(count, 1)
    return {
        "recon_l1": recon,
        "baseline_l1": base,
        "improvement": 1.0 - recon / base if base > 0 else float("nan"),
        "part_accuracy": acc_num / acc_den if acc_den > 0 else float("nan"),
        "per_object": per_object,
    }


@torch.no_grad()
def sample_object(model: ContactCVAE, obj_points: torch.Tensor, obj_normals: torch.Tensor, k: int,
                  generator: torch.Generator, chunk: int = 64, rule: SampleConfig | None = None):
    """k maps of one object: contact (k, N), part probabilities (k, N, P) (numpy float32); with
    ``rule.opposed``, the opposed maps of up to ``rule.max_rounds`` rounds of k draws first
    (SampleConfig)."""
    from .pointnet2 import Geometry

    model.eval()
    dev = _device(model)
    pts, nrm = obj_points[None].to(dev), obj_normals[None].to(dev)
    feat = model.features(pts, nrm, Geometry.compute(pts, model.cfg))

    def draw():
        z_c, z_p = model.sample_latents(k, generator, dtype=feat.dtype)  # on the generator's device (CPU)
        cs, ps = [], []
        for s in range(0, k, chunk):
            c, p = model.decode(feat, z_c[:, s:s + chunk].to(dev), z_p[:, s:s + chunk].to(dev))
            cs.append(c.cpu())
            ps.append(p.cpu())
        return torch.cat(cs).numpy().astype(np.float32), torch.cat(ps).numpy().astype(np.float32)

    if rule is None or not rule.opposed:
        return draw()
    kept, rest = [], []
    for _ in range(rule.max_rounds):
        c, p = draw()
        ok = opposed_maps(obj_points.cpu().numpy(), c, p, rule.contact_threshold, rule.min_points, rule.min_opposition_deg)
        kept += [(c[i], p[i]) for i in np.flatnonzero(ok)]
        rest += [(c[i], p[i]) for i in np.flatnonzero(~ok)]
        if len(kept) >= k:
            break
    chosen = (kept + rest)[:k]
    return np.stack([c for c, _ in chosen]), np.stack([p for _, p in chosen])


def evaluate(model: ContactCVAE, objs: list[ObjectMaps], train_mean: float, cfg: EvalConfig = EvalConfig(),
             rule: SampleConfig | None = None) -> dict:
    """All acceptance numbers on ``objs`` (normally the held-out objects), the maps sampled as
    `cedex contact sample` does with ``rule``; the opposed share of the raw draws is reported too."""
    if not objs:
        return {"objects": []}
    rec = reconstruction(model, objs, train_mean)
    rec_rot = reconstruction(model, objs, train_mean, rotate_seed=cfg.seed)
    div, coh_s, coh_d, share_s, share_d = [], [], [], [], []
    per_object = {}
    for o in objs:
        g = torch_generator(cfg.seed, "contact-eval-sample", o.object_id)
        c, p = sample_object(model, o.points, o.normals, cfg.samples, g, rule=rule)
        if rule is not None and rule.opposed:  # the prior's own share, before the sampler's rule
            raw_c, raw_p = sample_object(model, o.points, o.normals, cfg.samples,
                                         torch_generator(cfg.seed, "contact-eval-sample", o.object_id))
        else:
            raw_c, raw_p = c, p
        d = mean_pairwise_l1(c)
        cs = part_coherence(o.points.numpy(), c, p, cfg.contact_threshold, cfg.coherence_radius, cfg.coherence_min_points)
        cd = part_coherence(o.points.numpy(), o.contact.numpy(), o.part.numpy(), cfg.contact_threshold,
                            cfg.coherence_radius, cfg.coherence_min_points)
        data_c = o.contact.numpy()
        per_object[o.object_id] = {
            **rec["per_object"][o.object_id], "diversity": d, "data_diversity": mean_pairwise_l1(data_c[: cfg.samples]),
            "sample_coherence": cs["mean_fraction"], "data_coherence": cd["mean_fraction"],
            "sample_contact_mean": float(c.mean()), "data_contact_mean": float(data_c.mean()),
            "sample_contact_area": float((c >= cfg.contact_threshold).mean()),
            "data_contact_area": float((data_c >= cfg.contact_threshold).mean()),
            "sample_opposed": float(opposed_maps(o.points.numpy(), c, p, cfg.contact_threshold,
                                                 cfg.coherence_min_points).mean()),
            "data_opposed": float(opposed_maps(o.points.numpy(), data_c, o.part.numpy(), cfg.contact_threshold,
                                               cfg.coherence_min_points).mean()),
            "raw_sample_opposed": float(opposed_maps(o.points.numpy(), raw_c, raw_p, cfg.contact_threshold,
                                                     cfg.coherence_min_points).mean()),
        }
        div.append(d)
        for lst, v in ((coh_s, cs), (coh_d, cd)):
            if v["pairs"]:
                lst.append(v["mean_fraction"])
        if cs["pairs"]:
            share_s.append(cs["coherent_share"])
        if cd["pairs"]:
            share_d.append(cd["coherent_share"])
    nan = float("nan")
    return {
        "objects": [o.object_id for o in objs],
        "train_contact_mean": train_mean,
        "recon_l1": rec["recon_l1"],
        "baseline_l1": rec["baseline_l1"],
        "improvement": rec["improvement"],
        "recon_l1_rotated": rec_rot["recon_l1"],
        "improvement_rotated": rec_rot["improvement"],
        "part_accuracy": rec["part_accuracy"],
        "diversity": float(np.mean(div)),
        "diversity_min": float(np.min(div)),
        "data_diversity": float(np.mean([v["data_diversity"] for v in per_object.values()])),
        "sample_contact_area": float(np.mean([v["sample_contact_area"] for v in per_object.values()])),
        "data_contact_area": float(np.mean([v["data_contact_area"] for v in per_object.values()])),
        "sample_opposed": float(np.mean([v["sample_opposed"] for v in per_object.values()])),
        "data_opposed": float(np.mean([v["data_opposed"] for v in per_object.values()])),
        "raw_sample_opposed": float(np.mean([v["raw_sample_opposed"] for v in per_object.values()])),
        "sample_rule": "opposed" if rule is not None and rule.opposed else "plain",
        "sample_coherence": float(np.mean(coh_s)) if coh_s else nan,
        "sample_coherent_share": float(np.mean(share_s)) if share_s else nan,
        "data_coherence": float(np.mean(coh_d)) if coh_d else nan,
        "data_coherent_share": float(np.mean(share_d)) if share_d else nan,
        "samples_per_object": cfg.samples,
        "per_object": per_object,
    }


def acceptance(report: dict) -> dict[str, bool]:
    """The targets (issue 5, then issue 13's denser ones), each True/False."""
    area, data_area = report.get("sample_contact_area", 0.0), report.get("data_contact_area", 0.0)
    return {
        "reconstruction_30pct_below_baseline": bool(report.get("improvement", 0) >= 0.30),
        "reconstruction_40pct_below_baseline": bool(report.get("improvement", 0) >= 0.40),
        "contact_area_within_25pct_of_data": bool(data_area > 0 and abs(area - data_area) <= 0.25 * data_area),
        "opposed_maps_at_least_0.8": bool(report.get("sample_opposed", 0) >= 0.8),
        "diversity_above_0.05": bool(report.get("diversity", 0) > 0.05),
        "part_coherence_at_least_0.8": bool(report.get("sample_coherence", 0) >= 0.8),
    }
