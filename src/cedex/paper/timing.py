"""The timed optimisation of the paper's speed table: 64 grasps of one hand on one object.

One contact map (the object's first), aligned as in the timed setting (``paper``), times
``--grasps`` initial poses, that setting's iterations; a short warm-up run first
(allocator, first kernels). The workflow's rule ``paper_timing`` runs
``python -m cedex.paper.timing`` once per hand, in a job that holds every core of
the run (nothing else runs beside it), a fresh process so the peak memory is that hand's:
on CUDA the peak of ``torch.cuda.max_memory_allocated``, on the CPU the peak
resident set of the process (VmHWM, interpreter and torch included;
``rss_before_mib`` is the process before the timed run, for the increase).
Prints one JSON line.
"""

from __future__ import annotations

import argparse
import json
import resource
import sys
import time
from pathlib import Path


def _status_mib(field: str) -> float:
    """A ``/proc/self/status`` memory field (VmRSS: now; VmHWM: the peak of this process image) in MiB.

    VmHWM, not ``ru_maxrss``: after fork + exec Linux carries the parent's peak into ``ru_maxrss``,
    so a child of a big process would report its parent's size."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith(field + ":"):
                return int(line.split()[1]) / 1024
    except (OSError, ValueError, IndexError):
        pass
    return float(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss) / 1024 if field == "VmHWM" else float("nan")


def device_name(device: str) -> str:
    """A readable name of the torch device ``device`` (cpu, cuda, cuda:N, auto)."""
    import torch

    from .tables import cpu_name

    if device == "auto":
        device = "cuda" if torch.cuda.is_available() else "cpu"
    if device.startswith("cuda") and torch.cuda.is_available():
        return f"{torch.cuda.get_device_name(torch.device(device))} ({device})"
    return f"{cpu_name()} (cpu)"


def timed_optimization(hand: str, object_path: str, contacts_path: str, config, threads: int = 1) -> dict:
    import torch

    torch.set_num_threads(threads)
    from ..hands.model import HandModel
    from ..io.contacts import read_contacts
    from ..objects.record import ObjectRecord
    from ..optimize.optimizer import optimize_grasps
    from ..optimize.run import aligned_maps
    from ..tensor_args import TensorArgs

    ta = TensorArgs.from_config(config.device, config.dtype)
    model = HandModel.load(hand, ta)
    rec = ObjectRecord.load(object_path)
    maps = read_contacts(contacts_path, n_points=rec.points.shape[0])
    pts = torch.as_tensor(rec.points, dtype=torch.float64)
    aligned = aligned_maps(model, pts, maps.contact[:1], maps.part[:1], config.alignment)
    sdf = rec.sdf(ta)
    keys = (model.name, rec.object_id, "timing")
    optimize_grasps(model, pts, sdf, aligned, config.with_(iterations=3, penetration_iterations=1), seed_keys=keys)
    cuda = ta.device.type == "cuda"
    if cuda:
        torch.cuda.synchronize()
        torch.cuda.reset_peak_memory_stats()
    rss_before = _status_mib("VmRSS")
    t0, c0 = time.perf_counter(), time.process_time()
    res = optimize_grasps(model, pts, sdf, aligned, config, seed_keys=keys)
    if cuda:
        torch.cuda.synchronize()
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    n = config.n_init
    row = {
        "hand": model.name,
        "device": str(ta.device),
        "device_name": device_name(str(ta.device)),
        "threads": threads,
        "grasps": n,
        "iterations": config.iterations + config.penetration_iterations,
        "object_points": int(pts.shape[0]),
        "dof": model.dof,
        "wall_s": round(wall, 3),
        "cpu_s": round(cpu, 3),
        "s_per_64_grasps": round(wall * 64 / n, 3),
        "peak_rss_mib": round(_status_mib("VmHWM"), 1),
        "rss_before_mib": round(rss_before, 1),
        "best_energy": float(res.energy.min()),
    }
    if cuda:
        row["peak_gpu_mib"] = round(torch.cuda.max_memory_allocated() / 2**20, 1)
        row["peak_memory_mib"] = row["peak_gpu_mib"]
        row["memory_kind"] = "GPU (torch.cuda.max_memory_allocated)"
    else:
        row["peak_memory_mib"] = row["peak_rss_mib"]
        row["memory_kind"] = "peak RSS of the process (CPU)"
    import os

    row["load_average"] = [round(x, 2) for x in os.getloadavg()]
    return row


def main(argv=None) -> int:
    from ..optimize.config import OptimizeConfig
    from ..settings import stage_settings

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--hand", required=True)
    ap.add_argument("--object", required=True)
    ap.add_argument("--contacts", required=True)
    ap.add_argument("--config", required=True, help="the setting's optimize settings (YAML, 'optimize:' mapping)")
    ap.add_argument("--grasps", type=int, default=64, help="initial poses timed (default 64)")
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args(argv)
    cfg = OptimizeConfig.from_dict(stage_settings("optimize", a.config), a.config)
    cfg = cfg.with_(n_init=a.grasps, top_k=min(cfg.top_k, a.grasps))
    print(json.dumps(timed_optimization(a.hand, a.object, a.contacts, cfg, a.threads)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
