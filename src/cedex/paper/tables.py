"""The paper's tables from the settings' filtered files: ``tables.json`` and ``tables.md``.

The workflow's rule ``paper_tables`` calls :func:`write_tables` once every setting's filtered
files and the timed runs exist; the paths come from the shared layout (:mod:`cedex.layout`).
Definitions (the same as ``cedex stats``; :func:`cedex.stats.hand.hand_stats` computes them):

- success rate of a hand in a setting: successful grasps / grasps over all its objects pooled
  (reference profile; the strict profile beside it);
- diversity: the sample std over the successful grasps of all objects pooled, of each of
  [wrist xyz, wrist Euler XYZ, joints], averaged over dimensions (joint diversity: the joints only);
- an average over hands is the unweighted mean of the hands' values; "B/A/S" is over Barrett,
  Allegro and Shadow, the hands the published averages (success 88.7 %, diversity 0.512) are over.
"""

from __future__ import annotations

import csv
import json
import math
import platform
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..io.atomic import write_text_atomic
from ..layout import ResultsLayout
from . import published as P
from .config import (SETTING_LABELS, TABLE1_SETTINGS, TABLE3_LABELS, TABLE3_SETTINGS,
                     TABLE4_LABELS, TABLE4_SETTINGS)

TABLES_VERSION = 2
RATE_KEYS = ("success_rate", "success_rate_strict", "diversity", "joint_diversity", "diversity_mean_over_objects")


@dataclass(frozen=True)
class TablesSpec:
    """What the tables cover (the workflow's ``paper_tables`` params; JSON-able)."""

    results: str
    settings: list[str]
    hands: list[str]
    ablation_hands: list[str]
    objects: list[str]
    shards: dict[str, list[str]]  # shard -> objects: the settings' filter jobs (their benchmarks)
    timing_hands: list[str] = field(default_factory=list)
    timing_setting: str = "paper"
    split: str | None = None
    object_list: str = ""
    seed: int = 0
    config_files: list[str] = field(default_factory=list)
    contact: dict = field(default_factory=dict)  # checkpoint, maps

    @property
    def layout(self) -> ResultsLayout:
        return ResultsLayout(self.results)

    def hands_of(self, setting: str) -> list[str]:
        return self.hands if setting in TABLE1_SETTINGS else self.ablation_hands


def _mean(vals):
    vals = [v for v in vals if v is not None and not (isinstance(v, float) and math.isnan(v))]
    return float(np.mean(vals)) if vals else None


# ----------------------------------------------------------------------------- aggregation
def hand_setting_row(hand: str, filtered_paths: list[str]) -> dict:
    """One hand in one setting: success, strict success, diversity over the filtered files given."""
    from ..stats.hand import hand_stats

    s = hand_stats(hand, filtered_paths)
    div = s.get("diversity") or {}
    return {
        "hand": hand,
        "n_objects": s["n_objects"],
        "n_grasps": s["n_grasps"],
        "n_success": s["n_success"],
        "n_success_strict": s["n_success_strict"],
        "success_rate": s["success_rate"],
        "success_rate_strict": s["success_rate_strict"],
        "diversity": div.get("all"),
        "joint_diversity": div.get("joints"),
        "diversity_mean_over_objects": (s.get("diversity_mean_over_objects") or {}).get("all"),
        "penetration_mean_m": (s.get("penetration_m") or {}).get("mean"),
        "failure_reasons": s.get("failure_reasons", {}),
        # the other label sets, where the setting's filtered files have them (None otherwise)
        "success_rate_mujoco": (s.get("engines") or {}).get("mujoco_success_rate"),
        "success_rate_strict_mujoco": (s.get("engines") or {}).get("mujoco_success_rate_strict"),
        "engines_agreement": (s.get("engines") or {}).get("agreement"),
        "success_rate_dexgraspbench": (s.get("dexgraspbench") or {}).get("success_rate"),
    }


def average_row(rows: dict[str, dict], hands) -> dict:
    """Unweighted mean over ``hands`` of each rate and diversity (the hands not in ``rows`` left out)."""
    sel = [rows[h] for h in hands if h in rows]
    out = {k: _mean([r.get(k) for r in sel]) for k in RATE_KEYS}
    out["hands"] = [r["hand"] for r in sel]
    return out


def setting_rule(settings_file: str | Path) -> dict:
    """The optimiser settings of a setting that the tables print (its stage settings file, defaults filled)."""
    from ..optimize.config import OptimizeConfig
    from ..settings import section_of

    cfg = OptimizeConfig.from_dict(section_of(settings_file, "optimize"), settings_file)
    return {"selection": cfg.selection, "alignment": cfg.alignment, "physics_losses": cfg.physics_losses,
            "n_init": cfg.n_init, "top_k": cfg.top_k, "iterations": cfg.iterations,
            "penetration_iterations": cfg.penetration_iterations}


def _table_rows(settings, labels, rows, rules, hands, published_pct) -> dict:
    out = {"hands": list(hands), "rows": {}}
    for s in settings:
        if s in rows:
            out["rows"][s] = {"label": labels[s], "selection": rules[s]["selection"],
                              "per_hand": {h: rows[s][h] for h in hands if h in rows[s]},
                              "average": average_row(rows[s], hands),
                              "published_success_pct": published_pct.get(s)}
    out["order"] = list(out["rows"])  # the row order (the JSON is written with sorted keys)
    out["selection"] = sorted({r["selection"] for r in out["rows"].values()})
    return out


def collect(spec: TablesSpec) -> dict:
    """Every number of the tables (fractions; the published ones in %)."""
    L = spec.layout
    rules = {s: setting_rule(L.stage_config("optimize", s)) for s in spec.settings}
    rows = {s: {h: hand_setting_row(h, [L.filtered_file(h, o, s) for o in spec.objects]) for h in spec.hands_of(s)}
            for s in spec.settings}
    bas = [h for h in P.AVERAGE_HANDS if h in spec.hands]
    table1 = {"hands": list(spec.hands), "published_hands": bas, "order": [s for s in TABLE1_SETTINGS if s in rows],
              "rows": {s: {"label": SETTING_LABELS[s], "selection": rules[s]["selection"], "per_hand": rows[s],
                           "average": average_row(rows[s], spec.hands), "average_published_hands": average_row(rows[s], bas)}
                       for s in TABLE1_SETTINGS if s in rows}}
    table3 = _table_rows(TABLE3_SETTINGS, TABLE3_LABELS, rows, rules, spec.ablation_hands, P.TABLE3)
    table4 = _table_rows(TABLE4_SETTINGS, TABLE4_LABELS, rows, rules, spec.ablation_hands, P.TABLE4)
    av = [(s, r["average"]["success_rate"]) for s, r in table4["rows"].items()]
    table4["gains"] = {s: v - pv for (ps, pv), (s, v) in zip(av, av[1:]) if v is not None and pv is not None}
    if table4["gains"]:
        table4["largest_gain"] = max(table4["gains"], key=table4["gains"].get)
    return {"table1": table1, "table3": table3, "table4": table4, "timing": collect_timing(spec, rows),
            "by_setting": rows, "settings": {s: {"label": SETTING_LABELS[s], **rules[s], "hands": spec.hands_of(s)}
                                             for s in spec.settings}}


def benchmark_cpu_seconds(path: str | Path) -> float | None:
    """The CPU seconds of a job from its Snakemake benchmark file (column cpu_time), None if absent."""
    try:
        with open(path, newline="") as f:
            row = next(csv.DictReader(f, delimiter="\t"))
        return float(row["cpu_time"])
    except (OSError, StopIteration, KeyError, ValueError):
        return None


def collect_timing(spec: TablesSpec, rows: dict) -> dict:
    """Seconds and peak memory per 64 grasps (the timed runs); physics grasps/s/core: the grasps of
    the timing setting's filter jobs over those jobs' CPU seconds (Snakemake's benchmark files)."""
    L, s = spec.layout, spec.timing_setting
    hands: dict[str, dict] = {}
    for h in spec.timing_hands:
        p = Path(L.timing_file(h))
        if p.is_file():
            hands[h] = json.loads(p.read_text())
    for h in spec.hands_of(s) if s in rows else []:
        cpu = [benchmark_cpu_seconds(L.benchmark_file("filter", h, shard, setting=s)) for shard in spec.shards]
        r = rows[s][h]
        sim = r["n_grasps"] - int(r["failure_reasons"].get("penetration", 0))  # too deep at the start: not simulated
        row = hands.setdefault(h, {})
        row.update(physics_grasps=r["n_grasps"], physics_simulated=sim)
        if cpu and all(c is not None and c > 0 for c in cpu):
            row.update(physics_cpu_s=round(sum(cpu), 3), physics_grasps_per_s_per_core=r["n_grasps"] / sum(cpu),
                       physics_simulated_per_s_per_core=sim / sum(cpu))
    return {"hands": {h: hands[h] for h in spec.hands if h in hands}, "setting": s, "published": P.TIMING,
            "physics_device": f"{cpu_name()} (pybullet, one process per core)"}


def cpu_name() -> str:
    """The CPU's model name (``/proc/cpuinfo``), or what platform knows."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


# ----------------------------------------------------------------------------- provenance
def software_versions() -> dict:
    import subprocess
    from importlib import metadata

    from .. import __version__

    out = {"python": platform.python_version(), "cedex": __version__, "platform": platform.platform()}
    for pkg in ("torch", "pybullet", "numpy", "h5py", "trimesh", "snakemake"):
        try:
            out[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            out[pkg] = None
    try:
        r = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, timeout=10,
                           cwd=Path(__file__).resolve().parent)
        out["git_commit"] = r.stdout.strip() or None
    except (OSError, subprocess.SubprocessError):
        out["git_commit"] = None
    return out


def tables_document(spec: TablesSpec) -> dict:
    from ..digest import file_sha256

    ck = spec.contact.get("checkpoint")
    doc = {
        "tables_version": TABLES_VERSION,
        "generated_at": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "config_files": spec.config_files,
        "object_set": {"list": spec.object_list, "split": spec.split, "objects": spec.objects},
        "seed": spec.seed,
        "seeds": "each job derives its seed from (seed, stage, hand, object) (cedex.seeding.derive_seed): every "
                 "setting uses the same contact maps and initial poses",
        "contact_maps": {"checkpoint": ck, "checkpoint_sha256": file_sha256(ck) if ck and Path(ck).is_file() else None,
                         "maps": spec.contact.get("maps")},
        "software": software_versions(),
        "definitions": {
            "success_rate": "successful grasps / grasps, all objects pooled (fraction); reference profile, _strict: "
                            "strict profile",
            "diversity": "sample std over the successful grasps of all objects pooled, of each of [wrist xyz (m), "
                         "wrist Euler XYZ (rad), joints], averaged over dimensions",
            "average": "unweighted mean over hands; average_published_hands: Barrett, Allegro, Shadow",
            "physics_grasps_per_s_per_core": "grasps / CPU seconds of the filter jobs (Snakemake benchmark cpu_time)",
        },
        **collect(spec),
        "published": P.published(),
    }
    return _clean(doc)


def _clean(x):
    if isinstance(x, dict):
        return {str(k): _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    if isinstance(x, (np.floating, float)):
        v = float(x)
        return v if math.isfinite(v) else None
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


def write_tables(spec: TablesSpec, outputs: dict[str, str], plots: bool = True) -> dict:
    """Write ``outputs['json']``, ``outputs['md']`` and (``plots``) the plots; returns the document."""
    from .markdown import render_markdown

    doc = tables_document(spec)
    if plots:
        from .plots import write_plots

        doc["plots"] = [str(p) for p in write_plots(doc, {k: v for k, v in outputs.items() if k not in ("md", "json")})]
    doc["out"] = str(Path(outputs["md"]).parent)
    write_text_atomic(outputs["json"], json.dumps(doc, indent=2, sort_keys=True) + "\n")
    write_text_atomic(outputs["md"], render_markdown(doc))
    return doc
