"""PNG plots of the tables (matplotlib, Agg backend).

``success_by_setting.png``: success (reference profile) per hand, one bar per
setting, the published CEDex number per hand as a marker. ``ablations.png``:
Table III and Table IV averages (reference and strict) beside the published
values.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..io.atomic import atomic_path
from . import published as P
from .config import SETTING_LABELS, SETTINGS, TABLE3_LABELS, TABLE4_LABELS, hand_label


def _plt():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=120, metadata={"Software": None})
    return path


def plot_success_by_setting(doc: dict, path: Path) -> Path:
    plt = _plt()
    by = doc["by_setting"]
    settings = [s for s in SETTINGS if s in by]
    hands = list(doc["table1"]["hands"])
    x = np.arange(len(hands))
    w = 0.8 / max(1, len(settings))
    fig, ax = plt.subplots(figsize=(max(6.5, 1.5 * len(hands) + 3), 4.0))
    for i, s in enumerate(settings):
        vals = [100 * (by[s].get(h, {}).get("success_rate") or 0.0) if h in by[s] else np.nan for h in hands]
        ax.bar(x + (i - (len(settings) - 1) / 2) * w, vals, w, label=SETTING_LABELS[s])
    pub = P.SUCCESS["CEDex"]
    px = [i for i, h in enumerate(hands) if h in pub]
    if px:
        ax.plot(px, [pub[hands[i]] for i in px], "k_", markersize=22, mew=2.5, label=f"CEDex ({P.LABEL})")
    ax.set_xticks(x, [hand_label(h) for h in hands])
    ax.set_ylabel("success (%), reference profile")
    ax.set_ylim(0, 105)
    ax.set_title("Success per hand by setting (pybullet)")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    fig.tight_layout()
    out = _save(fig, path)
    plt.close(fig)
    return out


def plot_ablations(doc: dict, path: Path) -> Path:
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), gridspec_kw={"width_ratios": [2, 4]})
    for ax, key, labels, title in ((axes[0], "table3", TABLE3_LABELS, "Table III: alignment"),
                                   (axes[1], "table4", TABLE4_LABELS, "Table IV: physics losses")):
        rows = doc[key]["rows"]
        names = [s for s in labels if s in rows]
        if not names:
            ax.set_axis_off()
            ax.set_title(f"{title} (not run)")
            continue
        x = np.arange(len(names))
        ref = [100 * (rows[s]["average"]["success_rate"] or 0.0) for s in names]
        strict = [100 * (rows[s]["average"]["success_rate_strict"] or 0.0) for s in names]
        pub = [rows[s]["published_success_pct"] for s in names]
        ax.bar(x - 0.27, ref, 0.27, label="ours, reference")
        ax.bar(x, strict, 0.27, label="ours, strict")
        ax.bar(x + 0.27, [p if p is not None else 0 for p in pub], 0.27, label=P.LABEL,
               color="0.7", hatch="//")
        ax.set_xticks(x, [labels[s] for s in names], fontsize=7, rotation=15)
        ax.set_ylim(0, 105)
        ax.set_title(title + f" (avg over {len(doc[key]['hands'])} hands)", fontsize=9)
        ax.set_ylabel("success (%)")
    axes[1].legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    out = _save(fig, path)
    plt.close(fig)
    return out


def write_plots(doc: dict, paths: dict[str, str]) -> list[Path]:
    """The plots at ``paths`` (name -> file: success_by_setting, ablations; cedex.layout.TABLE_PLOTS)."""
    return [plot_success_by_setting(doc, Path(paths["success_by_setting"])),
            plot_ablations(doc, Path(paths["ablations"]))]
