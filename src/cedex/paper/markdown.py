"""``tables.md``: the tables document (:func:`cedex.paper.tables.tables_document`) as Markdown."""

from __future__ import annotations

from pathlib import Path

from . import published as P
from .config import SELECTION_LABELS, TABLE4_LABELS, hand_label


def _pct(x) -> str:
    return "—" if x is None else f"{100 * x:.1f}"


def _num(x, fmt="{:.3f}") -> str:
    return "—" if x is None else fmt.format(x)


def _md_table(header: list[str], rows: list[list[str]]) -> list[str]:
    out = ["| " + " | ".join(header) + " |", "|" + "|".join(" --- " for _ in header) + "|"]
    return out + ["| " + " | ".join(r) + " |" for r in rows]


def _selection(rule: str) -> str:
    return f"`selection: {rule}`, {SELECTION_LABELS.get(rule, rule)}"


def _header(doc: dict) -> list[str]:
    obj, sw, cm = doc["object_set"], doc["software"], doc["contact_maps"]
    where = f"split '{obj['split']}' of" if obj["split"] else "chosen by id from"
    return [
        "# CEDex: the paper's tables, reproduced with this project's simulator",
        "",
        f"Objects ({len(obj['objects'])}, {where} `{obj['list']}`): {', '.join(obj['objects'])}.",
        f"Config files: {', '.join(f'`{f}`' for f in doc['config_files']) or '—'}; seed {doc['seed']}; "
        f"{cm['maps']} contact maps per object from checkpoint `{cm['checkpoint']}`"
        + (f" (sha256 `{cm['checkpoint_sha256'][:12]}`)" if cm.get("checkpoint_sha256") else "") + ".",
        f"Software: python {sw['python']}, torch {sw['torch']}, pybullet {sw['pybullet']}, cedex {sw['cedex']}"
        + (f" (git {sw['git_commit'][:10]})" if sw.get("git_commit") else "") + ".",
        "",
        "Our numbers: pybullet six-direction test (docs/design.md \"The physics test\"), reference profile "
        "(friction 3.0, 0.5 × mass N) and strict profile (friction 1.0, 0.5 g × mass N). Rows marked "
        f"*{P.LABEL}* are the CEDex paper's numbers, from Isaac Gym on 10 unseen ContactDB/YCB objects: "
        "another simulator and another object set, shown for orientation, not as a like-for-like comparison.",
        "",
        "Settings (each the run's `optimize` section with these overrides; every setting on the same contact "
        "maps and initial poses):",
        "",
        *[f"- `{s}`: {r['label']}; `alignment: {r['alignment']}`, `physics_losses: {r['physics_losses']}`, "
          f"{_selection(r['selection'])}; {r['n_init']} initial poses and {r['top_k']} kept per map, "
          f"{r['iterations']} + {r['penetration_iterations']} iterations; hands {', '.join(map(hand_label, r['hands']))}"
          for s, r in doc["settings"].items()],
    ]


#: the label sets beside pybullet's six-direction test: (row key, column name)
OTHER_LABELS = (("success_rate_mujoco", "MuJoCo six-direction (ref.)"),
                ("success_rate_strict_mujoco", "MuJoCo six-direction (strict)"),
                ("engines_agreement", "pybullet = MuJoCo (ref.)"),
                ("success_rate_dexgraspbench", "DexGraspBench (MuJoCo)"))


def _table1(doc: dict) -> list[str]:
    t1 = doc["table1"]
    hands, n = t1["hands"], len(t1["hands"])
    L = ["", "## Table I: success rate (%) and diversity (rad)", ""]
    header = (["Method", "Selection"] + [hand_label(h) for h in hands]
              + ["Avg (B/A/S)", f"Avg ({n} hands)", "Diversity (B/A/S)", f"Diversity ({n} hands)"])
    rows = []
    for s in t1["order"]:
        r = t1["rows"][s]
        for prof, key in (("reference", "success_rate"), ("strict", "success_rate_strict")):
            div = prof == "reference"
            rows.append([f"{r['label']} (pybullet, {prof})", f"`{r['selection']}`"]
                        + [_pct(r["per_hand"].get(h, {}).get(key)) for h in hands]
                        + [_pct(r["average_published_hands"][key]), _pct(r["average"][key]),
                           _num(r["average_published_hands"]["diversity"]) if div else "—",
                           _num(r["average"]["diversity"]) if div else "—"])
    pub, pub_div = doc["published"]["success_pct"], doc["published"]["diversity_average"]
    for m, vals in pub.items():
        rows.append([f"{m} (*{P.LABEL}*)", "—"] + [_num(vals.get(h), "{:.1f}") for h in hands]
                    + [_num(vals.get("average"), "{:.1f}"), "—", _num(pub_div.get(m)), "—"])
    L += _md_table(header, rows)
    L += ["", "The published averages (success and diversity) are over Barrett, Allegro and Shadow: compare them "
              "with the B/A/S columns; the columns over every hand run are ours alone."]
    for s in t1["order"]:
        r = t1["rows"][s]
        L += ["", f"Per hand, {r['label']} ({_selection(r['selection'])}):", ""]
        header = ["Hand", "Objects", "Grasps", "Success (ref.)", "Success (strict)", "Diversity", "Joint diversity",
                  "Diversity (mean over objects)", "Mean penetration (mm)"]
        # the other label sets side by side, where this setting's files have them
        others = [(k, name) for k, name in OTHER_LABELS if any(r["per_hand"][h].get(k) is not None for h in hands)]
        header += [name for _, name in others]
        prow = []
        for h in hands:
            x = r["per_hand"][h]
            pen = None if x["penetration_mean_m"] is None else 1e3 * x["penetration_mean_m"]
            prow.append([hand_label(h), str(x["n_objects"]), str(x["n_grasps"]), _pct(x["success_rate"]),
                         _pct(x["success_rate_strict"]), _num(x["diversity"]), _num(x["joint_diversity"]),
                         _num(x["diversity_mean_over_objects"]), _num(pen, "{:.2f}")]
                        + [_pct(x.get(k)) for k, _ in others])
        L += _md_table(header, prow)
    return L


def _ablation(title: str, t: dict, note: str) -> list[str]:
    L = ["", f"## {title}", ""]
    if not t["rows"]:
        return L + ["(not run: its settings are not in config paper.settings)"]
    hands = t["hands"]
    header = (["Setting", "Selection"] + [hand_label(h) for h in hands]
              + ["Average", "Average (strict)", "Diversity avg", f"Published avg (*{P.LABEL}*)"])
    rows = []
    for s in t["order"]:
        r = t["rows"][s]
        rows.append([r["label"], f"`{r['selection']}`"] + [_pct(r["per_hand"].get(h, {}).get("success_rate")) for h in hands]
                    + [_pct(r["average"]["success_rate"]), _pct(r["average"]["success_rate_strict"]),
                       _num(r["average"]["diversity"]), _num(r["published_success_pct"], "{:.1f}")])
    L += _md_table(header, rows)
    sel = "; ".join(_selection(x) for x in t["selection"])
    L += ["", f"Success in % (reference profile unless marked), averaged over {', '.join(map(hand_label, hands))}. "
              f"Selection of the kept grasps: {sel}. {note}"]
    if t.get("gains"):
        g = ", ".join(f"{TABLE4_LABELS[s]} {100 * v:+.1f} points" for s, v in t["gains"].items())
        L += ["", f"Gain of each added loss over the row above: {g}; largest: {TABLE4_LABELS[t['largest_gain']]}."]
    return L


def _timing(tm: dict) -> list[str]:
    L = ["", "## Timing", ""]
    header = ["Hand", "Device (optimisation)", "s per 64 grasps", "Iterations", "Peak memory (MiB)",
              "Physics grasps/s/core", "Simulated grasps/s/core", "Grasps (simulated)"]
    rows = []
    for h, r in tm["hands"].items():
        dev = r.get("device_name") or "—"
        if r.get("device") == "cpu" and r.get("threads"):
            dev += f", {r['threads']} thread{'s' if r['threads'] > 1 else ''}"
        mem = _num(r.get("peak_memory_mib"), "{:.0f}") + (f" ({r['memory_kind']})" if r.get("memory_kind") else "")
        rows.append([hand_label(h), dev, _num(r.get("s_per_64_grasps"), "{:.1f}"), _num(r.get("iterations"), "{:d}"),
                     mem, _num(r.get("physics_grasps_per_s_per_core"), "{:.2f}"),
                     _num(r.get("physics_simulated_per_s_per_core"), "{:.2f}"),
                     f"{_num(r.get('physics_grasps'), '{:d}')} ({_num(r.get('physics_simulated'), '{:d}')})"])
    L += _md_table(header, rows) if rows else ["(no timing)"]
    L += ["", f"Physics test device: {tm['physics_device']}; physics rates from setting `{tm['setting']}`'s filter "
              "jobs (grasps / their CPU seconds; grasps that start more than `max_penetration` deep are not "
              "simulated). The timed run optimises `paper.timing.grasps` initial poses (s per 64 grasps scales its "
              "time to 64) for one contact map (the first object's first map) after a warm-up, in a job that holds "
              "every core of the run. On a CPU the peak memory is the "
              "process's resident set (interpreter and torch included), not comparable with a GPU's allocations.",
          "", "Published speed (each on its own hardware):", ""]
    return L + [f"- {r['method']}: {r['value']} ({r['device']}; *{P.LABEL.split(',')[0]}*)" for r in tm["published"]]


def render_markdown(doc: dict) -> str:
    L = _header(doc) + _table1(doc)
    L += _ablation("Table III: kinematic alignment", doc["table3"],
                   "The published paper gives 27.7 % without alignment; with alignment is the paper's method.")
    L += _ablation("Table IV: physics-aware losses", doc["table4"], "All rows use topological merging (aligned maps).")
    L += _timing(doc["timing"])
    if doc.get("plots"):
        L += ["", "## Plots", ""] + [f"![{Path(p).stem}]({Path(p).relative_to(Path(doc['out'])).as_posix()})"
                                     for p in doc["plots"]]
    return "\n".join(L) + "\n"
