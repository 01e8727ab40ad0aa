"""One batch over several objects: the stacked SDF lookup routes each pose to its own object's
grid, and a batch of 2-3 objects gives each object what optimising it alone gives (the grasps
do not interact), whatever the batch limit; the same inputs give the same bytes."""

from __future__ import annotations

import hashlib

import numpy as np
import pytest
import torch

from cedex.align import align_contacts, spec_mapping
from cedex.errors import InputError
from cedex.hands.model import HandModel
from cedex.human_parts import HUMAN_PARTS
from cedex.objects.sdf import SDFGrid
from cedex.objects.sdf_stack import SDFStack
from cedex.optimize.config import OptimizeConfig
from cedex.optimize.init import fibonacci_sphere
from cedex.optimize.optimizer import ObjectTask, optimize_grasps, optimize_objects, plan_batches
from cedex.tensor_args import TensorArgs

F32 = TensorArgs(dtype=torch.float32)
HAND = "tests/hand_specs/gripper2.yaml"


def _grid(fn, half: float, centre=(0.0, 0.0, 0.0), R: int = 24) -> SDFGrid:
    """An SDFGrid of the analytic SDF ``fn`` sampled on an (R, R, R) cube of half side ``half``."""
    c = np.asarray(centre, dtype=np.float64)
    lin = np.linspace(-half, half, R)
    pts = np.stack(np.meshgrid(lin, lin, lin, indexing="ij"), -1) + c
    values = fn(torch.as_tensor(pts)).numpy().astype(np.float32)
    return SDFGrid.from_arrays(values, c - half, 2 * half / (R - 1), F32)


def _sphere(r):
    return lambda p: p.norm(dim=-1) - r


def _box(h):
    h = torch.tensor(h, dtype=torch.float64)

    def f(p):
        q = p.abs() - h
        return q.clamp_min(0).norm(dim=-1) + q.amax(-1).clamp_max(0)
    return f


def _maps(model: HandModel, pts: torch.Tensor, axes=(0, 1)):
    """A thumb patch opposing an index patch across each axis in ``axes``: one map per axis."""
    out = []
    for a in axes:
        extent = pts[:, a].abs().max()
        r = torch.linalg.norm(pts[:, [i for i in range(3) if i != a]], dim=1)
        plus, minus = (pts[:, a] > 0.6 * extent) & (r < 0.012), (pts[:, a] < -0.6 * extent) & (r < 0.012)
        part = torch.zeros(pts.shape[0], 16, dtype=torch.float64)
        part[plus, HUMAN_PARTS.index("thumb_distal")] = 1.0
        part[minus, HUMAN_PARTS.index("index_distal")] = 1.0
        out.append(align_contacts(pts, (plus | minus).double(), part, spec_mapping(model.spec)))
    return out


def _box_points(h, n: int) -> torch.Tensor:
    g = torch.Generator().manual_seed(n)
    h = torch.tensor(h, dtype=torch.float64)
    pts = (torch.rand(n, 3, generator=g, dtype=torch.float64) * 2 - 1) * h
    axis = torch.arange(n) % 3
    sign = torch.where(torch.arange(n) % 2 == 0, 1.0, -1.0).double()
    pts[torch.arange(n), axis] = sign * h[axis]
    return pts


def _tasks(model: HandModel) -> list[ObjectTask]:
    """Three objects of one grid shape, with different sizes and point counts (one below the
    penetration probe's 512 points, so its probe is padded in the batch)."""
    box = (0.03, 0.02, 0.025)
    sphere_pts = fibonacci_sphere(1024) * 0.025
    box_pts = _box_points(box, 300)
    small_pts = fibonacci_sphere(512) * 0.018
    return [
        ObjectTask(sphere_pts, _grid(_sphere(0.025), 0.045), _maps(model, sphere_pts), ("g", "sphere")),
        ObjectTask(box_pts, _grid(_box(box), 0.05), _maps(model, box_pts, (0, 1, 2)), ("g", "box")),
        ObjectTask(small_pts, _grid(_sphere(0.018), 0.035), _maps(model, small_pts, (1,)), ("g", "small")),
    ]


CFG = OptimizeConfig(n_init=4, top_k=2, iterations=12, penetration_iterations=4)


def _close(a, b, what: str):
    for k in ("wrist_pos", "wrist_quat_wxyz", "q", "energy", "all_energy", "energy_history"):
        x, y = getattr(a, k), getattr(b, k)
        assert x.shape == y.shape, (what, k)
        np.testing.assert_allclose(x, y, rtol=1e-4, atol=2e-5, err_msg=f"{what}: {k}")
    for k in a.energy_terms:
        np.testing.assert_allclose(a.energy_terms[k], b.energy_terms[k], rtol=1e-4, atol=2e-5, err_msg=f"{what}: {k}")
    assert np.array_equal(a.contact_index, b.contact_index) and np.array_equal(a.init_index, b.init_index), what
    for k in a.extra.get("quality", {}):
        np.testing.assert_allclose(a.extra["quality"][k], b.extra["quality"][k], rtol=1e-4, atol=2e-5)


def test_stacked_lookup_matches_each_objects_grid():
    """Values and gradients (autograd through the lookup) of the stack at (P, B, 3) points,
    inside and beyond the boxes, equal each pose's own grid's."""
    grids = [_grid(_sphere(0.025), 0.045), _grid(_box((0.03, 0.02, 0.025)), 0.05, centre=(0.01, 0, -0.01)),
             _grid(_sphere(0.018), 0.035)]
    obj = torch.tensor([2, 0, 1, 1, 0, 2, 1])
    g = torch.Generator().manual_seed(0)
    pts = ((torch.rand(50, len(obj), 3, generator=g) * 2 - 1) * 0.07).requires_grad_(True)  # some beyond the boxes
    stack = SDFStack(grids, obj)
    d = stack.query(pts)
    assert d.shape == (50, len(obj))
    (grad,) = torch.autograd.grad((d * torch.linspace(0.5, 1.5, 50)[:, None]).sum(), pts)
    for b, o in enumerate(obj.tolist()):
        p = pts[:, b].detach().requires_grad_(True)
        want = grids[o].query(p)
        (want_grad,) = torch.autograd.grad((want * torch.linspace(0.5, 1.5, 50)).sum(), p)
        torch.testing.assert_close(d[:, b].detach(), want.detach(), rtol=0, atol=1e-7)
        torch.testing.assert_close(grad[:, b], want_grad, rtol=1e-6, atol=1e-7)
    v, gr = stack.value_and_gradient(pts.detach())
    torch.testing.assert_close(v, d.detach())
    torch.testing.assert_close(gr * torch.linspace(0.5, 1.5, 50)[:, None, None], grad)  # the analytic gradient
    assert float(gr.abs().amax()) > 0.5  # not a vanishing one
    # the routing matters: the same points read in another object's grid differ
    other = SDFStack(grids, (obj + 1) % 3).query(pts.detach())
    assert float((other - d.detach()).abs().max()) > 1e-3


def test_stack_needs_one_grid_shape_and_the_pose_axis():
    a, b = _grid(_sphere(0.02), 0.04, R=24), _grid(_sphere(0.02), 0.04, R=16)
    with pytest.raises(ValueError, match="one shape"):
        SDFStack([a, b], torch.tensor([0, 1]))
    stack = SDFStack([a, a], torch.tensor([0, 1, 1]))
    with pytest.raises(ValueError, match=r"\(\.\.\., 3, 3\)"):
        stack.query(torch.zeros(5, 2, 3))


def test_batched_objects_agree_with_each_object_alone():
    """Three objects in one batch (and cut into batches of 8 grasps: maps of one object in
    different batches, objects sharing one) give each object its own optimisation's grasps,
    energies, curves and quality tests within float rounding."""
    model = HandModel.load(HAND, F32)
    tasks = _tasks(model)
    alone = [optimize_grasps(model, t.points, t.sdf, t.maps, CFG, seed_keys=t.seed_keys) for t in tasks]
    assert len(plan_batches(tasks, CFG.n_init, CFG.batch_poses)) == 1
    for limit in (CFG.batch_poses, 8):
        batched = optimize_objects(model, tasks, CFG.with_(batch_poses=limit))
        for t, a, b in zip(tasks, alone, batched):
            _close(b, a, f"{t.seed_keys[1]}, batch_poses={limit}")
            assert b.all_energy.shape == (len(t.maps), CFG.n_init) and b.energy.shape == (2 * len(t.maps),)
    # the objects' results differ: each pose read its own object
    assert not np.allclose(alone[0].all_energy[:1], alone[2].all_energy[:1], rtol=1e-3)


def test_swapping_objects_swaps_results():
    """The object index routes each pose: reversing the objects reverses the results."""
    model = HandModel.load(HAND, F32)
    tasks = _tasks(model)[:2]
    fwd = optimize_objects(model, tasks, CFG)
    rev = optimize_objects(model, tasks[::-1], CFG)
    _close(fwd[0], rev[1], "sphere")
    _close(fwd[1], rev[0], "box")
    # and the same objects with their SDFs swapped (points, maps kept) give other results
    crossed = [ObjectTask(t.points, o.sdf, t.maps, t.seed_keys) for t, o in zip(tasks, tasks[::-1])]
    assert not np.allclose(optimize_objects(model, crossed, CFG)[0].energy, fwd[0].energy, rtol=1e-3)


def test_plan_batches_cuts_at_maps_and_grid_shapes():
    model = HandModel.load(HAND, F32)
    tasks = _tasks(model)  # 2 + 3 + 1 maps
    plan = lambda limit: [[(u.task, u.map) for u in b] for b in plan_batches(tasks, 4, limit)]  # noqa: E731
    assert plan(512) == [[(0, 0), (0, 1), (1, 0), (1, 1), (1, 2), (2, 0)]]
    assert plan(8) == [[(0, 0), (0, 1)], [(1, 0), (1, 1)], [(1, 2), (2, 0)]]
    assert plan(1) == [[(0, 0)], [(0, 1)], [(1, 0)], [(1, 1)], [(1, 2)], [(2, 0)]]  # at least one map
    odd = tasks[:2] + [ObjectTask(tasks[2].points, _grid(_sphere(0.018), 0.035, R=16), tasks[2].maps)]
    assert [len(b) for b in plan_batches(odd, 4, 512)] == [5, 1]  # another grid shape: its own batch


def test_batch_poses_is_checked():
    with pytest.raises(InputError, match="optimize.batch_poses"):
        OptimizeConfig(batch_poses=0)
    assert OptimizeConfig.from_dict({"batch_poses": 64}).batch_poses == 64


def test_shard_files_same_bytes_and_match_single_runs(tmp_path):
    """`cedex optimize` over two objects writes the same bytes twice, and each file holds what
    that object's own run holds (within float rounding)."""
    from cedex.cli import main as cedex
    from cedex.io.contacts import ContactMaps, write_contacts
    from cedex.io.grasps import read_grasps
    from cedex.objects.prepare import IngestConfig, prepare_object
    from cedex.objects.record import ObjectRecord

    objs, contacts = [], []
    for name in ("sphere_s", "cube_s"):
        obj = tmp_path / f"{name}.h5"
        prepare_object(f"builtin:{name}", obj, object_id=name, config=IngestConfig(sdf_resolution=24, n_points=512))
        pts = torch.as_tensor(ObjectRecord.load(obj).points, dtype=torch.float64)
        r = torch.linalg.norm(pts[:, 1:], dim=1)
        contact = ((pts[:, 0].abs() > 0.6 * pts[:, 0].abs().max()) & (r < 0.012)).float().numpy()
        part = np.zeros((1, pts.shape[0], 16), dtype=np.float32)
        part[0, pts[:, 0] > 0, HUMAN_PARTS.index("thumb_distal")] = 1
        part[0, pts[:, 0] <= 0, HUMAN_PARTS.index("index_distal")] = 1
        write_contacts(tmp_path / f"c_{name}.h5", ContactMaps(np.stack([contact, contact]), np.concatenate([part, part])))
        objs.append(str(obj))
        contacts.append(str(tmp_path / f"c_{name}.h5"))
    cfg = tmp_path / "optimize.yaml"
    cfg.write_text("optimize: {n_init: 4, top_k: 2, iterations: 10, penetration_iterations: 3}\n")
    common = ["optimize", "--hand", HAND, "--config", str(cfg), "--no-progress"]
    for run in ("a", "b"):
        outs = [str(tmp_path / f"{run}_{i}.h5") for i in range(2)]
        assert cedex([*common, "--object", *objs, "--contacts", *contacts, "--out", *outs]) == 0
    for i, obj in enumerate(objs):
        assert cedex([*common, "--object", obj, "--contacts", contacts[i], "--out", str(tmp_path / f"one_{i}.h5")]) == 0
    digest = lambda p: hashlib.sha256((tmp_path / p).read_bytes()).hexdigest()  # noqa: E731
    for i in range(2):
        assert digest(f"a_{i}.h5") == digest(f"b_{i}.h5")
        shard, one = read_grasps(tmp_path / f"a_{i}.h5"), read_grasps(tmp_path / f"one_{i}.h5")
        assert shard.attrs["object_id"] == one.attrs["object_id"] == ("sphere_s", "cube_s")[i]
        for k in ("wrist_pos", "q", "energy"):
            np.testing.assert_allclose(getattr(shard, k), getattr(one, k), rtol=1e-4, atol=2e-5)
    with pytest.raises(SystemExit):
        cedex([*common, "--object", *objs, "--contacts", contacts[0], "--out", str(tmp_path / "x.h5")])


def _batch_energy(model: HandModel, tasks: list[ObjectTask], cfg: OptimizeConfig, agnostic: bool = False):
    """The energy of one batch over all maps of ``tasks`` and its size B (maps x n_init grasps)."""
    from cedex.objects.sdf_stack import pose_sdf
    from cedex.optimize.agnostic import build_agnostic_targets, sdf_normals
    from cedex.optimize.optimizer import ContactEnergy, _aligned_targets, _Unit

    units = [_Unit(i, m) for i, t in enumerate(tasks) for m in range(len(t.maps))]
    object_of = torch.tensor([u.task for u in units]).repeat_interleave(cfg.n_init)
    if agnostic:
        objects = [(t.points, sdf_normals(t.sdf, F32.tensor(t.points))) for t in tasks]
        targets = build_agnostic_targets(F32, objects, [tasks[u.task].maps[u.map].contact for u in units],
                                         [u.task for u in units], cfg.n_init)
    else:
        targets = _aligned_targets(model, tasks, units, list(range(len(tasks))), cfg)
    return ContactEnergy(model, pose_sdf([t.sdf for t in tasks], object_of), targets, cfg), len(object_of)


@pytest.mark.parametrize("agnostic", [False, True])
def test_an_energys_rows_are_those_rows_of_the_batch(agnostic):
    """``ContactEnergy.rows`` (the frozen penetration phase's shrinking batch): the energy of a
    subset of the batch's grasps, evaluated alone, equals those rows of the whole batch's, on
    three objects (the stacked SDF and each map's targets follow their rows)."""
    from cedex.rotations import matrix_to_rot6d

    model = HandModel.load(HAND, F32)
    tasks = _tasks(model)
    energy, B = _batch_energy(model, tasks, CFG, agnostic)
    g = torch.Generator().manual_seed(3)
    pos = (torch.rand(B, 3, generator=g) * 2 - 1) * 0.05
    rot6 = matrix_to_rot6d(torch.linalg.qr(torch.randn(B, 3, 3, generator=g))[0]).float()
    q = model.lower + torch.rand(B, model.dof, generator=g) * (model.upper - model.lower)
    full, d_full = energy.terms(pos.float(), rot6, q.float())
    idx = torch.tensor([1, 5, 6, 13, B - 1])  # rows of every object, some maps whole, some not
    sub, d_sub = energy.rows(idx, B).terms(pos.float()[idx], rot6[idx], q.float()[idx])
    torch.testing.assert_close(d_sub, d_full[idx], rtol=0, atol=1e-7)
    for k in full:
        torch.testing.assert_close(sub[k], full[k][idx], rtol=1e-6, atol=1e-8)
    assert float(full["contact"].std()) > 1e-4  # rows that differ: a wrong routing would show
    wrong, _ = energy.rows(idx.flip(0).sort().values.roll(1), B).terms(pos.float()[idx], rot6[idx], q.float()[idx])
    assert not torch.allclose(wrong["contact"], full["contact"][idx], rtol=1e-3)


def test_the_frozen_phases_shrinking_batch_changes_no_result(monkeypatch):
    """With ``penetration_freeze`` the grasps that have stopped leave the batch every
    FREEZE_CHECK steps; the three objects' grasps, energies and curves are what the full batch
    (never shrunk, each stopped grasp held by a mask) gives, within float rounding."""
    import cedex.optimize.optimizer as optimizer
    from cedex.optimize.optimizer import ContactEnergy

    model = HandModel.load(HAND, F32)
    tasks = _tasks(model)
    cfg = CFG.with_(iterations=20, penetration_iterations=35, penetration_freeze=True, penetration_lr_scale=1.0)
    sizes = []
    inner = ContactEnergy.rows
    monkeypatch.setattr(ContactEnergy, "rows", lambda self, idx, b: sizes.append(idx.numel()) or inner(self, idx, b))
    shrunk = optimize_objects(model, tasks, cfg)
    assert sizes and min(sizes) < 24, sizes  # the batch (6 maps x 4 grasps) did shrink
    ran = list(sizes)
    monkeypatch.setattr(optimizer, "FREEZE_CHECK", 10 ** 9)  # never asks: the whole batch every step
    whole = optimize_objects(model, tasks, cfg)
    assert len(sizes) == len(ran)
    for t, a, b in zip(tasks, shrunk, whole):
        _close(a, b, t.seed_keys[1])
