"""Issue 16's acceptance run: an onboarded spec's success against its hand-written spec's, on the train split.

    python tests/benchmarks/onboard_success.py [--set builtin|real] [--hands barrett allegro ...]
        [--objects N | --only OBJ ...] [--folder results/bench/onboard] [--cores 2] [--out results/bench/onboard_builtin.json]
        [--pybullet-only]

Two runs of the one workflow (``snakemake <folder>/<variant>/stats/summary.json``), the same
config, seed, sizes and hand names, on the train objects of ``config/objects.tsv`` only (the first
``--objects`` of them or those named by ``--only``; all by default):

- ``handwritten``: the hands as the project ships them (``builtin``: the built-in specs;
  ``real``: the specs in tests/hand_specs/*_urdf.yaml for the real URDFs of ../shared/assets);
- ``onboarded``: the same names mapped to a model file, which the workflow's ``onboard_hand``
  rule turns into a spec (``builtin``: each built-in spec's exported URDF; ``real``: the real URDF).

The optimiser's seeds derive from (seed, hand name, object), so both variants draw the same
initial poses; only the spec differs. Writes one row per hand: grasps, reference and strict
success of each variant, and the difference in points. Resumable (a rerun continues the
workflow where it stopped).
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import subprocess
from pathlib import Path

from per_process import write_rows  # tests/benchmarks is the script's folder

REPO = Path(__file__).resolve().parents[2]
BUILTIN = ("barrett", "allegro", "shadow", "robotiq3f")
ASSETS = REPO.parent / "shared" / "assets" / "hands" / "urdf"
# real hands: (the name both variants use, the hand-written spec, the model it describes)
REAL = {
    "allegro_urdf": ("tests/hand_specs/allegro_urdf.yaml",
                     ASSETS / "allegro_hand_description" / "allegro_hand_description_right.urdf"),
    "barrett_urdf": ("tests/hand_specs/barrett_urdf.yaml", ASSETS / "barrett_adagrasp" / "model.urdf"),
    "shadow_urdf": ("tests/hand_specs/shadow_urdf.yaml", ASSETS / "sr_grasp_description" / "urdf" / "shadowhand.urdf"),
    "robotiq3f_urdf": ("tests/hand_specs/robotiq3f_urdf.yaml",
                       ASSETS / "robotiq_3finger" / "urdf" / "robotiq_3finger_description.urdf"),
}


def train_objects(n: int | None, only: list[str] | None, folder: Path) -> Path:
    """The train rows of the default object list (paths made absolute): those named in ``only``, or the first
    ``n`` of them (all by default). A test object named in ``only`` is refused."""
    src = REPO / "config" / "objects.tsv"
    with src.open() as f:
        rows = [r for r in csv.DictReader(f, delimiter="\t") if r["split"] == "train"]
    if only:
        unknown = sorted(set(only) - {r["object_id"] for r in rows})
        if unknown:
            raise SystemExit(f"--only: not train objects of {src}: {unknown}")
        rows = [r for r in rows if r["object_id"] in only]
    rows = rows[:n] if n else rows
    for r in rows:
        if ":" not in r["path"]:
            r["path"] = str((src.parent / r["path"]).resolve())
    out = folder / "objects_train.tsv"
    folder.mkdir(parents=True, exist_ok=True)
    with out.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]), delimiter="\t", lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    return out


def export_builtin(hand: str, folder: Path) -> Path:
    """The URDF the project exports from a built-in spec (the model a user of that hand would have)."""
    out = folder / "models" / hand
    urdf = out / f"{hand}.urdf"
    if not urdf.is_file():
        subprocess.run(["cedex", "hands", "export-urdf", hand, str(out)], check=True, cwd=REPO,
                       stdout=subprocess.DEVNULL)
    return urdf


def hands_of(variant: str, which: str, hands: list[str], folder: Path) -> dict[str, str | None]:
    if which == "builtin":
        return {h: None if variant == "handwritten" else str(export_builtin(h, folder)) for h in hands}
    return {h: str(REPO / REAL[h][0]) if variant == "handwritten" else str(REAL[h][1]) for h in hands}


def run_variant(variant: str, hands: dict, objects: Path, folder: Path, cores: int, pybullet_only: bool) -> dict:
    results = folder / variant
    overlay = folder / f"{variant}.yaml"
    cfg = {"results": str(results), "objects": str(objects), "hands": hands}
    if pybullet_only:  # the acceptance compares pybullet's labels; MuJoCo's are a second opinion
        cfg["sim"] = {"engines": ["pybullet"], "protocols": ["six_direction"]}
    overlay.write_text(json.dumps(cfg, indent=1))
    env = {**os.environ, "XDG_CACHE_HOME": str(REPO / ".cache"), "HF_HOME": str(REPO / ".cache" / "huggingface")}
    target = results / "stats" / "summary.json"
    cmd = ["snakemake", "--cores", str(cores), "--configfile", str(overlay), "--rerun-incomplete", str(target)]
    print(f"[{variant}] {' '.join(cmd)}", flush=True)
    subprocess.run(cmd, cwd=REPO, env=env, check=True)
    return {h: json.loads((results / "stats" / f"{h}.json").read_text()) for h in hands}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--set", choices=("builtin", "real"), default="builtin")
    ap.add_argument("--hands", nargs="+")
    ap.add_argument("--objects", type=int, default=None, help="the first N train objects (default: all 21)")
    ap.add_argument("--only", nargs="+", help="these train objects")
    ap.add_argument("--folder", type=Path, default=REPO / "results" / "bench" / "onboard")
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--out", type=Path)
    ap.add_argument("--pybullet-only", action="store_true",
                    help="run pybullet's six-direction test alone (no MuJoCo, no DexGraspBench): faster")
    a = ap.parse_args(argv)
    hands = a.hands or (list(BUILTIN) if a.set == "builtin" else list(REAL))
    if a.set == "real" and not ASSETS.is_dir():
        raise SystemExit(f"the real URDFs are not here: {ASSETS}")
    folder = (a.folder / a.set).resolve()
    objects = train_objects(a.objects, a.only, folder)
    stats = {v: run_variant(v, hands_of(v, a.set, hands, folder), objects, folder, a.cores, a.pybullet_only)
             for v in ("handwritten", "onboarded")}
    rows = []
    for h in hands:
        hw, ob = stats["handwritten"][h], stats["onboarded"][h]
        row = {"hand": h, "objects": hw["n_objects"], "grasps": hw["n_grasps"]}
        for key in ("success_rate", "success_rate_strict"):
            row[f"{key}_handwritten"], row[f"{key}_onboarded"] = hw[key], ob[key]
            row[f"{key}_diff_points"] = 100 * (ob[key] - hw[key])
        row["failure_reasons_handwritten"], row["failure_reasons_onboarded"] = hw["failure_reasons"], ob["failure_reasons"]
        rows.append(row)
        print(f"{h:>15}: {row['grasps']} grasps, reference {100 * row['success_rate_handwritten']:.1f} % hand-written, "
              f"{100 * row['success_rate_onboarded']:.1f} % onboarded ({row['success_rate_diff_points']:+.1f} points); "
              f"strict {100 * row['success_rate_strict_handwritten']:.1f} / {100 * row['success_rate_strict_onboarded']:.1f} %",
              flush=True)
    write_rows(rows, a.out or REPO / "results" / "bench" / f"onboard_{a.set}.json")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
