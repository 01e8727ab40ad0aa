"""Metrics against hand-computed values, and the stats files and plots built from filtered files."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import torch

from cedex import metrics as M
from cedex.rotations import matrix_to_quat_wxyz_np, rpy_to_matrix


def _quats(euler):
    return np.stack([matrix_to_quat_wxyz_np(rpy_to_matrix(torch.tensor(e, dtype=torch.float64)).numpy())
                     for e in euler])


# four grasps of a 2-joint hand; the fourth failed and must not count
POS = np.array([[0.00, 0.10, -0.05], [0.01, 0.10, -0.05], [0.02, 0.13, -0.05], [0.90, 0.90, 0.90]])
EULER = np.array([[0.1, 0.0, 0.3], [0.2, 0.0, 0.3], [0.3, 0.3, 0.3], [1.0, 1.0, 1.0]])
Q = np.array([[0.0, 1.0], [0.5, 1.0], [1.0, 1.6], [3.0, 3.0]])
OK = np.array([True, True, True, False])


def _sample_std(values):
    m = sum(values) / len(values)
    return math.sqrt(sum((v - m) ** 2 for v in values) / (len(values) - 1))


def test_diversity_equals_hand_computed_value():
    d = M.diversity(POS, _quats(EULER), Q, OK, joint_names=["a", "b"])
    # by hand, over the three successful grasps (sample std):
    # x: 0, .01, .02 -> .01; y: .10, .10, .13 -> .017320508; z: const -> 0
    # euler x: .1, .2, .3 -> .1; euler y: 0, 0, .3 -> .17320508; euler z: const -> 0
    # q a: 0, .5, 1 -> .5; q b: 1, 1, 1.6 -> .34641016
    dims = [0.01, 0.017320508075688773, 0.0, 0.1, 0.17320508075688773, 0.0, 0.5, 0.34641016151377546]
    assert d.n == 3 and d.ddof == 1
    assert d.all == pytest.approx(sum(dims) / 8, abs=1e-9)
    assert d.joints == pytest.approx((0.5 + 0.34641016151377546) / 2, abs=1e-9)
    assert d.per_dimension["wrist_y"] == pytest.approx(_sample_std([0.10, 0.10, 0.13]), abs=1e-12)
    assert d.per_dimension["euler_y"] == pytest.approx(0.17320508075688773, abs=1e-9)
    assert list(d.per_dimension) == list(M.POSE_DIMENSIONS) + ["a", "b"]
    # population std on request
    pop = M.diversity(POS, _quats(EULER), Q, OK, ddof=0)
    assert pop.joints == pytest.approx((np.std([0, 0.5, 1.0]) + np.std([1, 1, 1.6])) / 2)


def test_diversity_pools_objects_and_needs_two_grasps():
    quats = _quats(EULER)
    pooled = M.pooled_diversity([(POS[:2], quats[:2], Q[:2], OK[:2]), (POS[2:], quats[2:], Q[2:], OK[2:])])
    whole = M.diversity(POS, quats, Q, OK)
    assert pooled.all == pytest.approx(whole.all) and pooled.n == 3
    one = M.diversity(POS[:1], quats[:1], Q[:1])
    assert one.all is None and one.joints is None and one.n == 1
    per = M.mean_object_diversity([whole, one])
    assert per["all"] == pytest.approx(whole.all) and per["objects"] == 1


def test_success_rate_coverage_penetration():
    assert M.success_rate([True, False, True, True]) == 0.75 and M.success_rate([]) is None
    touched = np.array([[1, 1, 0, 0, 0], [0, 1, 1, 0, 0], [0, 0, 0, 0, 1]], dtype=bool)
    assert M.coverage(touched, [True, True, False]) == pytest.approx(3 / 5)  # the failed grasp does not count
    assert M.coverage(touched, [False, False, False]) == 0.0
    s = M.penetration_summary([0.0, 0.0002, 0.0007, 0.0031, 0.02])
    assert s["n"] == 5 and s["max"] == 0.02 and s["median"] == pytest.approx(0.0007)
    assert s["fraction_over_1mm"] == pytest.approx(0.4)
    c = s["histogram"]["counts"]
    assert sum(c) == 5 and c[0] == 2 and c[1] == 1 and c[6] == 1 and c[-1] == 1  # 0.02 m in the open bin


def _filtered(tmp_path, name, object_id, success, strict, pen, touched, seed):
    from cedex.io.filtered import write_filtered
    from tests.sim.grasp_files import write_constructed_grasps

    rng = np.random.default_rng(seed)
    G = len(success)
    g = tmp_path / f"{name}_grasps.h5"
    write_constructed_grasps(g, "toyhand", ["a", "b"], rng.normal(0, 0.05, (G, 3)),
                             _quats(rng.normal(0, 0.5, (G, 3))), rng.uniform(0, 1, (G, 2)), object_id)
    out = tmp_path / f"{name}.h5"
    write_filtered(out, g, success=success, success_strict=strict, displacement_m=np.full((G, 6), 0.001),
                   q_after_close=np.zeros((G, 2)), penetration_m=pen,
                   failure_reason=["ok" if s else "force_+x" for s in success],
                   extras={"touched": touched}, attrs={"filter_object_id": object_id, "contact_distance": 0.005,
                                                       "directions": ["+x", "-x", "+y", "-y", "+z", "-z"]})
    return out


def test_hand_stats_summary_and_plots(tmp_path):
    from cedex.cli import main
    from cedex.io.filtered import read_filtered

    t = np.zeros((4, 10), dtype=bool)
    t[0, :5] = True
    t[3, 5:] = True
    a = _filtered(tmp_path, "a", "obj_a", np.array([1, 1, 0, 0], bool), np.array([1, 0, 0, 0], bool),
                  np.array([0.0, 0.001, 0.0, 0.004]), t, 0)
    b = _filtered(tmp_path, "b", "obj_b", np.array([1, 1], bool), np.array([1, 1], bool), np.array([0.0, 0.0]),
                  np.ones((2, 10), bool), 1)
    fa, fb = read_filtered(a), read_filtered(b)
    out = tmp_path / "stats" / "toyhand.json"
    assert main(["stats", "hand", "--hand", "toyhand", "--out", str(out), str(a), str(b)]) == 0
    s = json.loads(out.read_text())
    assert s["n_grasps"] == 6 and s["n_success"] == 4 and s["success_rate"] == pytest.approx(4 / 6)
    assert s["success_rate_strict"] == pytest.approx(3 / 6)
    assert s["objects"]["obj_a"]["coverage"] == pytest.approx(0.5) and s["objects"]["obj_b"]["coverage"] == 1.0
    assert s["coverage"]["mean"] == pytest.approx(0.75)
    want = M.pooled_diversity([(f.grasps.wrist_pos, f.grasps.wrist_quat_wxyz, f.grasps.q, f.success) for f in (fa, fb)])
    assert s["diversity"]["all"] == pytest.approx(want.all) and s["diversity"]["n"] == 4
    assert s["failure_reasons"] == {"force_+x": 2, "ok": 4}
    assert s["penetration_m"]["max"] == pytest.approx(0.004)
    first = out.read_bytes()
    assert main(["stats", "hand", "--hand", "toyhand", "--out", str(out), str(b), str(a)]) == 0
    assert out.read_bytes() == first  # same inputs (any order), same bytes
    from cedex.io.manifest import write_manifest

    m = tmp_path / "shards" / "filtered" / "toyhand" / "s00000.json"  # a filter shard's manifest lists them
    write_manifest(m, [str(a), str(b)], stage="filtered", shard="s00000")
    assert main(["stats", "hand", "--hand", "toyhand", "--out", str(out), str(m)]) == 0
    assert out.read_bytes() == first
    # a second hand with the paper's reference number, then the summary and its plots
    out2 = tmp_path / "stats" / "allegro.json"
    assert main(["stats", "hand", "--hand", "allegro", "--out", str(out2), str(b)]) == 0
    summary = tmp_path / "stats" / "summary.json"
    assert main(["stats", "summary", "--out", str(summary), str(out), str(out2)]) == 0
    sm = json.loads(summary.read_text())
    assert set(sm["hands"]) == {"toyhand", "allegro"}
    assert sm["hands"]["allegro"]["reference_success_rate"] == pytest.approx(0.881)
    assert sm["average_over_hands"]["success_rate"] == pytest.approx((4 / 6 + 1.0) / 2)
    for png in ("success_per_hand.png", "diversity_per_hand.png", "penetration_hist.png"):
        data = (tmp_path / "stats" / png).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 1000


def test_stats_input_errors(tmp_path):
    from cedex.errors import InputError
    from cedex.stats.hand import hand_stats

    with pytest.raises(InputError) as e:
        hand_stats("toyhand", [tmp_path / "missing.h5"])
    assert "missing.h5" in str(e.value)
    a = _filtered(tmp_path, "a", "obj_a", np.array([1, 0], bool), np.array([0, 0], bool), np.zeros(2),
                  np.zeros((2, 4), bool), 0)
    with pytest.raises(InputError) as e:
        hand_stats("toyhand", [a, a])
    assert e.value.field == "object_id"
