"""Energy terms: signs, known values and gradients against finite differences."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch

from cedex.align import align_contacts
from cedex.hands.model import HandModel
from cedex.human_parts import HUMAN_PARTS
from cedex.hands.spec import HandSpec
from cedex.optimize.config import OptimizeConfig
from cedex.optimize.energies import build_contact_targets, erf, joint_limit, part_point_table, spf, srf
from cedex.optimize.init import fibonacci_sphere
from cedex.optimize.optimizer import ContactEnergy
from cedex.tensor_args import TensorArgs

F64 = TensorArgs(dtype=torch.float64)
TESTS = Path(__file__).resolve().parent.parent


class SphereSDF:
    def __init__(self, r):
        self.r = r

    def query(self, p):
        return p.norm(dim=-1) - self.r


def tip_hand() -> HandModel:
    """A palm box and one finger whose tip is a 1 cm sphere."""
    spec = {
        "name": "tip", "wrist_link": "palm",
        "model": {"builtin": {
            "links": [{"name": "palm", "collision": [{"box": {"size": [0.04, 0.04, 0.01]}}]},
                      {"name": "finger", "collision": [{"capsule": {"radius": 0.006, "length": 0.04},
                                                        "origin": {"xyz": [0, 0, 0.02]}}]},
                      {"name": "tip", "collision": [{"sphere": {"radius": 0.01}}]}],
            "joints": [{"name": "bend", "type": "revolute", "parent": "palm", "child": "finger",
                        "origin": {"xyz": [0, 0, 0.005]}, "axis": [0, 1, 0], "limit": [-1.0, 1.0]},
                       {"name": "tipj", "type": "fixed", "parent": "finger", "child": "tip",
                        "origin": {"xyz": [0, 0, 0.06]}}]}},
        "palm": {"center": [0, 0, 0.005], "approach": [0, 0, 1]},
        "parts": [{"name": "palm", "links": ["palm"], "human": ["palm"]},
                  {"name": "finger", "links": ["finger"], "human": ["index_proximal"]},
                  {"name": "tip", "links": ["tip"], "human": ["index_distal"]}],
        "surface": {"spacing": 0.002},
    }
    return HandModel(HandSpec.from_dict(spec, TESTS / "tip.yaml"), F64)


def pose_at(model, pos, q=0.0):
    q = q if isinstance(q, torch.Tensor) else torch.tensor([[q]], dtype=torch.float64)
    return model.forward(torch.tensor([pos], dtype=torch.float64), torch.eye(3, dtype=torch.float64)[None], q)


def test_far_hand_has_no_penetration_and_no_surface_pull():
    m = tip_hand()
    sdf = SphereSDF(0.025)
    pose = pose_at(m, [0.5, 0.0, 0.0])
    pts, _ = m.surface_points(pose)
    d = sdf.query(pts)
    assert float(erf(d, part_point_table(m))) == 0.0
    assert float(spf(d, 0.01, 1.0)) == 0.0


def test_fingertip_one_centimetre_inside_a_sphere():
    """The tip's deepest point is 1 cm inside a 5 cm sphere: its part's ERF term is 1 cm."""
    m = tip_hand()
    R = 0.05
    sdf = SphereSDF(R)
    # the hand below the sphere, pointing up: the tip's top is 0.075 above the wrist;
    # put it 1 cm above the sphere's lowest point (the finger stays outside)
    pose = pose_at(m, [0.0, 0.0, -R + 0.01 - 0.075])
    pts, _ = m.surface_points(pose)
    d = sdf.query(pts)
    table = part_point_table(m)
    per_part_max = torch.relu(-d)[:, table[0]].where(table[1], torch.zeros(())).amax(-1)[0]
    tip = m.part_names.index("tip")
    assert float(per_part_max[tip]) == pytest.approx(0.01, abs=5e-4)
    # ERF is the mean over parts of each part's deepest penetration
    assert float(erf(d, table)) == pytest.approx(float(per_part_max.mean()), rel=1e-12)


def _slide_hand(palm_z: float = -0.03, spacing: float | None = None) -> HandModel:
    """A palm box at ``palm_z`` and two 1 cm sphere fingers 4 cm apart; finger b slides toward a."""
    spec = {
        "name": "slide", "wrist_link": "palm",
        "model": {"builtin": {
            "links": [{"name": "palm", "collision": [{"box": {"size": [0.01, 0.01, 0.01]}, "origin": {"xyz": [0, 0, palm_z]}}]},
                      {"name": "a", "collision": [{"sphere": {"radius": 0.01}}]},
                      {"name": "b", "collision": [{"sphere": {"radius": 0.01}}]}],
            "joints": [{"name": "fa", "type": "fixed", "parent": "palm", "child": "a", "origin": {"xyz": [-0.02, 0, 0]}},
                       {"name": "slide", "type": "prismatic", "parent": "palm", "child": "b",
                        "origin": {"xyz": [0.02, 0, 0]}, "axis": [1, 0, 0], "limit": [-0.04, 0.02]}]}},
        "palm": {"center": [0, 0, 0], "approach": [0, 0, 1]},
        "parts": [{"name": "palm", "links": ["palm"]}, {"name": "a", "links": ["a"]}, {"name": "b", "links": ["b"]}],
    }
    if spacing is not None:
        spec["surface"] = {"spacing": spacing}
    return HandModel(HandSpec.from_dict(spec, TESTS / "slide.yaml"), F64)


def test_self_repulsion_counts_overlap_of_keypoint_spheres():
    """Two 1 cm sphere fingers, one sliding toward the other: SRF = overlap / number of parts."""
    m = _slide_hand()
    names = {(m.link_names[int(m.keypoint_link[i])], m.link_names[int(m.keypoint_link[j])]) for i, j in m.keypoint_pairs.tolist()}
    assert names == {("a", "b")}  # the palm is both spheres' parent
    for q, overlap in ((0.0, 0.0), (-0.01, 0.0), (-0.03, 0.01), (-0.035, 0.015)):
        assert float(srf(m, pose_at(m, [0, 0, 0], q))) == pytest.approx(overlap / 3, abs=1e-12)


def test_srf_gradient_matches_finite_differences():
    m = _slide_hand()
    q0 = torch.tensor([[-0.031]], dtype=torch.float64)
    q = q0.clone().requires_grad_(True)
    srf(m, pose_at(m, [0, 0, 0], q)).sum().backward()
    eps = 1e-7
    num = (srf(m, pose_at(m, [0, 0, 0], float(q0) + eps)) - srf(m, pose_at(m, [0, 0, 0], float(q0) - eps))) / (2 * eps)
    # the overlap shrinks as b slides away: d/dq (0.02 - (0.04 + q)) / 3 = -1/3
    assert float(q.grad) == pytest.approx(float(num), rel=1e-6) and float(q.grad) == pytest.approx(-1 / 3, rel=1e-6)


def test_joint_limit_penalty():
    m = tip_hand()
    q = torch.tensor([[-1.5], [0.2], [1.3]], dtype=torch.float64)
    assert joint_limit(m, q).tolist() == pytest.approx([0.5, 0.0, 0.3])


def _energy_setup():
    m = tip_hand()
    R = 0.03
    pts = fibonacci_sphere(1024) * R
    up = torch.tensor([0.0, 0.0, 1.0], dtype=torch.float64)
    contact = (1 - torch.acos((pts / R @ up).clamp(-1, 1)) / 0.5).clamp(0, 1)
    part = torch.zeros(1024, 16, dtype=torch.float64)
    part[:, HUMAN_PARTS.index("index_distal")] = 1.0
    maps = [align_contacts(pts, contact, part, [(p.name, p.human) for p in m.spec.parts])]
    cfg = OptimizeConfig(n_init=2, top_k=1)
    targets = build_contact_targets(m, pts, maps, torch.zeros(1, dtype=torch.long), cfg.contact_threshold)
    return m, ContactEnergy(m, SphereSDF(R), targets, cfg)


@pytest.mark.parametrize("term", ["contact", "spf", "erf", "joint_limit"])
def test_term_gradients_match_finite_differences(term):
    from cedex.rotations import matrix_to_rot6d, rpy_to_matrix

    m, energy = _energy_setup()
    rot = rpy_to_matrix(torch.tensor([[0.3, -0.2, 0.1]], dtype=torch.float64))
    x0 = {
        "pos": torch.tensor([[0.004, -0.003, -0.034]], dtype=torch.float64),
        "rot6": matrix_to_rot6d(rot),
        "q": torch.tensor([[0.25]], dtype=torch.float64),
    }
    if term == "joint_limit":
        x0["q"] = torch.tensor([[1.2]], dtype=torch.float64)

    def f(pos, rot6, q):
        t, _ = energy.terms(pos, rot6, q)
        return t[term].sum()

    x = {k: v.clone().requires_grad_(True) for k, v in x0.items()}
    val = f(x["pos"], x["rot6"], x["q"])
    val.backward()
    assert torch.isfinite(val)
    eps = 1e-7
    for name in ("pos", "rot6", "q"):
        g = x[name].grad if x[name].grad is not None else torch.zeros_like(x0[name])
        assert torch.isfinite(g).all()
        for i in range(x0[name].shape[1]):
            plus = {k: v.clone() for k, v in x0.items()}
            minus = {k: v.clone() for k, v in x0.items()}
            plus[name][0, i] += eps
            minus[name][0, i] -= eps
            num = (f(**plus) - f(**minus)) / (2 * eps)
            assert float(g[0, i]) == pytest.approx(float(num), rel=2e-3, abs=2e-5), (term, name, i)


def test_faint_map_keeps_its_strongest_pairs():
    """A map below the threshold everywhere still attracts the hand to its own peak (its
    strongest pairs, above half its largest weight), so its loss is not 0 at every pose;
    a map above the threshold is untouched by the fallback."""
    m = tip_hand()
    R = 0.03
    pts = fibonacci_sphere(512) * R
    up = torch.tensor([0.0, 0.0, 1.0], dtype=torch.float64)
    bump = (1 - torch.acos((pts / R @ up).clamp(-1, 1)) / 0.5).clamp(0, 1)  # peak 1 at the pole
    part = torch.zeros(512, 16, dtype=torch.float64)
    part[:, HUMAN_PARTS.index("index_distal")] = 1.0
    mapping = [(p.name, p.human) for p in m.spec.parts]
    strong = align_contacts(pts, bump, part, mapping)
    faint = align_contacts(pts, 0.04 * bump, part, mapping)  # every weight <= 0.04 < 0.05
    t = build_contact_targets(m, pts, [strong, faint], torch.tensor([0, 1]), 0.05)
    w_strong, w_faint = t.weights[0], t.weights[1]
    assert (w_faint > 0).any()
    w_all = faint.contact[:, None] * faint.part  # (N, Bp) the faint map's weights
    assert float(w_all.max()) < 0.05
    kept = w_faint > 0
    assert float(w_faint.max()) == pytest.approx(float(w_all.max()), rel=1e-9)
    assert torch.all(w_faint[kept] > 0.5 * w_all.max())  # only the upper half of its peak
    assert int(kept.sum()) == int((w_all > 0.5 * w_all.max()).sum())
    assert int((w_strong > 0).sum()) == int(((strong.contact[:, None] * strong.part) > 0.05).sum())


def _patch_maps(m, pts: torch.Tensor, n_maps: int, width: float, gen: torch.Generator) -> list:
    """``n_maps`` aligned maps on sphere points (N, 3): contact falling linearly to 0 at
    ``width`` radians from a random centre, random soft human parts."""
    R = float(pts.norm(dim=1).mean())
    mapping = [(p.name, p.human) for p in m.spec.parts]
    maps = []
    for _ in range(n_maps):
        centre = torch.nn.functional.normalize(torch.randn(3, generator=gen, dtype=torch.float64), dim=0)
        c = (1 - torch.acos((pts / R @ centre).clamp(-1, 1)) / width).clamp(0, 1)
        part = torch.softmax(3 * torch.randn(len(pts), 16, generator=gen, dtype=torch.float64), dim=-1)
        maps.append(align_contacts(pts, c, part, mapping))
    return maps


def test_per_map_contact_loss_equals_the_union_evaluation():
    """contact_loss evaluates each map's grasps on that map's pairs only; the result equals
    the weighted mean over the union of pairs (zero weights elsewhere), in any grasp order."""
    from cedex.hands.model import HandModel
    from cedex.optimize.energies import contact_loss
    from cedex.optimize.init import initial_poses
    from cedex.seeding import torch_generator

    m = HandModel.load("allegro", F64)
    gen = torch.Generator().manual_seed(1)
    pts = fibonacci_sphere(512) * 0.04
    maps = _patch_maps(m, pts, 3, 0.6, gen)
    map_of = torch.tensor([2, 0, 1, 0, 2, 1, 1])  # not grouped: the order is restored
    t = build_contact_targets(m, pts, maps, map_of, 0.05)
    assert sum(len(p) for _, _, p, _ in t.groups) < 3 * t.points.shape[0]  # each map has fewer pairs than the union
    pos0, rot0, q0 = initial_poses(m, pts, len(map_of), torch_generator(0, "t"))
    pose = m.forward(pos0, rot0, q0)
    d = m.part_sdf_pairs(pose, t.points, t.part)  # (B, U) over the union
    want = (t.weights * d.abs()).sum(-1) / t.weights.sum(-1)
    assert torch.allclose(contact_loss(m, pose, t), want, rtol=1e-10, atol=1e-12)


def test_srf_with_autograd_equals_the_dense_sum_over_every_pair():
    """With a gradient SRF evaluates only the overlapping (pair, grasp) entries again; its value
    and its gradient equal the dense sum over every pair of every grasp."""
    m = HandModel.load("allegro", F64)
    gen = torch.Generator().manual_seed(5)
    q0 = m.lower + (m.upper - m.lower) * torch.rand(6, m.dof, generator=gen, dtype=torch.float64)
    q = q0.clone().requires_grad_(True)
    sparse = srf(m, pose_at(m, [0, 0, 0], q))
    (sparse * torch.linspace(1, 2, 6, dtype=torch.float64)).sum().backward()
    qd = q0.clone().requires_grad_(True)
    kp = m.keypoints(pose_at(m, [0, 0, 0], qd))
    i, j = m.keypoint_pairs[:, 0], m.keypoint_pairs[:, 1]
    r = m.keypoint_radius
    dense = torch.relu(r[i] + r[j] - (kp[:, i] - kp[:, j]).norm(dim=-1)).sum(-1) / len(m.part_names)
    (dense * torch.linspace(1, 2, 6, dtype=torch.float64)).sum().backward()
    assert float(dense.detach().max()) > 0 and bool((dense == 0).any())  # grasps with overlapping links and without
    assert torch.allclose(sparse, dense, rtol=1e-12, atol=1e-15)
    assert torch.allclose(q.grad, qd.grad, rtol=1e-10, atol=1e-12)
    with torch.no_grad():
        assert torch.allclose(srf(m, pose_at(m, [0, 0, 0], q0)), dense, rtol=1e-12, atol=1e-15)


def test_batched_srf_equals_a_loop_over_grasps_and_pairs():
    """SRF of a batch (point-major keypoint gathers) equals a plain per-grasp, per-pair sum."""
    m = HandModel.load("allegro", F64)
    gen = torch.Generator().manual_seed(4)
    B = 4
    q = m.lower + (m.upper - m.lower) * torch.rand(B, m.dof, generator=gen, dtype=torch.float64)
    pose = pose_at(m, [0, 0, 0], q)
    batched = srf(m, pose)
    kp = m.keypoints(pose)
    r = m.keypoint_radius
    for b in range(B):
        total = sum(max(0.0, float(r[i] + r[j] - (kp[b, i] - kp[b, j]).norm())) for i, j in m.keypoint_pairs.tolist())
        assert float(batched[b]) == pytest.approx(total / len(m.part_names), abs=1e-12)
    assert float(batched.max()) > 0  # random joint values make some links overlap


def test_contact_cells_keep_each_maps_weight_and_move_points_at_most_a_cell():
    """With ``contact_points`` sites the pairs carry the summed weight of their cell's points:
    each map's weight per part is unchanged, every pair lies on a site, and because an SDF is
    1-Lipschitz the loss moves by at most the largest distance from a point to its site."""
    from cedex.optimize.energies import contact_cells, contact_loss
    from cedex.optimize.init import initial_poses
    from cedex.seeding import torch_generator

    m = HandModel.load("allegro", F64)
    gen = torch.Generator().manual_seed(3)
    pts = fibonacci_sphere(1024) * 0.04
    maps = _patch_maps(m, pts, 2, 0.8, gen)
    map_of = torch.tensor([0, 1, 1, 0])
    assert contact_cells(pts, None) is None and contact_cells(pts, 1024) is None
    cells = contact_cells(pts, 128)
    assert len(cells.sites) == 128 and len(torch.unique(cells.sites)) == 128
    site_d = torch.cdist(pts, pts[cells.sites])
    assert torch.equal(site_d.argmin(1), cells.cell)  # each point's cell is its nearest site
    full = build_contact_targets(m, pts, maps, map_of, 0.05)
    coarse = build_contact_targets(m, pts, maps, map_of, 0.05, cells)
    assert coarse.points.shape[0] < full.points.shape[0]
    assert (coarse.points[:, None, :] == pts[cells.sites][None]).all(-1).any(1).all()  # pairs lie on sites
    for b in range(len(m.part_names)):  # the weight of every grasp's map, per part
        assert torch.allclose(coarse.weights[:, coarse.part == b].sum(1), full.weights[:, full.part == b].sum(1),
                              rtol=1e-12, atol=1e-12)
    pos0, rot0, q0 = initial_poses(m, pts, len(map_of), torch_generator(0, "cells"))
    pose = m.forward(pos0 * 0.6, rot0, q0)
    radius = float(site_d.amin(1).max())
    gap = (contact_loss(m, pose, coarse) - contact_loss(m, pose, full)).abs()
    assert float(gap.max()) <= radius + 1e-12
    assert float(gap.max()) > 0  # a different (coarser) set of points


def test_contact_points_must_be_a_positive_count():
    with pytest.raises(Exception, match="contact_points"):
        OptimizeConfig(contact_points=0)
    assert OptimizeConfig(contact_points=None).contact_points is None
