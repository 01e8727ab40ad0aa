"""The work of ``cedex bench``, cut into units that each leave files behind.

A unit is finished when its marker JSON exists, records the same key hash and
its outputs exist; the marker is written (atomically) after the outputs, which
the stage writers also write atomically. The key of a unit holds everything
its result depends on, including its inputs' keys, so changing a setting
redoes exactly the units it changes and a rerun with the same settings does
no work.

Layout under the output folder (``results/paper``)::

    objects/{object}.h5 (+ .json)            object files (cedex objects prepare)
    contacts/{object}.h5 (+ .json)           K human contact maps (cedex contact sample)
    grasps/{setting}/{hand}/{object}.h5 (+ .json)    optimised grasps (cedex optimize)
    filtered/{setting}/{hand}/{object}.h5    the physics test (cedex filter)
    units/{setting}/{hand}/{object}.json     the unit marker: counts and timings
    timing/{hand}.json                       the timed optimisation of 64 grasps
    logs/...                                 one log per unit; bench.log the run's log
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import platform
import resource
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from ..digest import file_sha256
from ..errors import InputError
from ..io.atomic import write_text_atomic
from ..io.h5read import open_h5
from .config import SETTINGS, PaperConfig

log = logging.getLogger(__name__)

MARKER_VERSION = 1


def key_hash(key: dict) -> str:
    return hashlib.sha256(json.dumps(key, sort_keys=True, default=str).encode()).hexdigest()



def cpu_name() -> str:
    """The CPU's model name (``/proc/cpuinfo``), or what platform knows."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def device_name(device: str) -> str:
    """A readable name of the torch device ``device`` (cpu, cuda, cuda:N, auto)."""
    import torch

    if device == "auto":
        device = "cuda" if torch.cuda.is_available() else "cpu"
    if device.startswith("cuda") and torch.cuda.is_available():
        return f"{torch.cuda.get_device_name(torch.device(device))} ({device})"
    return f"{cpu_name()} (cpu)"


def cpu_seconds() -> float:
    """CPU seconds of this process and of its children that have ended (e.g. a filter's worker pool)."""
    me, ch = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + ch.ru_utime + ch.ru_stime


# ----------------------------------------------------------------------------- layout
@dataclass(frozen=True)
class Layout:
    root: Path

    def object_file(self, o: str) -> Path:
        return self.root / "objects" / f"{o}.h5"

    def contacts_file(self, o: str) -> Path:
        return self.root / "contacts" / f"{o}.h5"

    def grasps_file(self, s: str, h: str, o: str) -> Path:
        return self.root / "grasps" / s / h / f"{o}.h5"

    def filtered_file(self, s: str, h: str, o: str) -> Path:
        return self.root / "filtered" / s / h / f"{o}.h5"

    def unit_marker(self, s: str, h: str, o: str) -> Path:
        return self.root / "units" / s / h / f"{o}.json"

    def timing_file(self, h: str) -> Path:
        return self.root / "timing" / f"{h}.json"

    def log_file(self, *parts: str) -> Path:
        return self.root.joinpath("logs", *parts[:-1], f"{parts[-1]}.log")

    @property
    def bench_log(self) -> Path:
        return self.root / "bench.log"

    @property
    def manifest(self) -> Path:
        return self.root / "units.json"

    @property
    def tables_md(self) -> Path:
        return self.root / "tables.md"

    @property
    def tables_json(self) -> Path:
        return self.root / "tables.json"

    @property
    def plots_dir(self) -> Path:
        return self.root / "plots"


@dataclass(frozen=True)
class RunOptions:
    """How the work runs (results do not depend on these)."""

    threads: int = 1  # torch CPU threads per unit
    filter_workers: int = 1  # physics-test processes per unit
    progress: bool = False


# ----------------------------------------------------------------------------- units
def read_marker(path: Path) -> dict | None:
    try:
        return json.loads(path.read_text())
    except (OSError, json.JSONDecodeError):
        return None


@dataclass(frozen=True)
class Unit:
    """One piece of work: ``kind`` names the stage; ``deps`` the names of the units it needs."""

    kind: str  # object | contacts | grasps | timing
    name: str  # unique, e.g. "grasps/main/allegro/cube_s"
    key: dict
    marker: str
    outputs: tuple[str, ...]
    deps: tuple[str, ...]
    log: str
    args: dict

    @property
    def key_hash(self) -> str:
        return key_hash(self.key)

    def done(self) -> bool:
        m = read_marker(Path(self.marker))
        return (m is not None and m.get("key_hash") == self.key_hash
                and all(Path(p).exists() for p in self.outputs))

    def record(self) -> dict | None:
        m = read_marker(Path(self.marker))
        return m if m is not None and m.get("key_hash") == self.key_hash else None


def _finish(unit: Unit, info: dict) -> dict:
    rec = {"marker_version": MARKER_VERSION, "unit": unit.name, "kind": unit.kind, "key_hash": unit.key_hash,
           "key": unit.key, "outputs": list(unit.outputs), "finished_at": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
           "host": platform.node(), **info}
    write_text_atomic(unit.marker, json.dumps(rec, indent=2, sort_keys=True, default=str) + "\n")
    return rec


# ----------------------------------------------------------------------------- planning
def select_objects(cfg: PaperConfig):
    """The evaluation objects (ObjectEntry list) of the config, in the list's order."""
    from ..objects.object_list import read_object_list

    entries = read_object_list(cfg.objects)
    if cfg.object_ids is not None:
        known = {e.object_id for e in entries}
        unknown = [o for o in cfg.object_ids if o not in known]
        if unknown:
            raise InputError(cfg.file or "--objects", "paper.object_ids", f"object ids of {cfg.objects}",
                             ", ".join(unknown))
        want = set(cfg.object_ids)
        entries = [e for e in entries if e.object_id in want]
    elif cfg.split != "all":
        entries = [e for e in entries if e.split == cfg.split]
    if not entries:
        raise InputError(cfg.file, "paper.split", f"a split with objects in {cfg.objects}", cfg.split)
    return entries


def _source_key(entry) -> dict:
    src = {"path": entry.path, "unit": entry.unit, "scale": entry.scale}
    p = Path(entry.resolved)
    if p.is_file():
        src["sha256"] = file_sha256(p)
    return src


def _jsonable(x):
    return json.loads(json.dumps(x, default=str))


def plan(cfg: PaperConfig, layout: Layout, need_checkpoint: bool = True) -> list[Unit]:
    """Every unit of the run, in an order that respects dependencies."""
    from dataclasses import asdict

    from ..hands.registry import resolve_spec_path

    entries = select_objects(cfg)
    ingest = cfg.ingest_config()
    if "seed" not in cfg.ingest:
        ingest = ingest.with_(seed=cfg.seed)
    ingest_d = _jsonable(asdict(ingest))
    ck_sha = None
    ck_path = None
    if need_checkpoint and cfg.contact.files is None:
        from ..contact.checkpoint import resolve_checkpoint

        ck_path = str(resolve_checkpoint(cfg.contact.checkpoint))
        ck_sha = file_sha256(ck_path)
    specs = {}
    for h in dict.fromkeys(list(cfg.hands)):
        p = resolve_spec_path(h)
        specs[h] = {"hand": h, "spec_sha256": file_sha256(p)}
    sim_d = _jsonable(cfg.sim_config().to_dict())
    units: list[Unit] = []
    obj_keys, con_keys = {}, {}
    for e in entries:
        o = e.object_id
        k = {"stage": "object", "object": o, "source": _source_key(e), "ingest": ingest_d}
        obj_keys[o] = key_hash(k)
        units.append(Unit("object", f"object/{o}", k, str(layout.object_file(o).with_suffix(".json")),
                          (str(layout.object_file(o)),), (), str(layout.log_file("objects", o)),
                          {"entry": e, "ingest": ingest, "out": str(layout.object_file(o))}))
    for e in entries:
        o = e.object_id
        k = {"stage": "contacts", "object": o, "object_key": obj_keys[o], "checkpoint_sha256": ck_sha,
             "k": cfg.contact.k, "seed": cfg.seed}
        args = {"object": str(layout.object_file(o)), "out": str(layout.contacts_file(o)),
                "checkpoint": ck_path, "k": cfg.contact.k, "seed": cfg.seed, "source": None}
        if cfg.contact.files is not None:
            src = Path(cfg.contact.files) / f"{o}.h5"
            if not src.is_file():
                raise InputError(src, None, f"a contact file of object '{o}' (paper.contact.files: "
                                 f"{cfg.contact.files}/{{object}}.h5)", "no such file")
            k.update(checkpoint_sha256=None, source=str(src), source_sha256=file_sha256(src))
            args.update(checkpoint=None, source=str(src))
        con_keys[o] = key_hash(k)
        units.append(Unit("contacts", f"contacts/{o}", k, str(layout.contacts_file(o).with_suffix(".json")),
                          (str(layout.contacts_file(o)),), (f"object/{o}",), str(layout.log_file("contacts", o)),
                          args))
    for s in cfg.settings():
        ocfg = cfg.optimize_config(s)
        ocfg_d = _jsonable(ocfg.to_dict())
        for h in cfg.hands_of(s):
            for e in entries:
                o = e.object_id
                k = {"stage": "grasps", "setting": s, "alignment": SETTINGS[s][0], "physics_losses": SETTINGS[s][1],
                     **specs[h], "object": o, "object_key": obj_keys[o], "contacts_key": con_keys[o],
                     "optimize": ocfg_d, "sim": sim_d}
                units.append(Unit(
                    "grasps", f"grasps/{s}/{h}/{o}", k, str(layout.unit_marker(s, h, o)),
                    (str(layout.grasps_file(s, h, o)), str(layout.filtered_file(s, h, o))),
                    (f"object/{o}", f"contacts/{o}"), str(layout.log_file(s, h, o)),
                    {"hand": h, "object": str(layout.object_file(o)), "contacts": str(layout.contacts_file(o)),
                     "grasps": str(layout.grasps_file(s, h, o)), "filtered": str(layout.filtered_file(s, h, o)),
                     "optimize": ocfg, "sim": cfg.sim_config(), "setting": s, "object_id": o}))
    if cfg.timing.enabled:
        o = entries[0].object_id
        ocfg = cfg.optimize_config("main")
        n = cfg.timing.grasps
        tcfg = ocfg.with_(n_init=n, top_k=min(ocfg.top_k, n))
        for h in cfg.timing_hands:
            k = {"stage": "timing", **specs[h], "object": o, "object_key": obj_keys[o], "contacts_key": con_keys[o],
                 "optimize": _jsonable(tcfg.to_dict()), "grasps": n}
            units.append(Unit("timing", f"timing/{h}", k, str(layout.timing_file(h)), (), (f"object/{o}", f"contacts/{o}"),
                              str(layout.log_file("timing", h)),
                              {"hand": h, "object": str(layout.object_file(o)), "contacts": str(layout.contacts_file(o)),
                               "optimize": tcfg, "object_id": o}))
    return units


# ----------------------------------------------------------------------------- running
class _UnitLog:
    """Send the ``cedex`` loggers' records to the unit's own log file while it runs."""

    def __init__(self, path: str):
        self.path = Path(path)

    def __enter__(self):
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.handler = logging.FileHandler(self.path, mode="a")
        self.handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s"))
        self.logger = logging.getLogger("cedex")
        self.old = (self.logger.propagate, self.logger.level)
        self.logger.addHandler(self.handler)
        self.logger.propagate = False
        self.logger.setLevel(logging.INFO)
        return self

    def __exit__(self, *exc):
        if exc[0] is not None:
            import traceback

            self.handler.stream.write("".join(traceback.format_exception(*exc)))
        self.logger.removeHandler(self.handler)
        self.logger.propagate, lvl = self.old
        self.logger.setLevel(lvl)
        self.handler.close()
        return False


def run_unit(unit: Unit, opts: RunOptions) -> dict:
    """Do one unit's work and write its marker (in this process); returns the marker's record."""
    from ..perturb import set_threads

    set_threads(max(1, opts.threads))
    with _UnitLog(unit.log):
        log.info("unit %s: start", unit.name)
        fn = {"object": _run_object, "contacts": _run_contacts, "grasps": _run_grasps, "timing": _run_timing}[unit.kind]
        info = fn(unit, opts)
        rec = _finish(unit, info)
        log.info("unit %s: done", unit.name)
    return rec


def _run_object(unit: Unit, opts: RunOptions) -> dict:
    from ..objects.prepare import prepare_entry

    a = unit.args
    t0 = time.perf_counter()
    rec = prepare_entry(a["entry"], Path(a["out"]).parent, a["ingest"])
    return {"object": rec.object_id, "mass_kg": float(rec.mass), "volume_m3": float(rec.volume),
            "seconds": round(time.perf_counter() - t0, 3)}


def _run_contacts(unit: Unit, opts: RunOptions) -> dict:
    a = unit.args
    t0 = time.perf_counter()
    if a.get("source"):
        info = copy_contacts(a["source"], a["object"], a["out"], a["k"])
    else:
        from ..contact.sample import sample_to_file

        sample_to_file(a["object"], a["out"], a["checkpoint"], k=a["k"], seed=a["seed"])
        info = {"checkpoint": a["checkpoint"]}
    return {"k": a["k"], "seed": a["seed"], **info, "seconds": round(time.perf_counter() - t0, 3)}


def copy_contacts(source: str, object_path: str, out: str, k: int) -> dict:
    """``k`` maps of a contact or human contact file (evenly spread over its maps) as a contact file.

    The file's points, where it has them, must be the object file's (else the maps would not line up)."""
    import h5py
    import numpy as np

    from ..io.contacts import ContactMaps, read_contacts, write_contacts
    from ..objects.record import ObjectRecord

    rec = ObjectRecord.load(object_path)
    maps = read_contacts(source, n_points=rec.points.shape[0])
    with open_h5(source, "contact") as f:
        pts = np.asarray(f["points"]) if "points" in f else None
    if pts is not None and (pts.shape != rec.points.shape or np.abs(pts - rec.points).max() > 1e-5):
        raise InputError(source, "points", f"the surface points of {object_path} (the maps must line up with them)",
                         "other points")
    M = maps.count
    if M < k:
        raise InputError(source, "contact", f"at least paper.contact.k = {k} maps", f"{M} maps")
    idx = np.unique(np.round(np.linspace(0, M - 1, k)).astype(int))
    write_contacts(out, ContactMaps(contact=maps.contact[idx], part=maps.part[idx], part_names=maps.part_names),
                   attrs={"object_id": rec.object_id, "generator": "cedex bench (maps copied)", "source": source,
                          "source_maps": idx.astype(np.int64)})
    return {"source": source, "source_maps": idx.tolist()}


def _run_grasps(unit: Unit, opts: RunOptions) -> dict:
    """contacts -> optimize -> filter for one (setting, hand, object); the grasps file keeps a sidecar
    so a unit killed during its physics test does not optimise again."""
    import numpy as np

    from ..optimize.run import run_optimize
    from ..sim.run import run_filter

    a = unit.args
    gpath, fpath = Path(a["grasps"]), Path(a["filtered"])
    side = gpath.with_suffix(".json")
    kh = unit.key_hash
    prev = read_marker(side)
    if prev is not None and prev.get("key_hash") == kh and gpath.exists():
        opt_info = prev["optimize"]
        log.info("%s: grasps already optimised (%s)", unit.name, gpath)
    else:
        w0, c0 = time.perf_counter(), cpu_seconds()
        res = run_optimize(a["hand"], a["object"], a["contacts"], gpath, a["optimize"], progress=opts.progress)
        opt_info = {"seconds": round(time.perf_counter() - w0, 3), "cpu_s": round(cpu_seconds() - c0, 3),
                    "grasps": int(len(res.energy)), "poses": int(len(res.all_energy.reshape(-1))),
                    "energy_min": float(np.min(res.energy)) if len(res.energy) else None,
                    "energy_median": float(np.median(res.energy)) if len(res.energy) else None}
        write_text_atomic(side, json.dumps({"key_hash": kh, "optimize": opt_info}, indent=2, sort_keys=True) + "\n")
    w0, c0 = time.perf_counter(), cpu_seconds()
    fres = run_filter(a["hand"], gpath, a["object"], fpath, a["sim"], workers=opts.filter_workers,
                      progress=opts.progress)
    fwall, fcpu = time.perf_counter() - w0, cpu_seconds() - c0
    G = int(len(fres.penetration_m))
    from collections import Counter

    reasons = Counter(fres.profiles["reference"].failure_reason)
    return {
        "setting": a["setting"], "hand": a["hand"], "object": a["object_id"],
        "alignment": a["optimize"].alignment, "physics_losses": a["optimize"].physics_losses,
        "n_grasps": G, "n_success": int(fres.success.sum()), "n_success_strict": int(fres.success_strict.sum()),
        "failure_reasons": dict(sorted(reasons.items())),
        "optimize": opt_info,
        "filter": {"seconds": round(fwall, 3), "cpu_s": round(fcpu, 3), "workers": opts.filter_workers,
                   "grasps_per_s_per_core": round(G / fcpu, 4) if fcpu > 0 else None},
        "cpu": cpu_name(), "threads": opts.threads, "load_average": [round(x, 2) for x in os.getloadavg()],
    }


def _run_timing(unit: Unit, opts: RunOptions) -> dict:
    """The timed optimisation, in a fresh process (its peak memory is this hand's alone)."""
    a = unit.args
    cmd = [sys.executable, "-m", "cedex.paper.timing", "--hand", a["hand"], "--object", a["object"],
           "--contacts", a["contacts"], "--config-json", json.dumps(a["optimize"].to_dict()),
           "--threads", str(opts.threads)]
    env = dict(os.environ, OMP_NUM_THREADS=str(opts.threads), MKL_NUM_THREADS=str(opts.threads))
    r = subprocess.run(cmd, capture_output=True, text=True, env=env)
    for line in r.stderr.splitlines():
        log.info("timing: %s", line)
    if r.returncode != 0:
        raise RuntimeError(f"timed optimisation of {a['hand']} failed (exit {r.returncode}): "
                           f"{r.stderr.strip().splitlines()[-1] if r.stderr.strip() else ''}")
    row = json.loads(r.stdout.strip().splitlines()[-1])
    row["object"] = a["object_id"]
    return row
