"""DexGraspBench's protocol in MuJoCo: a constructed pinch holds, a hand 10 cm away and the object
alone fail (the object then follows F = m a from each direction's restart), rotation is checked, the
restart from the saved closing equals a fresh run, and ``cedex filter`` writes the same bytes twice."""

from __future__ import annotations

import hashlib
from dataclasses import replace

import numpy as np
import pytest

from cedex.errors import InputError
from cedex.hands.registry import builtin_names
from cedex.io.filtered import read_filtered
from cedex.sim.dexgraspbench import DexGraspBenchConfig, DexGraspBenchWorld, pose_error, run_dexgraspbench
from cedex.sim.protocol import SimConfig, direction_vector
from cedex.sim.run import run_filter
from cedex.sim.world import HandAsset

from .grasp_files import write_constructed_grasps

#: the pinch hand whose constructed pinch holds under the benchmark (LEAP's and Shadow's boxes turn
#: more than 15 degrees while their kp-5 pads close: docs/physics_engines.md)
HAND = "allegro"
FAR = np.array([-10.0, -10.0, -10.0])
pytestmark = pytest.mark.skipif(HAND not in builtin_names(), reason="no built-in allegro hand")


def _world(case, bench: DexGraspBenchConfig | None = None) -> DexGraspBenchWorld:
    cfg = SimConfig()
    return DexGraspBenchWorld(HandAsset.from_model(case.model, case.urdfs, cfg), case.record, cfg, bench)


def _free_first_check(b: DexGraspBenchConfig) -> float:
    """Distance after one check of a free object from rest: semi-implicit Euler, x = a dt^2 n (n + 1) / 2."""
    n = b.check_steps
    return b.force_per_mass * b.time_step ** 2 * n * (n + 1) / 2


def test_constructed_pinch_holds(pinch_cases):
    case = pinch_cases(HAND)
    pin = case.pinch
    w = _world(case)
    out = run_dexgraspbench(w, pin.wrist_pos, case.quat_xyzw, pin.q)
    b = w.bench
    assert np.isclose(w.model.body_mass[w.obj], b.object_mass)  # the benchmark's 0.1 kg, not the box's 7 g
    assert out.success and out.failure_reason == "ok", (out.failure_reason, out.displacement_m, out.rotation_deg)
    assert out.contacts_after_close >= 2 and out.pregrasp_penetration_m < b.max_penetration
    assert np.all(out.displacement_m < b.trans_threshold) and np.all(out.rotation_deg < b.angle_threshold_deg)


def test_rotation_is_checked(pinch_cases):
    """A threshold below the pinch's rotation fails it in the first direction, its translation within bounds."""
    case = pinch_cases(HAND)
    pin = case.pinch
    held = run_dexgraspbench(_world(case), pin.wrist_pos, case.quat_xyzw, pin.q)
    tight = DexGraspBenchConfig(angle_threshold_deg=0.5 * float(held.close_rotation_deg))
    out = run_dexgraspbench(_world(case, tight), pin.wrist_pos, case.quat_xyzw, pin.q)
    assert not out.success and out.failure_reason == "force_-x"
    assert out.rotation_deg[0] >= tight.angle_threshold_deg and out.displacement_m[0] < tight.trans_threshold
    assert np.isnan(out.displacement_m[1:]).all()  # stopped after the failed direction


def test_pregrasp_at_the_grasp(pinch_cases):
    """``pregrasp_open_delta`` 0 starts the fingers at q (no approach): the pinch still holds, by another path."""
    case = pinch_cases(HAND)
    pin = case.pinch
    w = _world(case, DexGraspBenchConfig(pregrasp_open_delta=0.0))
    out = run_dexgraspbench(w, pin.wrist_pos, case.quat_xyzw, pin.q)
    default = run_dexgraspbench(_world(case), pin.wrist_pos, case.quat_xyzw, pin.q)
    assert w.hand_asset.open_delta == 0.0 and out.success
    assert out.close_displacement_m != default.close_displacement_m


def test_hand_10cm_away_fails(pinch_cases):
    case = pinch_cases(HAND)
    pin = case.pinch
    away = pin.wrist_pos + 0.1 * pin.wrist_pos / np.linalg.norm(pin.wrist_pos)
    w = _world(case)
    out = run_dexgraspbench(w, away, case.quat_xyzw, pin.q)
    assert not out.success and out.failure_reason == "no_contact" and out.contacts_after_close == 0
    assert out.close_displacement_m == 0.0
    np.testing.assert_allclose(out.displacement_m[0], _free_first_check(w.bench), rtol=1e-9)


def test_object_alone_fails_and_every_direction_restarts(pinch_cases):
    """No hand near it: each direction starts from rest at the initial pose and moves as F = m a."""
    case = pinch_cases(HAND)
    w = _world(case)
    out = run_dexgraspbench(w, FAR, np.array([0, 0, 0, 1.0]), case.pinch.q, stop_on_failure=False)
    assert not out.success and out.failure_reason == "no_contact"
    np.testing.assert_allclose(out.displacement_m, _free_first_check(w.bench), rtol=1e-9)
    assert np.all(out.rotation_deg == 0.0)
    p, _ = w.object_pose()  # the last direction (+z) pushed along +z only
    np.testing.assert_allclose(p, _free_first_check(w.bench) * direction_vector("+z"), atol=1e-12)


def test_restart_from_saved_closing_equals_fresh_runs(pinch_cases):
    """The six directions restart from the state saved after the squeeze: the same bits as the benchmark's
    reset -> pre-grasp -> grasp -> squeeze before every direction."""
    case = pinch_cases(HAND)
    pin = case.pinch
    w = _world(case)
    b = w.bench
    fast = run_dexgraspbench(w, pin.wrist_pos, case.quat_xyzw, pin.q, stop_on_failure=False)
    q_open, q_close = w.hand_asset.targets(pin.q)
    pre, grasp, squeeze = (w.hand_asset.model_joint_values(x) for x in (q_open, pin.q, q_close))
    for k, d in enumerate(b.directions):
        w.reset(pin.wrist_pos, case.quat_xyzw, pre, pre, b.profile)
        w.drive(pre, grasp)
        w.drive(grasp, squeeze)
        for _ in range(b.checks):
            w.push(b.force_per_mass * w.mass * direction_vector(d), b.check_steps)
        dist, angle = pose_error(*w.object_pose())
        assert dist == fast.displacement_m[k] and angle == fast.rotation_deg[k], d


def test_deep_pregrasp_is_not_simulated(pinch_cases):
    """The wrist at the box's centre: the palm starts deeper than the published 1 cm (MuJoCo's depth is the
    shortest way out of the 2 cm thick box, about 1.2 cm there)."""
    case = pinch_cases(HAND)
    w = _world(case)
    out = run_dexgraspbench(w, np.zeros(3), case.quat_xyzw, case.pinch.q)
    assert out.failure_reason == "penetration" and out.pregrasp_penetration_m > w.bench.max_penetration
    assert np.isnan(out.displacement_m).all() and np.isnan(out.close_displacement_m)


def test_filter_writes_the_group_with_the_same_bytes(pinch_cases, tmp_path):
    case = pinch_cases(HAND)
    pin = case.pinch
    grasps = tmp_path / "grasps.h5"
    away = pin.wrist_pos + 0.1 * pin.wrist_pos / np.linalg.norm(pin.wrist_pos)
    write_constructed_grasps(grasps, case.model.name, case.model.joint_names, np.stack([pin.wrist_pos, away]),
                             np.stack([pin.wrist_quat_wxyz] * 2), np.stack([pin.q] * 2), case.record.object_id)
    cfg = SimConfig.from_dict({"protocols": ["six_direction", "dexgraspbench"]})
    outs = [tmp_path / f"f{k}.h5" for k in range(2)]
    for out, workers in zip(outs, (1, 2)):
        run_filter(HAND, grasps, case.object_path, out, cfg, workers=workers, urdf=case.urdfs, progress=False)
    digests = {hashlib.sha256(p.read_bytes()).hexdigest() for p in outs}
    assert len(digests) == 1  # the same bytes twice, on 1 and on 2 worker processes
    f = read_filtered(outs[0])
    assert f.extras["dexgraspbench/success"].tolist() == [True, False]
    assert f.extras["dexgraspbench/failure_reason"].tolist() == ["ok", "no_contact"]
    assert f.extras["dexgraspbench/displacement_m"].shape == (2, 6)
    assert f.extras["dexgraspbench/rotation_deg"].shape == (2, 6)
    assert list(f.attrs["sim_protocols"]) == ["six_direction", "dexgraspbench"]
    assert "force_+z" in list(f.attrs["dexgraspbench_failure_reasons"])
    assert f.success.tolist() == [True, False]  # the contract's success stays the six-direction test's


@pytest.mark.parametrize("protocols", [["dexgraspbench"], ["six_direction", "six_direction"], ["bodex"], "dexgraspbench"])
def test_bad_protocols_name_the_field(protocols):
    with pytest.raises(InputError, match="sim.protocols"):
        SimConfig.from_dict({"protocols": protocols})


def test_config_records_the_published_numbers():
    b = DexGraspBenchConfig()
    assert (b.object_mass, b.force_per_mass, b.trans_threshold, b.angle_threshold_deg) == (0.1, 10.0, 0.05, 15.0)
    assert b.checks * b.check_steps * b.time_step == pytest.approx(2.0)  # 2 s of force per direction
    assert replace(b, kp=1.0).to_json() != b.to_json()


@pytest.mark.parametrize("protocols, ok", [(["six_direction", "dexgraspbench"], True), (["six_direction"], True),
                                           (["dexgraspbench"], False), (["six_direction", "bodex"], False),
                                           (["six_direction", "six_direction"], False)])
def test_schema_bounds_protocols(protocols, ok):
    """The workflow schema accepts what SimConfig accepts (so the DAG build rejects the rest first)."""
    from pathlib import Path

    import jsonschema
    import yaml

    schema = yaml.safe_load((Path(__file__).parents[2] / "workflow" / "schemas" / "config.schema.yaml").read_text())
    sim = {**schema["properties"]["sim"], "$defs": schema["$defs"]}
    valid = jsonschema.Draft202012Validator(sim).is_valid({"protocols": protocols})
    assert valid == ok
    if ok:
        assert SimConfig.from_dict({"protocols": protocols}).protocols == tuple(protocols)
