"""``cedex contact train``: fit the contact CVAE to human contact files.

Writes, beside the checkpoint ``OUT.pt``: ``OUT.log`` (the log), ``OUT.losses.png`` (loss
curves and held-out L1 against the constant-mean baseline) and ``OUT.eval.json`` (the
held-out acceptance numbers). Training is deterministic for a seed on one machine and thread
count (initialisation, batches, rotations and the reparameterisation noise all come from
generators derived from ``train.seed``).
"""

from __future__ import annotations

import json
import logging
import math
import platform
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np
import torch

from ..errors import InputError
from ..human_parts import HUMAN_PARTS
from ..io.atomic import write_text_atomic
from ..seeding import derive_seed, torch_generator
from ..tensor_args import TensorArgs
from .checkpoint import save_checkpoint
from .config import ContactConfig, _plain, model_hash
from .data import BatchSampler, ObjectMaps, contact_mean, data_hash, expand_data_args, load_objects, split_objects
from .evaluate import acceptance, evaluate, reconstruction
from .model import ContactCVAE, parameter_count
from .prior import calibrate_sample_density, fit_latent_prior

log = logging.getLogger("cedex.contact.train")


@dataclass
class TrainResult:
    checkpoint: Path
    log: Path
    plot: Path
    report: Path
    steps: int
    seconds: float
    steps_per_s: float
    evaluation: dict
    history: list


def side_paths(out: Path) -> tuple[Path, Path, Path]:
    stem = out.with_suffix("")
    return Path(f"{stem}.log"), Path(f"{stem}.losses.png"), Path(f"{stem}.eval.json")


def plot_history(history: list[dict], path: Path, baseline: float | None = None) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tr = [h for h in history if h["kind"] == "train"]
    ev = [h for h in history if h["kind"] == "eval"]
    fig, ax = plt.subplots(1, 3, figsize=(13, 3.6))
    s = [h["step"] for h in tr]
    ax[0].plot(s, [h["l1"] for h in tr], label="train L1 (C^h)")
    if ev:
        ax[0].plot([h["step"] for h in ev], [h["recon_l1"] for h in ev], "o-", label="held-out reconstruction L1")
    if baseline is not None:
        ax[0].axhline(baseline, color="grey", ls="--", label="held-out constant-mean baseline")
    ax[0].set_xlabel("step"); ax[0].set_ylabel("L1"); ax[0].legend(fontsize=7); ax[0].set_ylim(bottom=0)
    ax[1].plot(s, [h["ce"] for h in tr], label="train CE (P^h, contact-weighted)")
    if ev:
        ax[1].plot([h["step"] for h in ev], [1 - h["part_accuracy"] for h in ev], "o-", label="held-out part error")
    ax[1].set_xlabel("step"); ax[1].set_yscale("log"); ax[1].legend(fontsize=7)
    ax[2].plot(s, [h["kl_contact"] for h in tr], label="KL z_c")
    ax[2].plot(s, [h["kl_part"] for h in tr], label="KL z_p")
    ax2 = ax[2].twinx()
    ax2.plot(s, [h["beta"] for h in tr], color="grey", ls=":", label="KL weight beta")
    ax2.set_ylim(0, 1.05)
    ax2.set_ylabel("KL weight beta (dotted)")
    ax[2].set_xlabel("step"); ax[2].set_ylabel("nats"); ax[2].legend(fontsize=7, loc="upper left")
    fig.suptitle("contact CVAE training")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".tmp-{path.name}")
    fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)
    tmp.replace(path)
    return path


def _progress(total: int, enabled: bool):
    from tqdm.auto import tqdm

    return tqdm(total=total, desc="contact train", unit="step", disable=not enabled, dynamic_ncols=True)


def train(data: Sequence[str | Path], out: str | Path, config: ContactConfig | None = None, *,
          epochs: int | None = None, steps: int | None = None, progress: bool = True,
          log_path: str | Path | None = None) -> TrainResult:
    """Train from scratch on the human contact files ``data`` (files, folders, globs)."""
    cfg = config or ContactConfig()
    out = Path(out)
    log_file, plot_file, report_file = side_paths(out)
    if log_path is not None:
        log_file = Path(log_path)
    log_file.parent.mkdir(parents=True, exist_ok=True)
    handler = logging.FileHandler(log_file, mode="w")
    handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(message)s"))
    log.addHandler(handler)
    log.setLevel(logging.INFO)
    propagate = log.propagate
    log.propagate = not progress  # with a progress bar the console shows the bar, the file the log
    try:
        return _train(data, out, cfg, epochs, steps, progress, log_file, plot_file, report_file)
    finally:
        log.propagate = propagate
        log.removeHandler(handler)
        handler.close()


def _train(data, out, cfg, epochs, steps, progress, log_file, plot_file, report_file) -> TrainResult:
    tc = cfg.train
    if tuple(cfg.model.part_names) != HUMAN_PARTS:
        raise InputError(None, "contact.model.part_names", "the 16 human parts in HUMAN_PARTS order", ", ".join(cfg.model.part_names))
    try:
        device = TensorArgs.from_config(tc.device).device
    except (RuntimeError, ValueError) as e:
        raise InputError(None, "contact.train.device", "cpu, cuda[:i] or auto", f"{tc.device} ({e})") from None
    files = expand_data_args(data)
    t_load = time.perf_counter()
    objs, empty = load_objects(files, cfg.model)
    if not objs:
        raise InputError(None, "contact.train_data", "at least one human contact file with maps",
                         f"{len(files)} files, all without maps (no grasp held)")
    train_objs, held = split_objects(objs, tc.holdout_objects, tc.val_fraction, tc.seed)
    dropped_unopposed = 0
    if tc.min_thumb_opposition_deg is not None:
        train_objs, dropped_unopposed = keep_opposed_maps(train_objs, tc.min_thumb_opposition_deg, cfg.eval)
        log.info("dropped %d training maps whose thumb is not more than %g degrees from another finger",
                 dropped_unopposed, tc.min_thumb_opposition_deg)
        if not train_objs:
            raise InputError(None, "contact.train.min_thumb_opposition_deg", "a bound that leaves training maps",
                             tc.min_thumb_opposition_deg)
    mean_c = contact_mean(train_objs)
    n_train_maps = sum(o.n_maps for o in train_objs)
    per_step = min(tc.objects_per_batch, len(train_objs)) * tc.maps_per_object
    steps_per_epoch = max(1, math.ceil(n_train_maps / per_step))
    total = steps or tc.steps or (epochs or tc.epochs) * steps_per_epoch
    digests = [o.sha256 for o in objs]
    dhash = data_hash(digests)
    log.info("data: %d files, %d objects (%d train, %d held out: %s), %d training maps; data hash %s; loaded in %.1f s",
             len(files), len(objs), len(train_objs), len(held), ", ".join(sorted({o.object_id for o in held})) or "none",
             n_train_maps, dhash, time.perf_counter() - t_load)
    if not held:
        log.warning("no held-out objects: the evaluation below is on the training objects")

    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(derive_seed(tc.seed, "contact-init"))
        model = ContactCVAE(cfg.model)
    model.to(device)
    n_params = parameter_count(model)
    log.info("model %s: %d parameters; %d steps (%d per epoch, %d maps per step); config %s",
             model_hash(cfg.model)[:12], n_params, total, steps_per_epoch, per_step, json.dumps(cfg.to_dict()))
    opt = torch.optim.Adam(model.parameters(), lr=tc.lr, weight_decay=tc.weight_decay)
    sched = torch.optim.lr_scheduler.LambdaLR(
        opt, lambda s: tc.lr_final_fraction + (1 - tc.lr_final_fraction) * 0.5 * (1 + math.cos(math.pi * min(s, total) / total)))
    g = torch_generator(tc.seed, "contact-train-batches")
    g_noise = torch_generator(tc.seed, "contact-train-noise")
    sampler = BatchSampler(train_objs, tc.objects_per_batch, tc.maps_per_object, g, tc.augment_rotation)
    anneal = max(1, int(tc.kl_anneal_fraction * total))
    history: list[dict] = []
    acc: dict[str, float] = {}
    n_acc = 0
    eval_objs = held or train_objs
    t0 = time.perf_counter()
    bar = _progress(total, progress)
    for step in range(1, total + 1):
        model.train()
        b = sampler()
        beta = min(1.0, step / anneal) if tc.kl_anneal_fraction > 0 else 1.0
        pts, nrm = b.points.to(device), b.normals.to(device)
        contact, part = b.contact.to(device), b.part.to(device)
        feat = model.features(pts, nrm, b.geometry.to(device))
        onehot = torch.nn.functional.one_hot(part, cfg.model.n_parts).to(feat.dtype)
        res = model(feat, contact, onehot, generator=g_noise)  # CPU noise, moved: same draws on any device
        loss, terms = model.loss(res, contact, part, beta, tc)
        if not torch.isfinite(loss):
            raise RuntimeError(f"contact CVAE training diverged at step {step} (loss {float(loss)}); lower train.lr")
        opt.zero_grad(set_to_none=True)
        loss.backward()
        if tc.grad_clip > 0:
            torch.nn.utils.clip_grad_norm_(model.parameters(), tc.grad_clip)
        opt.step()
        sched.step()
        for k, v in terms.items():
            acc[k] = acc.get(k, 0.0) + float(v)
        n_acc += 1
        if step % tc.log_every == 0 or step == total:
            row = {"kind": "train", "step": step, "beta": beta, "lr": sched.get_last_lr()[0],
                   **{k: v / n_acc for k, v in acc.items()}}
            history.append(row)
            log.info("step %d/%d loss %.4f l1 %.4f ce %.3f kl %.2f (c %.2f, p %.2f) beta %.2f lr %.2e",
                     step, total, row["loss"], row["l1"], row["ce"], row["kl"], row["kl_contact"], row["kl_part"], beta, row["lr"])
            bar.set_postfix(loss=f"{row['loss']:.4f}", l1=f"{row['l1']:.4f}", kl=f"{row['kl']:.1f}")
            acc, n_acc = {}, 0
        if step % tc.eval_every == 0 or step == total:
            r = reconstruction(model, eval_objs, mean_c, max_maps=tc.eval_maps_per_object)
            history.append({"kind": "eval", "step": step, "recon_l1": r["recon_l1"], "baseline_l1": r["baseline_l1"],
                            "improvement": r["improvement"], "part_accuracy": r["part_accuracy"]})
            log.info("held-out step %d: reconstruction L1 %.4f, constant-mean baseline %.4f (%.0f%% below), part accuracy %.3f",
                     step, r["recon_l1"], r["baseline_l1"], 100 * r["improvement"], r["part_accuracy"])
        bar.update(1)
    bar.close()
    seconds = time.perf_counter() - t0
    model.eval()
    model.to("cpu")
    prior = None
    if tc.fit_prior:
        prior = fit_latent_prior(model, train_objs)
        log.info("sampling prior fitted to the aggregate posterior of %d training maps: %s", n_train_maps, json.dumps(prior))
    density = None
    if tc.calibrate_density:
        density = calibrate_sample_density(model, train_objs, cfg.eval.samples, cfg.eval.contact_threshold, tc.seed,
                                           rule=cfg.sample)
        log.info("sampled maps' density calibrated on %d training objects: %s", density["objects"], json.dumps(density))
    report = evaluate(model, eval_objs, mean_c, cfg.eval, rule=cfg.sample)
    report["held_out"] = bool(held)
    report["acceptance"] = acceptance(report)
    log.info("final held-out evaluation: %s", json.dumps({k: v for k, v in report.items() if k != "per_object"}))
    stats = {
        "contact_mean": mean_c, "steps": total,
        "maps_per_step": per_step, "steps_per_epoch": steps_per_epoch, "parameters": n_params,
        "prior": prior or "standard normal", "objects_without_maps": empty,
        "density_calibration": density, "dropped_unopposed_maps": dropped_unopposed,
    }  # no timings, threads or host: same data and seed, same checkpoint bytes (those go to the log)
    log.info("trained %d steps in %.1f s (%.2f steps/s) with torch %s, %d threads, on %s", total, seconds,
             total / seconds, torch.__version__, torch.get_num_threads(), platform.machine())
    held_ids = {o.object_id for o in held}
    data_files = [{"name": Path(o.path).name, "object_id": o.object_id, "sha256": o.sha256, "maps": o.n_maps,
                   "split": o.split or "", "role": "heldout" if o.object_id in held_ids else "train"} for o in objs]
    save_checkpoint(out, model, cfg, data_hash=dhash, data_files=data_files, stats=_plain(stats), evaluation=report,
                    history=_plain(history))
    baseline = next((h["baseline_l1"] for h in reversed(history) if h["kind"] == "eval"), None)
    plot_history(history, plot_file, baseline)
    write_text_atomic(report_file, json.dumps({"stats": stats, "data_hash": dhash, "evaluation": report}, indent=2, default=_json))
    log.info("wrote %s (%.1f s, %.2f steps/s), %s, %s", out, seconds, total / seconds, plot_file, report_file)
    return TrainResult(out, log_file, plot_file, report_file, total, seconds, total / seconds, report, history)


def keep_opposed_maps(objs: list[ObjectMaps], min_deg: float, ecfg) -> tuple[list[ObjectMaps], int]:
    """The objects with only their maps whose thumb opposes another finger by more than
    ``min_deg`` (cedex.contact.evaluate.opposed_maps), objects left without maps dropped; and the
    number of maps dropped."""
    from dataclasses import replace as _replace

    from .evaluate import opposed_maps

    out, dropped = [], 0
    for o in objs:
        keep = opposed_maps(o.points.numpy(), o.contact.numpy(), o.part.numpy(), ecfg.contact_threshold,
                            ecfg.coherence_min_points, angle_deg=min_deg)
        dropped += int((~keep).sum())
        if keep.any():
            idx = torch.as_tensor(np.flatnonzero(keep))
            out.append(_replace(o, contact=o.contact[idx], part=o.part[idx]))
    return out, dropped


def _json(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    return str(o)
