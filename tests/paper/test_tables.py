"""The tables' aggregation on constructed filtered files (laid out as the workflow writes them,
cedex.layout) equals hand-computed values; no optimiser or simulator runs."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from cedex.layout import ResultsLayout
from cedex.paper.config import SETTINGS
from cedex.paper.tables import TablesSpec, write_tables

HANDS = ["barrett", "allegro", "shadow", "leap"]
ABLATION_HANDS = ["barrett", "allegro"]
OBJECTS = ["cube_s", "sphere_s"]  # 4 and 2 grasps per hand
JOINTS = ["j0", "j1"]
# Table I settings: hand -> object -> (success, strict)
TABLE1 = {
    "paper": {"barrett": {"cube_s": ([1, 1, 0, 0], [1, 0, 0, 0]), "sphere_s": ([1, 0], [0, 0])},
              "allegro": {"cube_s": ([1, 1, 1, 1], [1, 1, 0, 0]), "sphere_s": ([1, 1], [1, 0])},
              "shadow": {"cube_s": ([0, 0, 1, 1], [0, 0, 0, 0]), "sphere_s": ([1, 1], [1, 1])},
              "leap": {"cube_s": ([1, 1, 1, 0], [1, 1, 1, 0]), "sphere_s": ([0, 0], [0, 0])}},
    "default": {"barrett": {"cube_s": ([1, 1, 1, 1], [1, 1, 0, 0]), "sphere_s": ([1, 1], [1, 1])},
                "allegro": {"cube_s": ([1, 0, 1, 0], [0, 0, 0, 0]), "sphere_s": ([0, 1], [0, 0])},
                "shadow": {"cube_s": ([1, 1, 0, 0], [1, 0, 0, 0]), "sphere_s": ([0, 0], [0, 0])},
                "leap": {"cube_s": ([0, 1, 1, 1], [0, 0, 1, 1]), "sphere_s": ([1, 1], [1, 0])}},
}
# the ablation settings on the ablation hands: success on (cube_s, sphere_s); strict all 0
ABLATION = {
    "agnostic": {"barrett": ([0, 0, 0, 0], [0, 0]), "allegro": ([1, 0, 0, 0], [0, 0])},
    "physics_none": {"barrett": ([1, 0, 0, 0], [0, 0]), "allegro": ([0, 0, 0, 0], [1, 0])},
    "physics_spf": {"barrett": ([1, 1, 1, 0], [1, 0]), "allegro": ([1, 1, 1, 1], [1, 0])},
    "physics_spf_erf": {"barrett": ([1, 1, 1, 0], [1, 1]), "allegro": ([1, 1, 1, 1], [1, 0])},
}


def _outcome(s, h, o):
    if s in TABLE1:
        return TABLE1[s][h][o]
    succ = ABLATION[s][h][OBJECTS.index(o)]
    return succ, [0] * len(succ)


def _poses(hand: str, obj: str, G: int):
    hi, oi = HANDS.index(hand), OBJECTS.index(obj)
    g = np.arange(G, dtype=float)
    pos = np.stack([0.01 * g + 0.1 * hi, 0.02 * g * g + oi * 0.05, 0.03 * (g % 2) - 0.01 * oi], axis=1)
    q = np.stack([0.1 * g + 0.2 * oi, 0.5 - 0.05 * g * (1 + hi)], axis=1)
    return pos, q


def _write_filtered(path, grasps, hand, obj, success, strict, extras=None):
    from cedex.io.filtered import write_filtered
    from tests.sim.grasp_files import write_constructed_grasps

    G = len(success)
    pos, q = _poses(hand, obj, G)
    write_constructed_grasps(grasps, hand, JOINTS, pos, np.tile([1.0, 0, 0, 0], (G, 1)), q, obj, part_names=["palm"])
    reasons = ["ok" if s else ("penetration" if i == 0 else "force_+x") for i, s in enumerate(success)]
    write_filtered(path, grasps, success=np.asarray(success, bool), success_strict=np.asarray(strict, bool),
                   displacement_m=np.full((G, 6), 0.001), q_after_close=q, penetration_m=np.zeros(G),
                   failure_reason=reasons, extras=extras, attrs={"filter_object_id": obj, "contact_distance": 0.005,
                                                  "directions": ["+x", "-x", "+y", "-y", "+z", "-z"]})


@pytest.fixture
def built(tmp_path):
    """Every setting's stage settings and filtered files, the paper setting's filter benchmarks, one timed run."""
    L = ResultsLayout(str(tmp_path / "results"))
    spec = TablesSpec(results=L.root, settings=list(SETTINGS), hands=HANDS, ablation_hands=ABLATION_HANDS,
                      objects=OBJECTS, shards={"s00000": OBJECTS}, timing_hands=["allegro"], split="test",
                      object_list="objects.tsv", seed=0, config_files=["config/tiny.yaml"],
                      contact={"checkpoint": None, "maps": 2})
    for s in SETTINGS:
        cfg = tmp_path / "results" / "paper" / s / "config" / "optimize.yaml"
        cfg.parent.mkdir(parents=True)
        cfg.write_text(yaml.safe_dump({"optimize": {"n_init": 4, "top_k": 2, "iterations": 5, **SETTINGS[s]}}))
        for h in spec.hands_of(s):
            for o in OBJECTS:
                path = tmp_path / L.filtered_file(h, o, s)
                path.parent.mkdir(parents=True, exist_ok=True)
                _write_filtered(path, tmp_path / "grasps" / s / h / f"{o}.h5", h, o, *_outcome(s, h, o))
    for h in HANDS:
        bench = tmp_path / L.benchmark_file("filter", h, "s00000", setting="paper")
        bench.parent.mkdir(parents=True, exist_ok=True)
        bench.write_text("s\th:m:s\tmax_rss\tmean_load\tcpu_time\n5.0\t0:00:05\t100\t50\t3.0\n")
    timing = tmp_path / L.timing_file("allegro")
    timing.parent.mkdir(parents=True)
    timing.write_text(json.dumps({"hand": "allegro", "s_per_64_grasps": 30.0, "peak_memory_mib": 800.0,
                                  "device": "cpu", "device_name": "test cpu (cpu)", "threads": 1, "iterations": 35}))
    return spec, L


def _rate(s, h, strict=False):
    return sum(sum(_outcome(s, h, o)[1 if strict else 0]) for o in OBJECTS) / 6


def _diversity(s, h):
    """Pooled successful grasps, sample std per dimension of [xyz, Euler (0: identity), q], mean."""
    rows = []
    for o in OBJECTS:
        succ = np.asarray(_outcome(s, h, o)[0], bool)
        pos, q = _poses(h, o, len(succ))
        rows.append(np.concatenate([pos, np.zeros((len(succ), 3)), q], axis=1)[succ])
    std = np.concatenate(rows).std(axis=0, ddof=1)
    return std.mean(), std[6:].mean()


def test_table_numbers_equal_hand_computed(built):
    spec, L = built
    write_tables(spec, L.tables_files())
    doc = json.loads(open(L.tables_files()["json"]).read())
    t1 = doc["table1"]
    assert t1["order"] == ["paper", "default"] and t1["published_hands"] == ["barrett", "allegro", "shadow"]
    assert t1["rows"]["paper"]["selection"] == "energy" and t1["rows"]["default"]["selection"] == "quality"
    for s in ("paper", "default"):
        row = t1["rows"][s]
        for h in HANDS:
            r = row["per_hand"][h]
            assert r["n_grasps"] == 6 and r["n_objects"] == 2
            assert r["success_rate"] == pytest.approx(_rate(s, h))
            assert r["success_rate_strict"] == pytest.approx(_rate(s, h, strict=True))
            assert (r["diversity"], r["joint_diversity"]) == pytest.approx(_diversity(s, h))
        bas = ["barrett", "allegro", "shadow"]
        assert row["average"]["success_rate"] == pytest.approx(np.mean([_rate(s, h) for h in HANDS]))
        assert row["average_published_hands"]["success_rate"] == pytest.approx(np.mean([_rate(s, h) for h in bas]))
        assert row["average"]["diversity"] == pytest.approx(np.mean([_diversity(s, h)[0] for h in HANDS]))
        assert row["average_published_hands"]["diversity"] == pytest.approx(np.mean([_diversity(s, h)[0] for h in bas]))
    assert t1["rows"]["paper"]["average_published_hands"]["success_rate"] == pytest.approx((3 + 6 + 4) / 18)

    t3, t4 = doc["table3"], doc["table4"]
    assert t3["hands"] == ABLATION_HANDS and t3["order"] == ["paper", "agnostic"] and t3["selection"] == ["energy"]
    assert set(t3["rows"]["paper"]["per_hand"]) == set(ABLATION_HANDS)  # the paper row cut to the ablation hands
    assert t3["rows"]["paper"]["average"]["success_rate"] == pytest.approx((3 / 6 + 6 / 6) / 2)
    assert t3["rows"]["agnostic"]["average"]["success_rate"] == pytest.approx((0 + 1 / 6) / 2)
    assert t3["rows"]["agnostic"]["published_success_pct"] == 27.7
    exp4 = {"physics_none": (1 / 6 + 1 / 6) / 2, "physics_spf": (4 / 6 + 5 / 6) / 2,
            "physics_spf_erf": (5 / 6 + 5 / 6) / 2, "paper": (3 / 6 + 1) / 2}
    assert t4["order"] == list(exp4)
    for s, v in exp4.items():
        assert t4["rows"][s]["average"]["success_rate"] == pytest.approx(v), s
    assert t4["gains"]["physics_spf"] == pytest.approx(exp4["physics_spf"] - exp4["physics_none"])
    assert t4["largest_gain"] == "physics_spf"

    tm = doc["timing"]["hands"]
    assert tm["allegro"]["s_per_64_grasps"] == 30.0 and doc["timing"]["setting"] == "paper"
    for h in HANDS:  # paper setting: 6 grasps over 3.0 CPU s; a failed first grasp is "penetration": not simulated
        n_pen = sum(1 for o in OBJECTS if not _outcome("paper", h, o)[0][0])
        assert tm[h]["physics_grasps_per_s_per_core"] == pytest.approx(6 / 3.0)
        assert tm[h]["physics_simulated"] == 6 - n_pen
        assert tm[h]["physics_simulated_per_s_per_core"] == pytest.approx((6 - n_pen) / 3.0)
    assert doc["settings"]["agnostic"]["alignment"] == "agnostic"
    assert doc["settings"]["physics_spf"]["physics_losses"] == "spf"
    for name in ("success_by_setting", "ablations"):
        assert open(L.tables_files()[name], "rb").read(4) == b"\x89PNG"


def test_markdown_states_selection_and_labels_published(built):
    spec, L = built
    write_tables(spec, L.tables_files(), plots=False)
    md = open(L.tables_files()["md"]).read()
    assert "| Avg (B/A/S) | Avg (4 hands) | Diversity (B/A/S) | Diversity (4 hands) |" in md
    # the paper row, reference profile: per hand 50.0 100.0 66.7 50.0, B/A/S 72.2
    assert "| CEDex, the paper's method (pybullet, reference) | `energy` | 50.0 | 100.0 | 66.7 | 50.0 | 72.2 | 66.7 |" in md
    assert "| CEDex, this project's default (pybullet, reference) | `quality` |" in md
    for m in ("CEDex", "DRO-Grasp", "DFC", "GenDexGrasp"):
        assert f"| {m} (*published, other simulator (Isaac Gym)*) |" in md, m
    assert "| 0.512 | — |" in md  # the published diversity in the B/A/S column only
    for title in ("## Table III", "## Table IV"):
        section = md.split(title)[1].split("\n## ")[0]
        assert "Selection of the kept grasps: `selection: energy`" in section
    assert "| SPF + ERF + SRF (all) | `energy` |" in md


def test_the_other_label_sets_sit_beside_pybullets(built, tmp_path):
    """Where a setting's filtered files carry MuJoCo's and DexGraspBench's flags, its per-hand rows and the
    per-hand markdown table give them beside pybullet's, recomputed here; where none has them, no columns."""
    spec, L = built
    mj = {"cube_s": [1, 0, 1, 1], "sphere_s": [0, 0]}
    mj_s = {"cube_s": [0, 0, 1, 0], "sphere_s": [0, 0]}
    dgb = {"cube_s": [1, 0, 0, 0], "sphere_s": [1, 1]}
    for o in OBJECTS:  # allegro's default files rewritten with the extra groups
        succ, strict = _outcome("default", "allegro", o)
        path = tmp_path / L.filtered_file("allegro", o, "default")
        path.unlink()
        _write_filtered(path, tmp_path / "grasps" / "default" / "allegro" / f"{o}.h5", "allegro", o, succ, strict,
                        extras={"mujoco/success": np.asarray(mj[o], bool), "mujoco/success_strict": np.asarray(mj_s[o], bool),
                                "mujoco/failure_reason": np.where(mj[o], "ok", "no_contact"),
                                "mujoco/strict_failure_reason": np.where(mj_s[o], "ok", "force_+x"),
                                "strict/failure_reason": np.where(strict, "ok", "force_-x"),
                                "dexgraspbench/success": np.asarray(dgb[o], bool)})
    write_tables(spec, L.tables_files(), plots=False)
    doc = json.loads(open(L.tables_files()["json"]).read())
    r = doc["table1"]["rows"]["default"]["per_hand"]["allegro"]
    pb = np.concatenate([_outcome("default", "allegro", o)[0] for o in OBJECTS]).astype(bool)
    m = np.concatenate([mj[o] for o in OBJECTS]).astype(bool)
    assert r["success_rate_mujoco"] == pytest.approx(3 / 6) and r["success_rate_strict_mujoco"] == pytest.approx(1 / 6)
    assert r["engines_agreement"] == pytest.approx((pb == m).mean())
    assert r["success_rate_dexgraspbench"] == pytest.approx(3 / 6)
    assert doc["table1"]["rows"]["default"]["per_hand"]["barrett"]["success_rate_mujoco"] is None
    md = open(L.tables_files()["md"]).read()
    default_part = md.split("Per hand, CEDex, this project's default")[1].split("\n\n", 2)[1]
    assert "| MuJoCo six-direction (ref.) | MuJoCo six-direction (strict) | pybullet = MuJoCo (ref.) | DexGraspBench (MuJoCo) |" in default_part
    assert f"| 50.0 | 16.7 | {100 * (pb == m).mean():.1f} | 50.0 |" in default_part
    paper_part = md.split("Per hand, CEDex, the paper's method")[1].split("\n\n", 2)[1]
    assert "MuJoCo" not in paper_part
