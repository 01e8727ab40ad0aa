"""The MuJoCo six-direction test: a constructed pinch holds, the object alone drifts as F = m a,
a hand 10 cm away fails, the drives follow the reference rate, results do not depend on the run."""

from __future__ import annotations

import numpy as np
import pytest

from cedex.hands.model import HandModel
from cedex.hands.registry import builtin_names
from cedex.sim.hand_urdf import export_sim_urdfs
from cedex.sim.mujoco_world import MujocoWorld
from cedex.sim.parallel import simulate_grasps
from cedex.sim.protocol import SimConfig
from cedex.sim.six_direction import run_six_direction
from cedex.sim.world import HandAsset

from .analytic import free_displacements
from .conftest import PINCH_HANDS

FAR = np.array([-10.0, -10.0, -10.0])


def _world(case, cfg=None):
    cfg = cfg or SimConfig()
    return MujocoWorld(HandAsset.from_model(case.model, case.urdfs, cfg), case.record, cfg)


@pytest.mark.parametrize("hand", PINCH_HANDS)
def test_constructed_pinch_holds(hand, pinch_cases):
    """The pinch that holds in pybullet holds in MuJoCo under the reference profile, pads in contact."""
    case = pinch_cases(hand)
    pin = case.pinch
    with _world(case) as w:
        out = run_six_direction(w, pin.wrist_pos, case.quat_xyzw, pin.q, w.config.reference)
    assert out.success and out.failure_reason == "ok", (out.failure_reason, out.displacement_m)
    assert out.contacts_after_close >= 2
    assert np.nanmax(out.displacement_m) < w.config.displacement_threshold


@pytest.mark.parametrize("hand", PINCH_HANDS)
def test_pinch_holds_under_small_wrist_shifts(hand, pinch_cases):
    """Not a knife edge: 0.5 mm wrist shifts keep at least 3 of 4 holding."""
    case = pinch_cases(hand)
    pin = case.pinch
    rng = np.random.default_rng(0)
    with _world(case) as w:
        held = [run_six_direction(w, pin.wrist_pos + rng.normal(0, 5e-4, 3), case.quat_xyzw, pin.q,
                                  w.config.reference).success for _ in range(4)]
    assert sum(held) >= 3, held


def test_hand_10cm_away_fails(pinch_cases):
    case = pinch_cases(PINCH_HANDS[0])
    pin = case.pinch
    away = pin.wrist_pos + 0.1 * pin.wrist_pos / np.linalg.norm(pin.wrist_pos)
    with _world(case) as w:
        for prof in w.config.profiles:
            out = run_six_direction(w, away, case.quat_xyzw, pin.q, prof)
            assert not out.success and out.failure_reason == "no_contact"
            assert out.contacts_after_close == 0 and out.displacement_m[0] > w.config.displacement_threshold


@pytest.mark.parametrize("profile", ["reference", "strict"])
def test_object_alone_moves_as_f_equals_ma(profile, pinch_cases):
    """No hand near it: the object follows the analytic path of semi-implicit Euler under force/mass."""
    case = pinch_cases(PINCH_HANDS[0])
    cfg = SimConfig(stop_on_failure=False)
    prof = getattr(cfg, profile)
    with _world(case, cfg) as w:
        out = run_six_direction(w, FAR, np.array([0, 0, 0, 1.0]), case.pinch.q, prof)
        assert np.isclose(w.model.body_mass[w.obj], case.record.mass)
    assert not out.success and out.failure_reason == "no_contact" and out.close_displacement_m == 0.0
    np.testing.assert_allclose(out.displacement_m, free_displacements(cfg, prof), rtol=1e-6)


def test_a_blown_up_object_is_unstable(pinch_cases):
    """A speed limit below the free object's speed flags the run as blown up (``unstable``); a non-finite
    or too fast velocity component, linear or angular, is blown, a slow one is not."""
    case = pinch_cases(PINCH_HANDS[0])
    with _world(case, SimConfig(max_linear_speed=0.05)) as w:
        out = run_six_direction(w, FAR, np.array([0, 0, 0, 1.0]), case.pinch.q, w.config.reference)
    assert not out.success and out.failure_reason == "unstable"
    cfg = SimConfig()
    with _world(case, cfg) as w:
        w.reset(FAR, np.array([0, 0, 0, 1.0]), np.zeros(len(w._qadr)), np.zeros(len(w._qadr)), cfg.reference)
        v = w.data.qvel[w._vadr:w._vadr + 6]
        assert not w.blown()
        for k, value in [(0, np.nan), (4, np.inf), (2, -np.inf), (1, 1.01 * cfg.max_linear_speed),
                         (5, 1.01 * cfg.max_angular_speed)]:
            v[:] = 0.0
            v[k] = value
            assert w.blown(), (k, value)
        v[:] = 0.0
        v[0], v[3] = 0.99 * cfg.max_linear_speed, -0.99 * cfg.max_angular_speed
        assert not w.blown()


def test_drives_close_at_the_reference_rate(pinch_cases):
    """Free fingers (hand far from the object) approach q_close about as exp(-t k/d)."""
    case = pinch_cases(PINCH_HANDS[0])
    with _world(case) as w:
        a = w.hand_asset
        q_open, q_close = a.targets(case.pinch.q)
        w.reset(FAR, [0, 0, 0, 1], a.model_joint_values(q_open), a.model_joint_values(q_close), w.config.reference)
        for _ in range(20):  # 0.2 s
            w.step()
        err0, err = q_close - q_open, q_close - w.actuated_positions()
    rate = w.config.drive.stiffness / w.config.drive.damping
    moved = np.abs(err0) > 0.05
    assert moved.any()
    np.testing.assert_allclose(err[moved] / err0[moved], np.exp(-rate * 0.2), atol=0.1)


def test_same_results_in_any_order_and_with_two_workers(pinch_cases):
    """Four grasps: the same bits in sequence, reversed, and over two worker processes."""
    case = pinch_cases(PINCH_HANDS[0])
    pin = case.pinch
    cfg = SimConfig(stop_on_failure=False)
    asset = HandAsset.from_model(case.model, case.urdfs, cfg)
    shifts = np.array([[0, 0, 0], [0.004, 0, 0], [0.1, 0, 0], [0, -0.003, 0.002]])
    pos = pin.wrist_pos + shifts
    quat = np.tile(pin.wrist_quat_wxyz, (4, 1))
    q = np.tile(pin.q, (4, 1))
    runs = [simulate_grasps(asset, case.record, pos, quat, q, cfg, workers=1, progress=False, engine="mujoco"),
            simulate_grasps(asset, case.record, pos, quat, q, cfg, workers=2, progress=False, engine="mujoco")]
    back = simulate_grasps(asset, case.record, pos[::-1], quat, q, cfg, workers=1, progress=False, engine="mujoco")
    for prof in ("reference", "strict"):
        a, b, c = runs[0][prof], runs[1][prof], back[prof]
        assert np.array_equal(a.displacement_m, b.displacement_m, equal_nan=True)
        assert np.array_equal(a.q_after_close, b.q_after_close, equal_nan=True)
        assert a.failure_reason == b.failure_reason
        assert np.array_equal(a.displacement_m, c.displacement_m[::-1], equal_nan=True)
    assert runs[0]["reference"].success[0] and not runs[0]["reference"].success[2]


def test_world_matches_forward_kinematics(pinch_cases):
    """Every hand body of the MuJoCo model sits where HandModel.forward puts its link."""
    import torch

    from cedex.rotations import quat_wxyz_to_matrix
    from cedex.tensor_args import TensorArgs

    case = pinch_cases(PINCH_HANDS[0])
    model = HandModel.load(case.hand, TensorArgs(dtype=torch.float64))
    pin = case.pinch
    rot = quat_wxyz_to_matrix(torch.from_numpy(pin.wrist_quat_wxyz)[None])
    links = model.forward(torch.from_numpy(pin.wrist_pos)[None], rot, torch.from_numpy(pin.q)[None]).links[0].numpy()
    with _world(case) as w:
        qm = w.hand_asset.model_joint_values(pin.q)
        w.reset(pin.wrist_pos, case.quat_xyzw, qm, qm, w.config.reference)
        names = {w.model.body(b).name.split("/", 1)[-1]: b for b in range(w.model.nbody)}
        checked = 0
        for li, name in enumerate(model.link_names[1:], start=1):
            if name in names:  # links on fixed joints are fused into their parent by MuJoCo's URDF reader
                np.testing.assert_allclose(w.data.xpos[names[name]], links[li, :3, 3], atol=1e-6, err_msg=name)
                checked += 1
    assert checked >= model.dof


@pytest.mark.skipif("barrett" not in builtin_names(), reason="no built-in barrett hand")
def test_coupled_joints_are_driven_not_constrained(cube_record, tmp_path):
    """Barrett's <mimic> joints: no equality constraints, one drive per URDF joint, as in pybullet."""
    model = HandModel.load("barrett")
    cfg = SimConfig()
    asset = HandAsset.from_model(model, export_sim_urdfs(model.tree, tmp_path, model.name), cfg)
    with MujocoWorld(asset, cube_record, cfg) as w:
        assert w.model.neq == 0
        assert w.model.nu == len(asset.model_joint_names) > asset.dof
