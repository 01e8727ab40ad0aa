"""The paper's tables from the finished units: ``tables.json`` and ``tables.md``.

Definitions (the same as ``cedex stats``; :func:`cedex.stats.hand.hand_stats` computes them):

- success rate of a hand in a setting: successful grasps / grasps over all its
  evaluation objects pooled (reference profile; the strict profile beside it);
- diversity: the sample std over the successful grasps of all objects pooled, of each
  of [wrist xyz, wrist Euler XYZ, joints], averaged over dimensions (joint diversity:
  the joints only);
- an average over hands is the unweighted mean of the hands' values (as the papers
  average); "average (B/A/S)" is over Barrett, Allegro and Shadow, the hands the
  published average is taken over.

A hand x setting whose units are not all finished is aggregated over the finished
ones and marked incomplete.
"""

from __future__ import annotations

import json
import math
import platform
from pathlib import Path

import numpy as np

from ..io.atomic import write_text_atomic
from . import published as P
from .config import TABLE3_SETTINGS, TABLE4_SETTINGS, PaperConfig
from .units import Layout, Unit, cpu_name

TABLES_VERSION = 1
HAND_LABELS = {"barrett": "Barrett", "allegro": "Allegro", "shadow": "Shadow", "robotiq3f": "Robotiq-3F", "leap": "LEAP"}
SETTING_LABELS = {
    "main": "CEDex (aligned, all physics losses)",
    "agnostic": "without kinematic alignment (hand-agnostic maps)",
    "physics_none": "no physics losses",
    "physics_spf": "SPF",
    "physics_spf_erf": "SPF + ERF",
}
TABLE3_LABELS = {"main": "with alignment", "agnostic": "without alignment"}
TABLE4_LABELS = {"physics_none": "none", "physics_spf": "SPF", "physics_spf_erf": "SPF + ERF", "main": "SPF + ERF + SRF (all)"}


def hand_label(h: str) -> str:
    return HAND_LABELS.get(h, h)


def _mean(vals):
    vals = [v for v in vals if v is not None and not (isinstance(v, float) and math.isnan(v))]
    return float(np.mean(vals)) if vals else None


# ----------------------------------------------------------------------------- aggregation
def hand_setting_row(hand: str, filtered_paths: list[str], expected_objects: int) -> dict:
    """One hand in one setting: success, strict success, diversity over the filtered files given."""
    from ..stats.hand import hand_stats

    if not filtered_paths:
        return {"hand": hand, "n_objects": 0, "expected_objects": expected_objects, "complete": False,
                "n_grasps": 0, "n_success": 0, "n_success_strict": 0, "success_rate": None,
                "success_rate_strict": None, "diversity": None, "joint_diversity": None,
                "diversity_mean_over_objects": None, "success_rate_mean_over_objects": None,
                "penetration_mean_m": None, "failure_reasons": {}}
    s = hand_stats(hand, filtered_paths)
    div = s.get("diversity") or {}
    return {
        "hand": hand,
        "n_objects": s["n_objects"],
        "expected_objects": expected_objects,
        "complete": s["n_objects"] == expected_objects,
        "n_grasps": s["n_grasps"],
        "n_success": s["n_success"],
        "n_success_strict": s["n_success_strict"],
        "success_rate": s["success_rate"],
        "success_rate_strict": s["success_rate_strict"],
        "success_rate_mean_over_objects": s.get("success_rate_mean_over_objects"),
        "diversity": div.get("all"),
        "joint_diversity": div.get("joints"),
        "diversity_mean_over_objects": (s.get("diversity_mean_over_objects") or {}).get("all"),
        "penetration_mean_m": (s.get("penetration_m") or {}).get("mean"),
        "failure_reasons": s.get("failure_reasons", {}),
    }


def average_row(rows: dict[str, dict], hands=None) -> dict:
    """Unweighted mean over ``hands`` (default all) of each rate and diversity."""
    sel = [rows[h] for h in (hands or rows) if h in rows]
    out = {k: _mean([r.get(k) for r in sel]) for k in
           ("success_rate", "success_rate_strict", "diversity", "joint_diversity", "diversity_mean_over_objects")}
    out["hands"] = [r["hand"] for r in sel if r.get("success_rate") is not None]
    return out


def collect(cfg: PaperConfig, layout: Layout, units: list[Unit]) -> dict:
    """Every number of the tables (fractions; the published ones in %) from the finished units."""
    n_obj = len({u.key["object"] for u in units if u.kind == "object"})
    grasp_units = [u for u in units if u.kind == "grasps"]
    by_sh: dict[tuple[str, str], list[Unit]] = {}
    for u in grasp_units:
        by_sh.setdefault((u.key["setting"], u.key["hand"]), []).append(u)
    rows: dict[str, dict[str, dict]] = {}
    records: dict[str, dict] = {}
    for (s, h), us in by_sh.items():
        paths = []
        for u in us:
            rec = u.record()
            if rec is not None and Path(u.args["filtered"]).exists():
                paths.append(u.args["filtered"])
                records[u.name] = rec
        rows.setdefault(s, {})[h] = hand_setting_row(h, sorted(paths), len(us))

    main = rows.get("main", {})
    table1 = {
        "setting": "main",
        "hands": {h: main[h] for h in cfg.hands if h in main},
        "average": average_row(main, cfg.hands),
        "average_published_hands": average_row(main, [h for h in P.AVERAGE_HANDS if h in cfg.hands]),
    }

    def ablation(settings, labels, pub):
        hands = list(cfg.ablation_hands)
        out = {"hands": hands, "rows": {}}
        for s in settings:
            if s not in rows:
                continue
            r = rows[s]
            out["rows"][s] = {"label": labels[s], "per_hand": {h: r[h] for h in hands if h in r},
                              "average": average_row(r, hands), "published_success_pct": pub.get(s)}
        out["order"] = list(out["rows"])  # the table's row order (JSON objects are written with sorted keys)
        return out

    table3 = ablation(TABLE3_SETTINGS, TABLE3_LABELS, P.TABLE3)
    table4 = ablation(TABLE4_SETTINGS, TABLE4_LABELS, P.TABLE4)
    if table4["rows"]:
        av = {s: r["average"]["success_rate"] for s, r in table4["rows"].items()}
        gains = {}
        prev = None
        for s in TABLE4_SETTINGS:
            if s in av and av[s] is not None:
                if prev is not None and av[prev] is not None:
                    gains[s] = av[s] - av[prev]
                prev = s
        table4["gains"] = gains  # success gained by adding each loss, over the row above
        if gains:
            table4["largest_gain"] = max(gains, key=gains.get)
    timing = collect_timing(cfg, layout, units, records)
    return {"table1": table1, "table3": table3, "table4": table4, "timing": timing,
            "by_setting": {s: {h: r for h, r in rr.items()} for s, rr in rows.items()},
            "units": {"total": len(units), "done": sum(1 for u in units if u.done()),
                      "missing": [u.name for u in units if not u.done()]},
            "n_objects": n_obj}


def collect_timing(cfg: PaperConfig, layout: Layout, units: list[Unit], records: dict[str, dict]) -> dict:
    """Seconds and peak memory per 64 grasps (the timed runs); physics grasps/s/core (the main setting's
    physics tests: grasps / CPU seconds of the filter, penetration and coverage included)."""
    hands = {}
    for u in units:
        if u.kind == "timing":
            rec = u.record()
            if rec is not None:
                hands.setdefault(u.key["hand"], {}).update({k: rec.get(k) for k in (
                    "s_per_64_grasps", "wall_s", "grasps", "iterations", "peak_memory_mib", "memory_kind",
                    "peak_rss_mib", "rss_before_mib", "peak_gpu_mib", "device", "device_name", "threads",
                    "load_average", "object")})
    phys: dict[str, dict] = {}
    for name, rec in records.items():
        if rec.get("setting") != "main":
            continue
        h = rec["hand"]
        p = phys.setdefault(h, {"grasps": 0, "simulated": 0, "cpu_s": 0.0, "wall_s": 0.0, "optimize_s": 0.0,
                                "optimize_poses": 0})
        p["grasps"] += int(rec.get("n_grasps", 0))
        # grasps too deep in the object at the start are not simulated (failure "penetration")
        p["simulated"] += int(rec.get("n_grasps", 0)) - int((rec.get("failure_reasons") or {}).get("penetration", 0))
        p["cpu_s"] += float((rec.get("filter") or {}).get("cpu_s") or 0.0)
        p["wall_s"] += float((rec.get("filter") or {}).get("seconds") or 0.0)
        p["optimize_s"] += float((rec.get("optimize") or {}).get("seconds") or 0.0)
        p["optimize_poses"] += int((rec.get("optimize") or {}).get("poses") or 0)
        p["cpu"] = rec.get("cpu")
    for h, p in phys.items():
        row = hands.setdefault(h, {})
        row["physics_grasps"] = p["grasps"]
        row["physics_cpu_s"] = round(p["cpu_s"], 3)
        row["physics_grasps_per_s_per_core"] = p["grasps"] / p["cpu_s"] if p["cpu_s"] > 0 else None
        row["physics_simulated"] = p["simulated"]
        row["physics_simulated_per_s_per_core"] = p["simulated"] / p["cpu_s"] if p["cpu_s"] > 0 else None
        row["physics_cpu"] = p.get("cpu")
        # the harness's own optimisation runs, per 64 initial poses (a second estimate beside the timed run)
        row["bench_optimize_s_per_64_poses"] = 64 * p["optimize_s"] / p["optimize_poses"] if p["optimize_poses"] else None
    ordered = {h: hands[h] for h in list(cfg.hands) if h in hands}
    devs = sorted({r.get("device_name") for r in ordered.values() if r.get("device_name")})
    return {"hands": ordered, "devices": devs, "physics_device": cpu_name() + " (pybullet, one process per core)",
            "published": P.TIMING}


# ----------------------------------------------------------------------------- provenance
def software_versions() -> dict:
    from importlib import metadata

    from .. import __version__

    out = {"python": platform.python_version(), "cedex": __version__, "platform": platform.platform()}
    for pkg in ("torch", "pybullet", "numpy", "h5py", "trimesh"):
        try:
            out[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            out[pkg] = None
    try:
        import subprocess

        r = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, timeout=10,
                           cwd=Path(__file__).resolve().parent)
        out["git_commit"] = r.stdout.strip() or None
    except Exception:  # noqa: BLE001 - no git is fine
        out["git_commit"] = None
    return out


def tables_document(cfg: PaperConfig, layout: Layout, units: list[Unit]) -> dict:
    from .units import file_sha256, select_objects

    data = collect(cfg, layout, units)
    entries = select_objects(cfg)
    obj_list = Path(cfg.objects)
    contact = next((u for u in units if u.kind == "contacts"), None)
    doc = {
        "tables_version": TABLES_VERSION,
        "generated_at": __import__("time").strftime("%Y-%m-%dT%H:%M:%S%z"),
        "config_file": cfg.file,
        "config_hash": cfg.hash(),
        "config": cfg.to_dict(),
        "object_set": {"list": str(obj_list), "list_sha256": file_sha256(obj_list) if obj_list.is_file() else None,
                       "split": None if cfg.object_ids else cfg.split,
                       "objects": [e.object_id for e in entries],
                       "splits": {e.object_id: e.split for e in entries}},
        "seeds": {"global": cfg.seed, "ingest": cfg.ingest.get("seed", cfg.seed), "contact_sample": cfg.seed,
                  "optimize": cfg.seed,
                  "derivation": "each job derives its own seed from (seed, stage, hand, object) "
                                "(cedex.seeding.derive_seed); every setting uses the same contact maps and initial poses"},
        "contact_maps": {"checkpoint": contact.args["checkpoint"] if contact else None,
                         "checkpoint_sha256": contact.key["checkpoint_sha256"] if contact else None,
                         "files": cfg.contact.files, "k": cfg.contact.k},
        "settings": {s: {"label": SETTING_LABELS[s], "hands": list(cfg.hands_of(s))} for s in cfg.settings()},
        "software": software_versions(),
        "definitions": {
            "success_rate": "successful grasps / grasps, all evaluation objects pooled (fraction); reference "
                            "profile, _strict: strict profile",
            "diversity": "sample std over the successful grasps of all objects pooled, of each of [wrist xyz (m), "
                         "wrist Euler XYZ (rad), joints], averaged over dimensions",
            "average": "unweighted mean over hands",
            "physics_grasps_per_s_per_core": "grasps / CPU seconds of the filter stage (both profiles, penetration "
                                             "and coverage included), main setting, all objects",
        },
        **data,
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


# ----------------------------------------------------------------------------- markdown
def _pct(x) -> str:
    return "—" if x is None else f"{100 * x:.1f}"


def _num(x, fmt="{:.3f}") -> str:
    return "—" if x is None else fmt.format(x)


def _md_table(header: list[str], rows: list[list[str]]) -> list[str]:
    out = ["| " + " | ".join(header) + " |", "|" + "|".join(" --- " for _ in header) + "|"]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return out


def render_markdown(doc: dict) -> str:
    t1, t3, t4, tm = doc["table1"], doc["table3"], doc["table4"], doc["timing"]
    hands = list(doc["config"]["hands"])
    L = [
        "# CEDex: the paper's tables, reproduced with this project's simulator",
        "",
        f"Objects ({len(doc['object_set']['objects'])}, "
        + (f"split '{doc['object_set']['split']}' of " if doc['object_set']['split'] else "chosen by id from ")
        + f"`{doc['object_set']['list']}`): {', '.join(doc['object_set']['objects'])}.",
        f"Config `{doc['config_file']}` (hash `{doc['config_hash'][:12]}`), seed {doc['seeds']['global']}; "
        f"contact maps per object: {doc['config']['contact']['k']}, "
        + (f"taken from `{doc['contact_maps']['files']}`" if doc["contact_maps"]["files"] else
           f"sampled from checkpoint `{doc['contact_maps']['checkpoint']}` (sha256 "
           f"`{(doc['contact_maps']['checkpoint_sha256'] or '')[:12]}`)")
        + "; optimiser overrides: "
        f"`{json.dumps(doc['config']['optimize'], sort_keys=True)}`.",
        f"Software: python {doc['software']['python']}, torch {doc['software']['torch']}, pybullet "
        f"{doc['software']['pybullet']}, cedex {doc['software']['cedex']}"
        + (f" (git {doc['software']['git_commit'][:10]})" if doc["software"].get("git_commit") else "") + ".",
        f"Units finished: {doc['units']['done']} of {doc['units']['total']}"
        + (" — **incomplete: the numbers below cover the finished units only**" if doc["units"]["missing"] else "")
        + ".",
        "",
        "Our numbers: pybullet six-direction test (docs/design.md \"The physics test\"), reference profile (friction 3.0, "
        "0.5 × mass N) and strict profile (friction 1.0, 0.5 g × mass N). Rows marked "
        f"*{P.LABEL}* are the CEDex paper's numbers, from Isaac Gym on 10 unseen ContactDB/YCB objects: "
        "another simulator and another object set, shown for orientation, not as a like-for-like comparison.",
        "",
        "## Table I: success rate (%) and diversity",
        "",
    ]
    avg_cols = ["Avg (B/A/S)", "Avg (all hands run)"]
    header = ["Method"] + [hand_label(h) for h in hands] + avg_cols + ["Diversity (rad)"]
    hr = t1["hands"]
    rows = []
    for prof, key, dkey in (("reference", "success_rate", "diversity"), ("strict", "success_rate_strict", None)):
        rows.append([f"CEDex, this project (pybullet, {prof} profile)"]
                    + [_pct(hr.get(h, {}).get(key)) + ("*" if h in hr and not hr[h]["complete"] else "") for h in hands]
                    + [_pct(t1["average_published_hands"].get(key)), _pct(t1["average"].get(key))]
                    + [_num(t1["average"].get(dkey)) if dkey else "—"])
    pub_succ = doc["published"]["success_pct"]
    pub_div = doc["published"]["diversity_average"]
    for m, vals in pub_succ.items():
        rows.append([f"{m} (*{P.LABEL}*)"]
                    + [_num(vals.get(h), "{:.1f}") for h in hands]
                    + [_num(vals.get("average"), "{:.1f}"), "—", _num(pub_div.get(m))])
    L += _md_table(header, rows)
    L += ["", "Per hand (main setting; success in %, diversity in rad, std over successful grasps pooled over objects):", ""]
    header = ["Hand", "Objects", "Grasps", "Success (ref.)", "Success (strict)", "Diversity", "Joint diversity",
              "Diversity (mean over objects)", "Mean penetration (mm)", "CEDex published (%)"]
    rows = []
    for h in hands:
        r = hr.get(h)
        if r is None:
            rows.append([hand_label(h)] + ["—"] * (len(header) - 1))
            continue
        pub = pub_succ["CEDex"].get(h)
        rows.append([hand_label(h), f"{r['n_objects']}/{r['expected_objects']}", str(r["n_grasps"]),
                     _pct(r["success_rate"]), _pct(r["success_rate_strict"]), _num(r["diversity"]),
                     _num(r["joint_diversity"]), _num(r["diversity_mean_over_objects"]),
                     _num(None if r["penetration_mean_m"] is None else 1e3 * r["penetration_mean_m"], "{:.2f}"),
                     _num(pub, "{:.1f}") + (f" (*{P.LABEL}*)" if pub is not None else "")])
    a = t1["average"]
    rows.append(["**Average**", "", "", _pct(a["success_rate"]), _pct(a["success_rate_strict"]), _num(a["diversity"]),
                 _num(a["joint_diversity"]), _num(a["diversity_mean_over_objects"]), "",
                 f"{pub_succ['CEDex']['average']:.1f} (B/A/S; *{P.LABEL}*)"])
    L += _md_table(header, rows)
    if any(not r["complete"] for r in hr.values()):
        L += ["", "\\* incomplete: not every object of this hand is finished."]

    for title, t, note in (
        ("Table III: kinematic alignment", t3,
         "The published paper gives 27.7 % without alignment; its with-alignment number is the full method "
         "(see Table IV's last row and Table I)."),
        ("Table IV: physics-aware losses", t4, "All rows use topological merging (aligned maps)."),
    ):
        L += ["", f"## {title}", ""]
        if not t["rows"]:
            L += ["(not run: ablations disabled in the config)"]
            continue
        ah = t["hands"]
        header = ["Setting"] + [hand_label(h) for h in ah] + ["Average", "Average (strict)", "Diversity avg",
                                                              f"Published avg (*{P.LABEL}*)"]
        rows = []
        for s in t["order"]:
            r = t["rows"][s]
            ph = r["per_hand"]
            rows.append([r["label"]] + [_pct(ph.get(h, {}).get("success_rate")) + (
                "*" if h in ph and not ph[h]["complete"] else "") for h in ah]
                        + [_pct(r["average"]["success_rate"]), _pct(r["average"]["success_rate_strict"]),
                           _num(r["average"]["diversity"]), _num(r["published_success_pct"], "{:.1f}")])
        L += _md_table(header, rows)
        L += ["", f"Success in % (reference profile unless marked), averaged over {', '.join(map(hand_label, ah))}. {note}"]
        if t is t4 and t.get("gains"):
            g = ", ".join(f"{TABLE4_LABELS[s]} {100 * v:+.1f} points" for s, v in t["gains"].items())
            L += ["", f"Gain of each added loss over the row above: {g}; largest: "
                      f"{TABLE4_LABELS[t['largest_gain']]}."]

    L += ["", "## Timing", ""]
    header = ["Hand", "Device (optimisation)", "s per 64 grasps", "Iterations", "Peak memory (MiB)",
              "Harness optimisation, s per 64 poses", "Physics grasps/s/core", "Simulated grasps/s/core",
              "Grasps (simulated)"]
    rows = []
    for h, r in tm["hands"].items():
        dev = r.get("device_name") or "—"
        if r.get("device") == "cpu" and r.get("threads"):
            dev += f", {r['threads']} thread{'s' if r['threads'] > 1 else ''}"
        rows.append([hand_label(h), dev, _num(r.get("s_per_64_grasps"), "{:.1f}"),
                     _num(r.get("iterations"), "{:d}"),
                     _num(r.get("peak_memory_mib"), "{:.0f}") + (f" ({r['memory_kind']})" if r.get("memory_kind") else ""),
                     _num(r.get("bench_optimize_s_per_64_poses"), "{:.1f}"),
                     _num(r.get("physics_grasps_per_s_per_core"), "{:.2f}"),
                     _num(r.get("physics_simulated_per_s_per_core"), "{:.2f}"),
                     f"{_num(r.get('physics_grasps'), '{:d}')} ({_num(r.get('physics_simulated'), '{:d}')})"])
    L += _md_table(header, rows) if rows else ["(no timing yet)"]
    L += ["", f"Physics test device: {tm['physics_device']}. The timed run optimises 64 initial poses for one contact "
              "map (the first evaluation object's first map) in a fresh process, after a warm-up; the harness column is "
              "the evaluation runs' own optimisation time scaled to 64 poses (model loading and alignment included; its cost per pose grows with the number of contact points of the maps). Physics grasps/s/core: grasps / CPU seconds of the filter stage (both profiles; grasps that start more than `max_penetration` deep are not simulated, and a grasp's test stops at its first failed force phase, so the simulated rate beside it is the physics throughput). On a CPU the peak memory is the whole "
              "process's resident set (interpreter and torch included), not comparable with a GPU's allocations.", "",
          "Published speed (each on its own hardware):", ""]
    L += [f"- {r['method']}: {r['value']} ({r['device']}; *{P.LABEL.split(',')[0]}*)" for r in tm["published"]]
    L += ["", "## Targets (docs/design.md, published numbers)", ""]
    a = t1["average_published_hands"]
    L += [f"- average success, reference profile, Barrett/Allegro/Shadow: {_pct(a['success_rate'])} % "
          f"(target ≥ {P.TARGETS['success_average_reference_pct']} %); all hands run: {_pct(t1['average']['success_rate'])} %",
          f"- average diversity: {_num(t1['average']['diversity'])} rad (target ≥ {P.TARGETS['diversity_average']})"]
    if "main" in t3["rows"] and "agnostic" in t3["rows"]:
        L += [f"- alignment: {_pct(t3['rows']['main']['average']['success_rate'])} % with vs "
              f"{_pct(t3['rows']['agnostic']['average']['success_rate'])} % without"]
    if t4.get("largest_gain"):
        L += [f"- largest single gain of the physics losses: {TABLE4_LABELS[t4['largest_gain']]} (target: SPF)"]
    if doc.get("plots"):
        L += ["", "## Plots", ""] + [f"![{Path(p).stem}]({Path(p).relative_to(Path(doc['out']))})"
                                     if doc.get("out") else f"- {p}" for p in doc["plots"]]
    return "\n".join(L) + "\n"


def write_tables(cfg: PaperConfig, out: str | Path, units: list[Unit] | None = None, plots: bool = True) -> dict:
    """Write tables.json, tables.md and the plots under ``out``; returns the document."""
    from .units import plan

    layout = Layout(Path(out))
    units = units if units is not None else plan(cfg, layout)
    doc = tables_document(cfg, layout, units)
    doc["out"] = str(layout.root)
    if plots:
        from .plots import write_plots

        doc["plots"] = [str(p) for p in write_plots(doc, layout.plots_dir)]
    write_text_atomic(layout.tables_json, json.dumps(doc, indent=2, sort_keys=True) + "\n")
    write_text_atomic(layout.tables_md, render_markdown(doc))
    return doc
