"""Pre-simulation grasp quality: force-closure margins of known contact sets, agreement with a
linear program on random ones, the per-grasp tests against brute force, the selection order."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch
from scipy.optimize import linprog

from cedex.align import AlignedMaps, align_contacts, spec_mapping
from cedex.hands.model import HandModel, HandPose
from cedex.optimize.config import OptimizeConfig
from cedex.optimize.init import fibonacci_sphere
from cedex.optimize.optimizer import optimize_grasps
from cedex.optimize.quality import (GraspQuality, closure_margin, grasp_quality, passes_selection, pooled_top_k,
                                   selection_key)
from cedex.rotations import quat_wxyz_to_matrix
from cedex.sim.penetration import initial_penetration
from cedex.tensor_args import TensorArgs
from cedex.human_parts import HUMAN_PARTS
from tests.optimize.test_optimize import Cube, opposing_maps

DIRS = fibonacci_sphere(2048)


def margin_of(*normals) -> float:
    n = torch.nn.functional.normalize(torch.tensor(normals, dtype=torch.float64), dim=-1)
    return float(closure_margin(n, torch.zeros(len(n), dtype=torch.long), 1, DIRS)[0])


def test_margins_of_known_contact_sets():
    assert margin_of([0, 0, 1], [0, 0, -1]) == pytest.approx(0.0, abs=0.05)  # two opposed: closure with any friction
    assert margin_of([0, 0, 1], [0.1, 0, 1], [0, 0.1, 1]) < -0.9  # one face: no friction closes it
    three = [[math.cos(a), math.sin(a), 0] for a in (0, 2 * math.pi / 3, 4 * math.pi / 3)]
    assert margin_of(*three) == pytest.approx(0.0, abs=0.05)  # planar: needs friction against the normal axis
    tetra = [[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]]
    assert 1 / 3 <= margin_of(*tetra) < 1 / 3 + 0.04  # frictionless closure in 3-D; sampling only overestimates a minimum
    # a grasp without contacts
    assert float(closure_margin(torch.zeros(0, 3), torch.zeros(0, dtype=torch.long), 2, DIRS)[1]) == -2.0


def _closure_by_lp(normals: np.ndarray, mu: float, edges: int = 32) -> bool:
    """Force closure by linear programming: every axis and its opposite is a non-negative
    combination of the friction cones' edges (the cones span R^3 iff they contain +-e_k)."""
    cols = []
    for n in normals:
        f = -n / np.linalg.norm(n)
        a = np.array([1.0, 0, 0]) if abs(f[0]) < 0.9 else np.array([0, 1.0, 0])
        t1 = np.cross(f, a)
        t1 /= np.linalg.norm(t1)
        t2 = np.cross(f, t1)
        for ang in 2 * np.pi * np.arange(edges) / edges:
            cols.append(f + mu * (np.cos(ang) * t1 + np.sin(ang) * t2))
    A = np.array(cols).T  # (3, E)
    for target in np.concatenate([np.eye(3), -np.eye(3)]):
        r = linprog(np.zeros(A.shape[1]), A_eq=A, b_eq=target, bounds=(0, None), method="highs")
        if r.status != 0:
            return False
    return True


@pytest.mark.parametrize("mu", [0.3, 0.5, 1.0])  # the default run's selection friction, 0.5, OptimizeConfig's
def test_closure_agrees_with_a_linear_program_on_random_contacts(mu):
    rng = np.random.default_rng(0)
    bound = -math.sin(math.atan(mu))
    agree = checked = 0
    for _ in range(120):
        k = rng.integers(2, 5)
        normals = rng.normal(size=(k, 3))
        normals[:, 2] = np.abs(normals[:, 2]) * rng.choice([0.2, 1.0, 3.0])  # many one-sided sets
        m = margin_of(*normals.tolist())
        if abs(m - bound) < 0.03:  # the sampled directions decide only away from the bound
            continue
        checked += 1
        agree += (m > bound) == _closure_by_lp(normals, mu)
    assert checked > 80 and agree == checked


def _allegro_on_cube():
    model = HandModel.load("allegro", TensorArgs(dtype=torch.float64))
    shape = Cube()
    pts = shape.surface(2048)
    contact, part = opposing_maps(pts)
    return model, shape, pts, [align_contacts(pts, contact, part, spec_mapping(model.spec))]


def _pose_of(model, res):
    f64 = lambda a: torch.as_tensor(a, dtype=torch.float64)  # noqa: E731
    return model.forward(f64(res.wrist_pos), quat_wxyz_to_matrix(f64(res.wrist_quat_wxyz)), f64(res.q))


def test_grasp_tests_equal_brute_force_and_the_physics_test_depth():
    model, shape, pts, maps = _allegro_on_cube()
    res = optimize_grasps(model, pts, shape, maps, OptimizeConfig(n_init=8, top_k=8, iterations=60, selection="energy"))
    pose = _pose_of(model, res)
    qual = grasp_quality(model, shape, pose, contact_distance=0.003, friction=1.0, chunk=3)
    depth = initial_penetration(model, shape, res.wrist_pos, res.wrist_quat_wxyz, res.q)
    assert np.allclose(qual.penetration.numpy(), depth, atol=1e-6)
    surf = model.surface_positions(pose)
    for g in range(8):
        d = shape.query(surf[g])
        touching = d.abs() < 0.003
        assert int(qual.links_in_contact[g]) == len(set(model.surface_body[touching].tolist()))  # rigid bodies
        # the margin from the contacts' normals (autograd of the analytic cube SDF), one grasp at a time
        p = surf[g][touching].clone().requires_grad_(True)
        (n,) = torch.autograd.grad(shape.query(p).sum(), p)
        one = closure_margin(torch.nn.functional.normalize(n, dim=-1), torch.zeros(len(p), dtype=torch.long), 1,
                             fibonacci_sphere(256))
        assert float(qual.closure_margin[g]) == pytest.approx(float(one[0]) if len(p) else -2.0, abs=1e-9)
    assert (qual.links_in_contact > 0).any()


def test_selection_key_is_lexicographic():
    energy = torch.tensor([0.5, 0.1, 0.3, 0.2, 0.05, 0.4], dtype=torch.float32)
    q = GraspQuality(
        penetration=torch.tensor([0.0, 0.0, 0.0, 0.021, 0.0, 0.0]),
        links_in_contact=torch.tensor([3, 3, 5, 6, 1, 5]),
        closure_margin=torch.zeros(6),
        force_closure=torch.tensor([True, True, True, True, False, True]),
    )
    # closure and shallow first (by more links, then energy), then no closure, then too deep
    assert torch.argsort(selection_key(energy, q, 0.01)).tolist() == [2, 5, 1, 0, 4, 3]
    assert torch.argsort(selection_key(energy, q, 0.05)).tolist() == [3, 2, 5, 1, 0, 4]
    # each 5 mm of penetration counts as one link fewer: grasp 3 (6 links, 2.1 cm) scores 2
    assert torch.argsort(selection_key(energy, q, 0.05, 0.005)).tolist() == [2, 5, 1, 0, 3, 4]
    deeper = GraspQuality(torch.tensor([0.0, 0.0, 0.0045, 0.0, 0.0, 0.0]), q.links_in_contact, q.closure_margin,
                          q.force_closure)
    # grasp 2 (5 links, 4.5 mm deep) scores 5 - 2 = 3 and falls behind 5 (5 links, 0 mm), among 0 and 1 by energy
    assert torch.argsort(selection_key(energy, deeper, 0.01, 0.002)).tolist() == [3, 5, 1, 2, 0, 4]


def _untouched_by_brute_force(model, shape, pose, aligned, cfg) -> np.ndarray:
    """(B,) per grasp, the parts with a contact target (c p above the threshold) none of whose surface
    points lies within the selection's contact distance of the object (or inside it)."""
    w = aligned.contact[:, None] * aligned.part  # (N, Bp)
    mapped = ((w > cfg.contact_threshold).any(0)).numpy()
    d = shape.query(model.surface_positions(pose)).numpy()  # (B, P)
    part = model.surface.part.numpy()
    out = []
    for g in range(d.shape[0]):
        out.append(sum(1 for b in np.nonzero(mapped)[0] if not (d[g, part == b] < cfg.selection_contact_distance).any()))
    return np.array(out)


def test_a_far_mapped_part_ranks_after_grasps_whose_mapped_parts_touch():
    """Grasp 0 is the best by every other test (closure, links, energy) but leaves a mapped part away
    from the object: it ranks after grasp 1 and 2, whose mapped parts all touch; a penetrating grasp stays last."""
    energy = torch.tensor([0.01, 0.5, 0.3, 0.02], dtype=torch.float64)
    q = GraspQuality(
        penetration=torch.tensor([0.0, 0.0, 0.0, 0.02]),
        links_in_contact=torch.tensor([6, 2, 1, 6]),
        closure_margin=torch.zeros(4),
        force_closure=torch.tensor([True, False, False, True]),
        untouched_parts=torch.tensor([1, 0, 0, 0]),
    )
    assert torch.argsort(selection_key(energy, q, 0.01)).tolist() == [1, 2, 0, 3]
    two = GraspQuality(q.penetration, q.links_in_contact, q.closure_margin, q.force_closure, torch.tensor([1, 2, 0, 0]))
    assert torch.argsort(selection_key(energy, two, 0.01)).tolist() == [2, 0, 1, 3]  # fewer far parts first
    assert two.rejected.tolist() == [True, True, False, False]


def test_untouched_mapped_parts_of_a_constructed_pose():
    """Allegro at rest above a plane touching only its lowest part: a map on that part passes, a map
    that also targets the part farthest from the plane counts that one as untouched; parts the map
    does not target never count, however far."""
    from cedex.optimize.energies import build_contact_targets
    from cedex.optimize.quality import mapped_parts

    model = HandModel.load("allegro", TensorArgs(dtype=torch.float64))
    pose = model.forward(torch.zeros(1, 3, dtype=torch.float64), torch.eye(3, dtype=torch.float64)[None],
                         torch.as_tensor(model.limits_np[0], dtype=torch.float64)[None])
    pts = model.surface_positions(pose)[0]
    part = model.surface.part
    low = torch.full((len(model.part_names),), float("inf"), dtype=torch.float64)
    per_part_min = low.scatter_reduce(0, part, pts[:, 2], reduce="amin")
    near, far = int(per_part_min.argmin()), int(per_part_min.argmax())

    class Plane:
        def query(self, p):
            return p[..., 2] - float(per_part_min[near]) + 0.001  # the lowest point 1 mm inside

    # object points under the two parts (the plane's surface); maps onto the robot parts directly
    obj = torch.tensor([[0.0, 0.0, float(per_part_min[near])], [0.01, 0.0, float(per_part_min[near])]],
                       dtype=torch.float64)
    maps = []
    for targeted in ([near], [near, far]):
        pm = torch.zeros(2, len(model.part_names), dtype=torch.float64)
        pm[0, targeted[0]] = 1.0
        pm[1, targeted[-1]] = 1.0
        maps.append(AlignedMaps(torch.ones(2, dtype=torch.float64), pm, pm.T.clone(), tuple(model.part_names)))
    map_of = torch.tensor([0, 1])
    targets = build_contact_targets(model, obj, maps, map_of, 0.05)
    mapped = mapped_parts(targets, 2, len(model.part_names))
    assert mapped.sum(1).tolist() == [1, 2] and bool(mapped[1, far]) and bool(mapped[0, near])
    both = HandPose(pose.links.expand(2, -1, -1, -1))
    qual = grasp_quality(model, Plane(), both, contact_distance=0.003, mapped=mapped)
    assert qual.untouched_parts.tolist() == [0, 1]
    assert qual.rejected.tolist() == [False, True]
    assert grasp_quality(model, Plane(), both).untouched_parts is None


def _allegro_on_cube_with_palm_map():
    """The cube's opposed thumb/index map, and the same with the palm also mapped on the +z face."""
    from tests.optimize.test_optimize import HALF

    model, shape, pts, maps = _allegro_on_cube()
    contact, part = opposing_maps(pts)
    top = (pts[:, 2] > HALF * 0.99) & (torch.linalg.norm(pts[:, :2], dim=1) < 0.01)
    contact[top], part[top] = 1.0, 0.0
    part[top, HUMAN_PARTS.index("palm")] = 1.0
    return model, shape, pts, maps + [align_contacts(pts, contact, part, spec_mapping(model.spec))]


def test_the_rule_counts_rejections_per_map_and_keeps_passing_candidates_first():
    """Two maps on the cube: thumb/index opposed (every candidate reaches both), and the same with the
    palm also mapped on the +z face (most candidates leave it away). The file's per-map rejection
    counts equal the brute-force ones over all candidates, and each map keeps its passing candidates
    before any rejected one, the rest filled with the fewest parts away."""
    model, shape, pts, maps = _allegro_on_cube_with_palm_map()
    cfg = OptimizeConfig(n_init=12, top_k=12, iterations=40, penetration_iterations=5, selection_mapped_parts=True)
    every = optimize_grasps(model, pts, shape, maps, cfg)
    pose = _pose_of(model, every)
    untouched = np.concatenate([_untouched_by_brute_force(model, shape, HandPose(pose.links[k * 12:(k + 1) * 12]),
                                                          maps[k], cfg) for k in range(2)])
    assert np.array_equal(every.extra["quality"]["untouched_parts"], untouched)
    rejected = [int((untouched[k * 12:(k + 1) * 12] > 0).sum()) for k in range(2)]
    assert every.extra["quality"]["rejected_per_map"].tolist() == rejected
    assert rejected[0] < rejected[1] and 0 < rejected[1] < 12  # the constructed case has both kinds
    for k in range(2):  # written in the selection order: passing first, then fewer parts away (too deep: last)
        u = untouched[k * 12:(k + 1) * 12]
        deep = every.extra["quality"]["penetration_m"][k * 12:(k + 1) * 12] > cfg.selection_max_penetration
        assert np.all(np.diff(u[~deep]) >= 0) and np.all(np.diff(deep.astype(int)) >= 0)
    kept = optimize_grasps(model, pts, shape, maps, cfg.with_(top_k=4))
    assert np.array_equal(kept.init_index, np.concatenate([every.init_index[k * 12:k * 12 + 4] for k in range(2)]))
    assert kept.extra["quality"]["rejected_per_map"].tolist() == rejected  # counted over all candidates, not the kept
    # off (the default): the same candidates counted, the order without the mapped-part level
    off = optimize_grasps(model, pts, shape, maps, cfg.with_(selection_mapped_parts=False))
    assert off.extra["quality"]["rejected_per_map"].tolist() == rejected
    q = off.extra["quality"]
    assert sorted(q["untouched_parts"].tolist()) == sorted(untouched.tolist())  # the same candidates
    score = q["links_in_contact"] - np.floor(q["penetration_m"] / cfg.selection_penetration_step)
    for k in range(2):  # written in the order of the other levels alone
        m = slice(k * 12, (k + 1) * 12)
        order = np.lexsort((off.energy[m], -score[m], ~q["force_closure"][m].astype(bool),
                            q["penetration_m"][m] > cfg.selection_max_penetration))
        assert np.array_equal(order, np.arange(12))


def test_quality_selection_keeps_the_first_of_the_rank():
    """The kept grasps are the first top_k of all grasps in the selection order, with the tests
    recomputed here from the written poses; with selection: energy, the lowest energies."""
    model, shape, pts, maps = _allegro_on_cube()
    cfg = OptimizeConfig(n_init=12, top_k=12, iterations=40, penetration_iterations=5, selection_mapped_parts=True)
    every = optimize_grasps(model, pts, shape, maps, cfg)
    pose = _pose_of(model, every)
    qual = grasp_quality(model, shape, pose)
    score = qual.links_in_contact.numpy() - np.floor(qual.penetration.numpy() / cfg.selection_penetration_step)
    untouched = _untouched_by_brute_force(model, shape, pose, maps[0], cfg)
    order = np.lexsort((every.energy, -score, ~qual.force_closure.numpy(), untouched,
                        qual.penetration.numpy() > cfg.selection_max_penetration))
    assert np.array_equal(order, np.arange(12))  # written in the selection order
    assert np.array_equal(every.extra["quality"]["untouched_parts"], untouched)
    assert every.extra["quality"]["rejected_per_map"].tolist() == [int((untouched > 0).sum())]
    assert np.array_equal(every.extra["quality"]["force_closure"], qual.force_closure.numpy())
    assert len(set(every.extra["quality"]["force_closure"].tolist())) == 2 or len(set(qual.links_in_contact.tolist())) > 1
    kept = optimize_grasps(model, pts, shape, maps, cfg.with_(top_k=4))
    assert np.array_equal(kept.init_index, every.init_index[:4])
    plain = optimize_grasps(model, pts, shape, maps, cfg.with_(top_k=4, selection="energy"))
    assert np.array_equal(plain.init_index, every.init_index[np.argsort(every.energy, kind="stable")][:4])
    with pytest.raises(Exception, match="optimize.selection"):
        OptimizeConfig(selection="best")


@pytest.mark.parametrize("seed", range(40))
def test_pooled_selection_keeps_every_passing_candidate_it_can_and_borrows_the_best(seed):
    """Random keys and pass flags (K maps x M candidates): the pooled rule keeps K x T distinct
    candidates; as many passing ones as there are, up to K x T; each map's own best passing ones
    (up to T); borrowed ones no worse than any passing candidate left out; a failing candidate only
    in its own map's slots, and only its map's lowest-key failing ones. Where all or none pass it is
    the per-map top T."""
    g = torch.Generator().manual_seed(seed)
    K, M = int(torch.randint(1, 6, (1,), generator=g)), int(torch.randint(2, 9, (1,), generator=g))
    T = int(torch.randint(1, M + 1, (1,), generator=g))
    key = torch.randn(K, M, generator=g, dtype=torch.float64)
    passing = torch.rand(K, M, generator=g) < float(torch.rand(1, generator=g))
    slots = pooled_top_k(key, passing, T)
    assert slots.shape == (K, T)
    flat = slots.reshape(-1).tolist()
    assert len(set(flat)) == K * T
    kept_pass = [i for i in flat if passing.reshape(-1)[i]]
    assert len(kept_pass) == min(K * T, int(passing.sum()))
    for k in range(K):
        own_pass = [k * M + j for j in torch.argsort(key[k], stable=True).tolist() if passing[k, j]][:T]
        assert set(own_pass) <= set(slots[k].tolist())
        own_fail = [i for i in slots[k].tolist() if not passing.reshape(-1)[i]]
        assert all(i // M == k for i in own_fail)
        fail_order = [k * M + j for j in torch.argsort(key[k], stable=True).tolist() if not passing[k, j]]
        assert own_fail == fail_order[:len(own_fail)]
    borrowed = [i for k in range(K) for i in slots[k].tolist() if i // M != k]
    left = [i for i in range(K * M) if passing.reshape(-1)[i] and i not in flat]
    if borrowed and left:
        assert max(float(key.reshape(-1)[i]) for i in borrowed) <= min(float(key.reshape(-1)[i]) for i in left)
    top = torch.topk(key, T, dim=1, largest=False, sorted=True).indices + torch.arange(K)[:, None] * M
    if bool(passing.all()) or not bool(passing.any()):
        assert slots.tolist() == top.tolist()


def test_pooled_selection_in_the_optimiser_equals_the_rule_on_every_candidate():
    """Two maps on the cube, the second asking for the palm on the +z face: with
    ``selection_pool: object`` the kept grasps are :func:`pooled_top_k` of every candidate's key and
    pass flag (recomputed from the file that keeps them all), each with its own map's index, and
    a map short of passing candidates holds ones of the other map."""
    model, shape, pts, maps = _allegro_on_cube_with_palm_map()
    # depth allowed to 5 cm: at 40 iterations most candidates are deeper than 1 cm, and the case needs passing ones
    cfg = OptimizeConfig(n_init=12, top_k=12, iterations=40, penetration_iterations=5, selection_mapped_parts=True,
                         selection_max_penetration=0.05)
    every = optimize_grasps(model, pts, shape, maps, cfg)
    q = every.extra["quality"]
    t = lambda k: torch.as_tensor(q[k])  # noqa: E731
    qual = GraspQuality(t("penetration_m"), t("links_in_contact"), t("closure_margin"), t("force_closure"),
                        t("untouched_parts"))
    key = selection_key(torch.as_tensor(every.energy), qual, cfg.selection_max_penetration,
                        cfg.selection_penetration_step)
    passing = passes_selection(qual, cfg.selection_max_penetration)
    rows = torch.stack([torch.nonzero(torch.as_tensor(every.contact_index) == k)[:, 0] for k in range(2)])  # (K, M)
    assert 0 < int(passing[rows[1]].sum()) < 4 <= int(passing[rows[0]].sum()) - 4  # map 1 is short; map 0 can lend
    want = rows.reshape(-1)[pooled_top_k(key[rows], passing[rows], 4).reshape(-1)]
    pooled = optimize_grasps(model, pts, shape, maps, cfg.with_(top_k=4, selection_pool="object"))
    ident = lambda r, idx: list(zip(r.contact_index[idx].tolist(), r.init_index[idx].tolist()))  # noqa: E731
    assert ident(pooled, np.arange(8)) == ident(every, want.numpy())
    assert pooled.contact_index[4:].tolist().count(0) > 0  # the short map's slots hold map 0's grasps
    assert np.array_equal(pooled.q, every.q[want.numpy()])
    with pytest.raises(Exception, match="optimize.selection_pool"):
        OptimizeConfig(selection_pool="shard")
