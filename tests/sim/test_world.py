"""The pybullet world: split hand bodies reproduce the model's kinematics, the drives approach
their targets at the reference rate, a free object follows F = m a, grasps do not see each other."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from cedex.errors import InputError
from cedex.hands.model import HandModel
from cedex.hands.registry import builtin_names
from cedex.rotations import matrix_to_quat_wxyz_np, random_rotations, wxyz_to_xyzw
from cedex.sim.hand_urdf import export_sim_urdfs, split_tree
from cedex.sim.protocol import SimConfig
from cedex.sim.six_direction import run_six_direction
from cedex.sim.world import HandAsset, SimWorld
from cedex.tensor_args import TensorArgs

from .analytic import free_displacements

F64 = TensorArgs(dtype=torch.float64)
FAR = np.array([-10.0, -10.0, -10.0])  # a wrist the free object never comes near (it moves toward +x, +y, +z)


def _world(hand, record, tmp_path, config=None, split=True):
    model = HandModel.load(hand)
    cfg = config or SimConfig()
    urdfs = export_sim_urdfs(model.tree, tmp_path, model.name, split=split)
    return SimWorld(HandAsset.from_model(model, urdfs, cfg), record, cfg)


@pytest.mark.parametrize("hand", ["tests/hand_specs/gripper2.yaml", "leap"])
def test_split_bodies_match_forward_kinematics(hand, cube_record, tmp_path):
    """Every link frame of the per-chain bodies equals HandModel.forward (couplings applied)."""
    model = HandModel.load(hand, F64)
    parts = split_tree(model.tree)
    assert sum(len(t.links) - (i > 0) for i, t in enumerate(parts)) == len(model.tree.links)
    world = _world(hand, cube_record, tmp_path)
    p, cid = world.p, world.client
    where = {}
    for body in world.bodies:
        for i in range(p.getNumJoints(body, physicsClientId=cid)):
            where[p.getJointInfo(body, i, physicsClientId=cid)[12].decode()] = (body, i)
    g = torch.Generator().manual_seed(0)
    rot = random_rotations(3, g)
    pos = torch.randn(3, 3, generator=g, dtype=torch.float64) * 0.1
    q = model.lower + (model.upper - model.lower) * torch.rand(3, model.dof, generator=g, dtype=torch.float64)
    ours = model.forward(pos, rot, q).links.numpy()
    asset = world.hand_asset
    for b in range(3):
        qm = asset.model_joint_values(q[b].numpy())
        world.reset(pos[b].numpy(), wxyz_to_xyzw(matrix_to_quat_wxyz_np(rot[b].numpy())), qm, qm, world.config.reference)
        for li, name in enumerate(model.link_names[1:], start=1):
            body, idx = where[name]
            st = p.getLinkState(body, idx, computeForwardKinematics=True, physicsClientId=cid)
            np.testing.assert_allclose(st[4], ours[b, li, :3, 3], atol=1e-6, err_msg=name)
            R = np.asarray(p.getMatrixFromQuaternion(st[5])).reshape(3, 3)
            np.testing.assert_allclose(R, ours[b, li, :3, :3], atol=1e-5, err_msg=name)
    world.close()


def test_drives_close_at_the_reference_rate(cube_record, tmp_path):
    """Free fingers approach q_close as exp(-t k/d): the PhysX PD (1000, 200) of the reference."""
    world = _world("tests/hand_specs/gripper2.yaml", cube_record, tmp_path)
    a = world.hand_asset
    q = np.array([0.3, 0.4, 0.2])
    q_open, q_close = a.targets(q)
    world.reset(FAR, [0, 0, 0, 1], a.model_joint_values(q_open), a.model_joint_values(q_close), world.config.reference)
    rate = world.config.drive.stiffness / world.config.drive.damping
    for _ in range(20):  # 0.2 s
        world.step()
    err0 = q_close - q_open
    err = q_close - world.actuated_positions()
    moved = np.abs(err0) > 1e-6
    np.testing.assert_allclose(err[moved] / err0[moved], np.exp(-rate * 0.2), rtol=0.05)
    world.close()


@pytest.mark.parametrize("profile,force_substeps", [("reference", None), ("strict", None), ("reference", 1)])
def test_object_alone_moves_as_f_equals_ma(profile, force_substeps, cube_record, tmp_path):
    """No hand near it: the object leaves at once, along the analytic free path of the six forces
    (with the force phases' own physics step where ``force_substeps`` sets one)."""
    cfg = SimConfig(stop_on_failure=False, force_substeps=force_substeps)
    world = _world("tests/hand_specs/gripper2.yaml", cube_record, tmp_path, cfg)
    prof = getattr(cfg, profile)
    out = run_six_direction(world, FAR, np.array([0, 0, 0, 1.0]), np.zeros(3), prof)
    assert not out.success and out.failure_reason == "no_contact"
    assert out.close_displacement_m == 0.0 and out.contacts_after_close == 0
    np.testing.assert_allclose(out.displacement_m, free_displacements(cfg, prof), rtol=1e-6)
    assert out.displacement_m[0] > 0.02  # it fails the test in the first phase
    assert out.steps == cfg.close_steps * cfg.substeps + len(cfg.directions) * cfg.force_steps * cfg.force_step_count
    world.close()


def test_stop_on_failure_and_unstable(cube_record, tmp_path):
    world = _world("tests/hand_specs/gripper2.yaml", cube_record, tmp_path, SimConfig(stop_at_threshold=False))
    out = run_six_direction(world, FAR, np.array([0, 0, 0, 1.0]), np.zeros(3), world.config.reference)
    assert out.failure_reason == "no_contact" and np.isfinite(out.displacement_m[0])
    assert np.all(np.isnan(out.displacement_m[1:]))  # not simulated past the first failed phase
    assert out.steps == (world.config.close_steps + world.config.force_steps) * world.config.substeps
    world.close()
    # a speed limit below the free object's speed: flagged as a blown-up simulation
    world = _world("tests/hand_specs/gripper2.yaml", cube_record, tmp_path, SimConfig(max_linear_speed=0.05))
    out = run_six_direction(world, FAR, np.array([0, 0, 0, 1.0]), np.zeros(3), world.config.reference)
    assert not out.success and out.failure_reason == "unstable"
    world.close()


def test_grasps_do_not_see_each_other(pinch_cases, cube_record):
    """The same grasp gives the same bits first, after other grasps, and in a fresh world."""
    case = pinch_cases("leap")
    cfg = SimConfig(stop_on_failure=False)
    asset = HandAsset.from_model(case.model, case.urdfs, cfg)
    pin = case.pinch
    grasps = [(pin.wrist_pos + d, case.quat_xyzw, pin.q) for d in
              (np.zeros(3), np.array([0.004, 0, 0]), np.array([0.1, 0.0, 0.0]), np.array([0, -0.003, 0.002]))]
    with SimWorld(asset, case.record, cfg) as w:
        forward = [run_six_direction(w, *g, prof) for g in grasps for prof in cfg.profiles]
        backward = [run_six_direction(w, *g, prof) for g in reversed(grasps) for prof in reversed(cfg.profiles)][::-1]
    with SimWorld(asset, case.record, cfg) as w:
        fresh = [run_six_direction(w, *grasps[3], prof) for prof in cfg.profiles]
    for a, b in zip(forward, backward):
        assert a.failure_reason == b.failure_reason
        assert np.array_equal(a.displacement_m, b.displacement_m, equal_nan=True)
        assert np.array_equal(a.q_after_close, b.q_after_close, equal_nan=True)
    for a, b in zip(forward[-2:], fresh):
        assert np.array_equal(a.displacement_m, b.displacement_m, equal_nan=True) and a.steps == b.steps


# four optimised Allegro grasps of the 6 cm cube (tests/benchmarks/bench_sim.py); without the contact
# flush of SimWorld.reset the second and the fourth came out differently after the first than alone
ALLEGRO_CUBE_GRASPS = [
    ([-0.066507205, -0.057599109, -0.0035284], [0.698488414, -0.576593995, -0.415521145, 0.083639711],
     [-0.469999999, 0.602362096, 1.393029332, 1.618000031, -0.061698366, 0.165804446, 0.165095642, 0.043556869,
      0.019103657, 0.349428445, 0.325505286, 0.100638531, 1.17697525, 0.244029284, 0.44479385, 0.323053151]),
    ([0.029389504, 0.090499088, 0.02234553], [0.026924845, -0.743878007, 0.590856373, 0.311141998],
     [0.469999999, 0.953686714, 0.898134291, 0.646576822, -0.053709924, 0.126955688, 0.239402294, 0.26919654,
      0.05744902, 0.060970314, 0.287471265, 0.101898924, 1.396000028, 0.565626323, 0.739326596, 0.337849021]),
    ([-0.047256943, 0.049637623, -0.068729207], [0.765926778, 0.373665422, -0.452888191, -0.261959314],
     [-0.296071172, 0.620423079, 0.910226882, 1.442478657, -0.012758962, 0.210271642, 0.386573166, 0.257131249,
      0.072518058, 0.231281698, 0.193727002, 0.119671993, 1.372645736, 0.055214155, 0.416759104, 0.018633815]),
    ([0.036310118, 0.028452093, -0.074505955], [0.51985538, 0.213255569, -0.758367777, -0.330379665],
     [-0.196346417, 0.606661618, 0.881335139, 0.552772164, 0.084277868, 0.176290035, 0.287881523, 0.237401664,
      0.026810555, 0.22008191, 0.026316328, 0.289696574, 1.183395028, 0.264961511, 1.154906511, 1.702926993]),
]


@pytest.mark.skipif("allegro" not in builtin_names(), reason="no built-in allegro hand")
def test_optimised_grasps_do_not_see_each_other(cube_record, tmp_path):
    """Grasps that touch the object with different links: one world in sequence = a fresh world each."""
    cfg = SimConfig()
    model = HandModel.load("allegro")
    asset = HandAsset.from_model(model, export_sim_urdfs(model.tree, tmp_path, model.name), cfg)
    if asset.dof != len(ALLEGRO_CUBE_GRASPS[0][2]):
        pytest.skip("the allegro spec changed its joints")
    grasps = [(np.array(p), wxyz_to_xyzw(np.array(q) / np.linalg.norm(q)), np.array(j)) for p, q, j in ALLEGRO_CUBE_GRASPS]
    with SimWorld(asset, cube_record, cfg) as w:
        seq = [run_six_direction(w, *g, cfg.reference) for g in grasps]
    for g, a in zip(grasps, seq):
        with SimWorld(asset, cube_record, cfg) as w:
            b = run_six_direction(w, *g, cfg.reference)
        assert a.failure_reason == b.failure_reason and a.steps == b.steps
        assert np.array_equal(a.displacement_m, b.displacement_m, equal_nan=True)
        assert np.array_equal(a.q_after_close, b.q_after_close, equal_nan=True)


def test_stop_at_threshold_ends_the_failing_phase(cube_record, tmp_path):
    """A free object: the early stop gives the same verdict at the first control step past 2 cm, not after 1 s."""
    outs = {}
    for early in (False, True):
        cfg = SimConfig(stop_at_threshold=early)
        with _world("tests/hand_specs/gripper2.yaml", cube_record, tmp_path, cfg) as world:
            outs[early] = run_six_direction(world, FAR, np.array([0, 0, 0, 1.0]), np.zeros(3), cfg.reference)
    full, early = outs[False], outs[True]
    assert (full.success, full.failure_reason) == (early.success, early.failure_reason) == (False, "no_contact")
    # the analytic free path: the first control step n whose displacement reaches the threshold
    a, dt, sub = cfg.reference.force_per_mass, cfg.dt, cfg.substeps
    n = next(n for n in range(1, cfg.force_steps + 1) if a * dt * dt * (n * sub) * (n * sub + 1) / 2 >= 0.02)
    assert early.steps == (cfg.close_steps + n) * sub < full.steps
    assert 0.02 <= early.displacement_m[0] < full.displacement_m[0]
    np.testing.assert_allclose(early.displacement_m[0], a * dt * dt * (n * sub) * (n * sub + 1) / 2, rtol=1e-6)


@pytest.mark.skipif("allegro" not in builtin_names(), reason="no built-in allegro hand")
@pytest.mark.parametrize("early", [False, True])
def test_a_grasp_after_a_stopped_one_is_a_fresh_grasp(early, cube_record, tmp_path):
    """The world's hand and object bodies are reused: a grasp stopped with the object in flight (or pushed
    out of the fingers) must leave no velocity, pose, joint state or contact behind. Each optimised grasp,
    run right after such grasps, gives the bits of the same grasp in a fresh world, in both profiles."""
    cfg = SimConfig(stop_at_threshold=early)
    model = HandModel.load("allegro")
    asset = HandAsset.from_model(model, export_sim_urdfs(model.tree, tmp_path, model.name), cfg)
    if asset.dof != len(ALLEGRO_CUBE_GRASPS[0][2]):
        pytest.skip("the allegro spec changed its joints")
    grasps = [(np.array(p), wxyz_to_xyzw(np.array(q) / np.linalg.norm(q)), np.array(j)) for p, q, j in ALLEGRO_CUBE_GRASPS]
    away = (FAR, np.array([0, 0, 0, 1.0]), grasps[0][2])  # the object flies off: stopped mid-phase when early
    seq = []
    with SimWorld(asset, cube_record, cfg) as w:
        for g in grasps[:2]:
            first = run_six_direction(w, *away, cfg.strict)
            assert not first.success and np.isfinite(first.displacement_m[0])
            seq.append([run_six_direction(w, *g, prof) for prof in cfg.profiles])
    fresh = []
    for g in grasps[:2]:
        with SimWorld(asset, cube_record, cfg) as w:
            fresh.append([run_six_direction(w, *g, prof) for prof in cfg.profiles])
    for a_, b_ in zip(seq, fresh):
        for a, b in zip(a_, b_):
            assert (a.success, a.failure_reason, a.steps) == (b.success, b.failure_reason, b.steps)
            assert np.array_equal(a.displacement_m, b.displacement_m, equal_nan=True)
            assert np.array_equal(a.q_after_close, b.q_after_close, equal_nan=True)
            assert a.close_displacement_m == b.close_displacement_m and a.contacts_after_close == b.contacts_after_close


class _Still:
    """A stand-in world whose object and joints follow a given list of states, one per call."""

    def __init__(self, states):
        self.states = iter(states)

    def object_pose(self):
        self.now = next(self.states)
        return self.now[:3], self.now[3:7]

    def actuated_positions(self):
        return self.now[7:]


def test_settling_needs_the_whole_window_still():
    """At rest only after ``window`` steps that moved less than the tolerance, in position, angle and joints alike."""
    from cedex.sim.six_direction import Settling

    rest = np.array([0.01, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.3, 0.4])
    still = [rest + 1e-7 * k for k in range(6)]
    w, s = _Still(still), Settling(3, 1e-5)
    assert [s.settled(w) for _ in range(6)] == [False] * 3 + [True] * 3
    for i, what in ((0, "position"), (8, "joint")):
        moving = [rest.copy() for _ in range(6)]
        moving[-1][i] += 2e-5  # one coordinate moved more than the tolerance over the window
        w, s = _Still(moving), Settling(3, 1e-5)
        assert [s.settled(w) for _ in range(6)] == [False] * 3 + [True, True, False], what
    turning = [rest.copy() for _ in range(5)]
    c, sn = np.cos(1e-5), np.sin(1e-5)  # a 2e-5 rad turn about z
    turning[-1][3:7] = [c, 0.0, 0.0, sn]
    w, s = _Still(turning), Settling(3, 1e-5)
    assert [s.settled(w) for _ in range(5)] == [False] * 3 + [True, False]
    w, s = _Still(still), Settling(0, 1e-5)
    assert not any(s.settled(w) for _ in range(6))  # 0: never at rest


def test_settling_has_its_own_angle_and_joint_tolerances():
    """The joints' and the orientation's tolerances are their own (None: the position's): a finger still
    creeping 2e-5 rad a window is at rest under a 1e-4 rad joint tolerance, and the object moving 2e-5 m is not."""
    from cedex.sim.six_direction import Settling

    rest = np.array([0.01, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.3, 0.4])
    creeping = [rest + np.r_[np.zeros(7), 2e-5 / 3 * k, 0.0] for k in range(6)]  # 2e-5 rad over 3 steps
    w, s = _Still(creeping), Settling(3, 1e-5)
    assert not any(s.settled(w) for _ in range(6))
    w, s = _Still(creeping), Settling(3, 1e-5, joint_tolerance=1e-4)
    assert [s.settled(w) for _ in range(6)] == [False] * 3 + [True] * 3
    # a prismatic joint (its position in m) is held to the position's tolerance, a revolute one beside it is not
    w, s = _Still(creeping), Settling(3, 1e-5, joint_tolerance=1e-4, prismatic=[True, False])
    assert not any(s.settled(w) for _ in range(6))
    w, s = _Still(creeping), Settling(3, 1e-5, joint_tolerance=1e-4, prismatic=[False, True])
    assert [s.settled(w) for _ in range(6)] == [False] * 3 + [True] * 3
    sliding = [rest + np.r_[2e-5 / 3 * k, np.zeros(8)] for k in range(6)]
    w, s = _Still(sliding), Settling(3, 1e-5, angle_tolerance=1.0, joint_tolerance=1.0)
    assert not any(s.settled(w) for _ in range(6))  # the position's tolerance still holds
    c, sn = np.cos(1e-5), np.sin(1e-5)
    turning = [rest.copy() for _ in range(5)]
    turning[-1][3:7] = [c, 0.0, 0.0, sn]  # 2e-5 rad
    w, s = _Still(turning), Settling(3, 1e-5, angle_tolerance=1e-4)
    assert [s.settled(w) for _ in range(5)] == [False] * 3 + [True, True]


@pytest.mark.parametrize("field,value", [("settle_joint_tolerance", 0.0), ("settle_angle_tolerance", -1e-3),
                                         ("settle_joint_tolerance", True)])
def test_bad_settle_settings_name_their_field(field, value):
    with pytest.raises(InputError, match=f"sim.{field}"):
        SimConfig.from_dict({field: value})


@pytest.mark.skipif("allegro" not in builtin_names(), reason="no built-in allegro hand")
def test_a_held_grasp_settles_with_the_same_verdict(cube_record, tmp_path):
    """A held optimised grasp comes to rest in its force phases: the settled run skips most of them and keeps
    the verdict and the displacements within the tolerance's reach; its trajectory repeats the resting state."""
    model = HandModel.load("allegro")
    base = SimConfig()
    asset = HandAsset.from_model(model, export_sim_urdfs(model.tree, tmp_path, model.name), base)
    if asset.dof != len(ALLEGRO_CUBE_GRASPS[0][2]):
        pytest.skip("the allegro spec changed its joints")
    p, q, j = ALLEGRO_CUBE_GRASPS[0]
    g = (np.array(p), wxyz_to_xyzw(np.array(q) / np.linalg.norm(q)), np.array(j))
    outs = {}
    for settle in (0, 10):
        cfg = base.with_(settle_steps=settle)
        with SimWorld(asset, cube_record, cfg) as w:
            outs[settle] = run_six_direction(w, *g, cfg.reference, trajectory=True)
    full, settled = outs[0], outs[10]
    assert full.success and settled.success
    assert settled.steps < full.steps - base.force_steps * base.substeps  # more than a phase's worth skipped
    np.testing.assert_allclose(settled.displacement_m, full.displacement_m, atol=1e-3)
    assert np.array_equal(settled.q_after_close, full.q_after_close)  # the closing is never shortened
    assert np.all(np.isfinite(settled.trajectory.object_pos)) and np.all(np.isfinite(settled.trajectory.q))
