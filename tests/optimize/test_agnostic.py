"""GenDexGrasp's hand-agnostic contact loss (``alignment: agnostic``): the aligned distance and
predicted contact value of constructed configurations, the chunked search against a brute-force
one, its gradient, batches against single grasps, and the optimiser on it."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from cedex.align import align_contacts, hand_agnostic_maps, spec_mapping
from cedex.hands.model import HandModel
from cedex.optimize.agnostic import (
    COS_GUARD,
    agnostic_contact_loss,
    aligned_distance,
    build_agnostic_targets,
    contact_value,
    nearest_aligned,
    predicted_contact,
    sdf_normals,
)
from cedex.optimize.config import OptimizeConfig
from cedex.optimize.energies import build_contact_targets
from cedex.optimize.init import fibonacci_sphere, initial_poses
from cedex.optimize.optimizer import ContactEnergy, ObjectTask, optimize_grasps, optimize_objects
from cedex.rotations import matrix_to_rot6d
from cedex.seeding import torch_generator
from cedex.tensor_args import TensorArgs

from .test_optimize import Sphere, opposing_maps

F64 = TensorArgs(dtype=torch.float64)
F32 = TensorArgs(dtype=torch.float32)
HAND = "tests/hand_specs/gripper2.yaml"


def one_point(target: float = 1.0):
    """One object point at the origin, normal +z, target ``target``: the targets of one grasp."""
    o = torch.zeros(1, 3, dtype=torch.float64)
    n = torch.tensor([[0.0, 0.0, 1.0]], dtype=torch.float64)
    return build_agnostic_targets(F64, [(o, n)], [torch.tensor([target], dtype=torch.float64)], [0], 1)


def value_at(t, *hand_points) -> float:
    hand = torch.tensor([list(hand_points)], dtype=torch.float64)  # (1, P, 3)
    return float(predicted_contact(hand, t)[0, 0])


def test_hand_point_on_the_object_point_is_full_contact():
    assert value_at(one_point(), (0.0, 0.0, 0.0)) == pytest.approx(1.0, abs=1e-5)
    assert float(aligned_distance(torch.zeros(3), torch.zeros(3), torch.tensor([0.0, 0, 1]))) < 1e-8


def test_five_centimetres_along_the_normal_gives_the_known_value():
    """d = 0.05 exp(2 (1 - cos)), cos = 0.05 / (0.05 + 1e-5): GenDexGrasp's value within its guard."""
    t = one_point()
    got = value_at(t, (0.0, 0.0, 0.05))
    analytic = 1 - 2 * (1 / (1 + math.exp(-10 * math.sqrt(0.05))) - 0.5)
    assert got == pytest.approx(analytic, abs=2e-4)
    d = 0.05 * math.exp(2 * (1 - 0.05 / (0.05 + COS_GUARD)))
    assert got == pytest.approx(1 - 2 * (1 / (1 + math.exp(-10 * math.sqrt(d))) - 0.5), rel=1e-9)
    # the value falls with distance: 1 on the point, ~0.38 at 2 cm, ~0.19 at 5 cm, ~0.09 at 20 cm
    values = [value_at(t, (0.0, 0.0, z)) for z in (0.0, 0.005, 0.02, 0.05, 0.2)]
    assert values == sorted(values, reverse=True) and values[-1] < 0.1


def test_a_point_behind_the_surface_is_farther_than_one_in_front():
    """Behind (against the normal) the same 5 cm count e^4 times: aligned distance 0.05 e^4."""
    o, n = torch.zeros(3, dtype=torch.float64), torch.tensor([0.0, 0, 1], dtype=torch.float64)
    front = float(aligned_distance(torch.tensor([0, 0, 0.05], dtype=torch.float64), o, n))
    behind = float(aligned_distance(torch.tensor([0, 0, -0.05], dtype=torch.float64), o, n))
    side = float(aligned_distance(torch.tensor([0.05, 0, 0], dtype=torch.float64), o, n))
    assert front < side < behind
    assert behind == pytest.approx(0.05 * math.exp(2 * (1 + 0.05 / (0.05 + COS_GUARD))), rel=1e-9)
    assert side == pytest.approx(0.05 * math.e ** 2, rel=1e-9)
    t = one_point()
    assert value_at(t, (0.0, 0.0, -0.05)) < value_at(t, (0.0, 0.0, 0.05))
    # the min over hand points picks the better aligned one, not the nearer one: 1 cm behind
    # (0.01 e^4 = 0.55 m) loses to 5 cm in front
    assert value_at(t, (0.0, 0.0, -0.01), (0.0, 0.0, 0.05)) == pytest.approx(value_at(t, (0.0, 0.0, 0.05)), rel=1e-12)


def test_touching_where_the_target_is_zero_costs():
    """The L1 runs over every object point: a hand on a point the map says is free costs."""
    touch = torch.zeros(1, 1, 3, dtype=torch.float64)
    far = torch.tensor([[[0.0, 0.0, 0.5]]], dtype=torch.float64)
    free = one_point(0.0)
    assert float(agnostic_contact_loss(touch, free)) == pytest.approx(1.0, abs=1e-5)
    assert float(agnostic_contact_loss(far, free)) < 0.1
    wanted = one_point(1.0)
    assert float(agnostic_contact_loss(touch, wanted)) == pytest.approx(0.0, abs=1e-5)


def _random_case(B=3, P=40, sizes=(30, 17), seed=0):
    """Random hand points near two spheres of different point counts (padding in the batch)."""
    g = torch.Generator().manual_seed(seed)
    objects, targets = [], []
    for i, n in enumerate(sizes):
        p = fibonacci_sphere(n) * (0.02 + 0.01 * i)
        objects.append((p, p / p.norm(dim=-1, keepdim=True)))
    for k in range(B):
        targets.append(torch.rand(sizes[k % len(sizes)], generator=g, dtype=torch.float64))
    hand = (torch.rand(B, P, 3, generator=g, dtype=torch.float64) * 2 - 1) * 0.05
    return objects, targets, [k % len(sizes) for k in range(B)], hand


def test_chunked_search_equals_brute_force():
    """Any chunk size gives the argmin of the full (B, N, P) aligned-distance tensor."""
    objects, targets, obj, hand = _random_case()
    t = build_agnostic_targets(F64, objects, targets, obj, 1)
    full = aligned_distance(hand[:, None, :, :], t.points[:, :, None, :], t.normals[:, :, None, :])  # (B, N, P)
    want = full.argmin(-1)
    for chunk in (1, 7, 40 * 3 * 5, 1 << 20):
        assert torch.equal(nearest_aligned(hand, t, chunk), want), chunk
    c = predicted_contact(hand, t)
    torch.testing.assert_close(c, contact_value(full.amin(-1)), rtol=1e-12, atol=1e-14)
    # padded points weigh nothing: each grasp's loss is the mean over its own object's points
    for b in range(3):
        n = targets[b].shape[0]
        want_loss = (c[b, :n] - targets[b]).abs().mean()
        assert float(agnostic_contact_loss(hand, t)[b]) == pytest.approx(float(want_loss), rel=1e-12)


def test_batch_equals_one_grasp_at_a_time():
    objects, targets, obj, hand = _random_case(B=4)
    batch = agnostic_contact_loss(hand, build_agnostic_targets(F64, objects, targets, obj, 1))
    for b in range(4):
        alone = build_agnostic_targets(F64, [objects[obj[b]]], [targets[b]], [0], 1)
        assert float(agnostic_contact_loss(hand[b:b + 1], alone)) == pytest.approx(float(batch[b]), rel=1e-12)


def test_gradcheck_in_float64():
    """The loss's gradient in the hand points (the min's winner, through autograd) against
    finite differences (torch.autograd.gradcheck)."""
    objects, targets, obj, hand = _random_case(B=2, P=6, sizes=(9, 5), seed=3)
    t = build_agnostic_targets(F64, objects, targets, obj, 1)
    assert torch.autograd.gradcheck(lambda h: agnostic_contact_loss(h, t), (hand.clone().requires_grad_(True),),
                                    eps=1e-7, atol=1e-6, rtol=1e-4)


def test_sdf_normals_of_a_sphere():
    pts = fibonacci_sphere(64) * 0.025
    n = sdf_normals(Sphere(), pts)
    torch.testing.assert_close(n, pts / pts.norm(dim=-1, keepdim=True))


def _setup(model, n=512):
    pts = Sphere.surface(n)
    contact, part = opposing_maps(pts)
    aligned = [align_contacts(pts, contact, part, spec_mapping(model.spec))]
    agnostic = [hand_agnostic_maps(contact, model.part_names)]
    return pts, pts / pts.norm(dim=-1, keepdim=True), contact, aligned, agnostic


def test_the_optimisers_agnostic_energy_is_gendexgraspsloss_and_differs_from_the_aligned():
    """At the same poses, the optimiser's agnostic contact term equals GenDexGrasp's formula
    evaluated by brute force over every (object point, hand point) pair; the aligned term
    (a distance in metres, on the contact pairs only) is another number."""
    model = HandModel.load(HAND, F64)
    pts, normals, contact, aligned, agnostic = _setup(model)
    B = 6
    pos, rot, q = initial_poses(model, pts, B, torch_generator(0, "agnostic"))
    cfg_a = OptimizeConfig(n_init=B, top_k=1, alignment="agnostic")
    t = build_agnostic_targets(F64, [(pts, normals)], [agnostic[0].contact], [0], B)
    e_agn = ContactEnergy(model, Sphere(), t, cfg_a)
    terms, _ = e_agn.terms(pos, matrix_to_rot6d(rot), q)
    hand = model.surface_positions(model.forward(pos, rot, q), e_agn.points)  # (B, P, 3)
    full = aligned_distance(hand[:, None], pts[None, :, None], normals[None, :, None]).amin(-1)  # (B, N)
    want = (contact_value(full) - contact[None]).abs().mean(-1)
    torch.testing.assert_close(terms["contact"], want, rtol=1e-10, atol=1e-12)
    targets = build_contact_targets(model, pts, aligned, torch.zeros(B, dtype=torch.long), 0.05)
    e_al = ContactEnergy(model, Sphere(), targets, OptimizeConfig(n_init=B, top_k=1))
    t_al, _ = e_al.terms(pos, matrix_to_rot6d(rot), q)
    assert not torch.allclose(t_al["contact"], terms["contact"], rtol=0.1)
    for k in ("spf", "erf", "srf", "joint_limit"):  # the same physics losses
        torch.testing.assert_close(t_al[k], terms[k])


def test_agnostic_optimisation_decreases_its_energy():
    """The descent lowers the agnostic energy: every map's lowest energy, and the kept grasps'
    contact term below the initial poses' ones."""
    model = HandModel.load(HAND, F32)
    pts, normals, _, _, agnostic = _setup(model)
    cfg = OptimizeConfig(n_init=8, top_k=2, iterations=40, penetration_iterations=5, alignment="agnostic",
                         selection="energy")
    res = optimize_grasps(model, pts, Sphere(), agnostic, cfg, seed_keys=("agn",), object_normals=normals)
    h = res.energy_history_min[:, 0]
    assert h.shape == (45,)
    assert h[-1] < 0.8 * h[0]
    assert res.energy.max() <= res.all_energy.max()
    assert set(res.energy_terms) == {"contact", "spf", "erf", "srf", "joint_limit"}
    assert np.all(res.energy_terms["contact"] < 1.0) and np.all(res.energy_terms["contact"] > 0.0)


def test_agnostic_objects_in_one_batch_agree_with_each_alone():
    """Two objects of different point counts in one batch (each pose its own object's points and
    normals) give each object what optimising it alone gives; normals from the SDF when absent."""
    from .test_batch import CFG, _close, _tasks

    model = HandModel.load(HAND, F32)
    tasks = _tasks(model)[::2]  # the 1024-point sphere and the 512-point small sphere
    tasks = [ObjectTask(t.points, t.sdf, [hand_agnostic_maps(m.contact, model.part_names) for m in t.maps],
                        t.seed_keys) for t in tasks]
    cfg = CFG.with_(alignment="agnostic")
    alone = [optimize_grasps(model, t.points, t.sdf, t.maps, cfg, seed_keys=t.seed_keys) for t in tasks]
    batched = optimize_objects(model, tasks, cfg)
    for t, a, b in zip(tasks, alone, batched):
        _close(b, a, f"agnostic {t.seed_keys[1]}")
    aligned = optimize_objects(model, _tasks(model)[::2], CFG)
    assert not np.allclose(aligned[0].all_energy, batched[0].all_energy, rtol=1e-2)


def test_grasps_file_records_the_settings_and_the_selection_rule(tmp_path):
    """`run_optimize` with the ablations' settings: the grasps file's config attribute names the
    alignment, the physics losses and the selection rule that chose its grasps; with
    ``physics_losses: none`` its energy curves have the main phase's rows only; a rerun writes
    the same bytes."""
    import json

    from cedex.human_parts import HUMAN_PARTS
    from cedex.io.contacts import ContactMaps, write_contacts
    from cedex.io.grasps import read_grasps
    from cedex.objects.prepare import IngestConfig, prepare_object
    from cedex.objects.record import ObjectRecord
    from cedex.optimize.run import run_optimize

    obj = tmp_path / "sphere.h5"
    prepare_object("builtin:sphere_s", obj, object_id="sphere_s", config=IngestConfig(sdf_resolution=24, n_points=512))
    pts = torch.as_tensor(ObjectRecord.load(obj).points, dtype=torch.float64)
    contact = (pts[:, 0].abs() > 0.6 * pts[:, 0].abs().max()).float().numpy()
    part = np.zeros((1, pts.shape[0], 16), dtype=np.float32)
    part[0, :, HUMAN_PARTS.index("index_distal")] = 1
    write_contacts(tmp_path / "c.h5", ContactMaps(contact[None], part))
    cfg = OptimizeConfig(n_init=4, top_k=2, iterations=6, penetration_iterations=3, alignment="agnostic",
                         physics_losses="none", selection="energy")
    for name in ("g.h5", "again.h5"):
        run_optimize(HAND, obj, tmp_path / "c.h5", tmp_path / name, cfg, progress=False)
    assert (tmp_path / "g.h5").read_bytes() == (tmp_path / "again.h5").read_bytes()  # same config, same bytes
    g = read_grasps(tmp_path / "g.h5")
    recorded = json.loads(g.attrs["config"])
    assert (recorded["alignment"], recorded["physics_losses"], recorded["selection"]) == ("agnostic", "none", "energy")
    assert g.groups["history"]["energy_mean"].shape == (6, 1)  # no penetration phase
    np.testing.assert_allclose(g.groups["aligned"]["contact"][0], contact, atol=1e-7)  # the target: the human map
    assert np.all((g.energy_terms["contact"] > 0) & (g.energy_terms["contact"] < 1))
