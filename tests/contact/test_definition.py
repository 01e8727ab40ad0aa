"""ContactOpt's capsule contact: values on a plane, the part map, the checks."""

from __future__ import annotations

import numpy as np
import pytest

from cedex.contact.definition import ContactDefinition, contact_from_hand_points
from cedex.errors import InputError
from cedex.human_parts import HUMAN_PARTS


def _plane(n=21, spacing=0.002):
    g = (np.arange(n) - n // 2) * spacing
    x, y = np.meshgrid(g, g, indexing="ij")
    pts = np.stack([x.ravel(), y.ravel(), np.zeros(n * n)], 1)
    return pts, np.tile([0.0, 0.0, 1.0], (n * n, 1))


def test_capsule_values_match_contactopt():
    pts = np.array([[0.0, 0.0, 0.0]])
    nrm = np.array([[0.0, 0.0, 1.0]])
    d = ContactDefinition()
    for height, want in ((0.0005, 1.0), (-0.001, 1.0), (0.0015, 1.0), (0.003, 0.4), (0.0105, 0.1)):
        c, _ = contact_from_hand_points(pts, nrm, [[0.0, 0.0, height]], [0], d)
        # distance to the capsule axis (from -1.5 mm to +0.5 mm along the normal) over 1 mm
        s = max(height - 0.0005, 0.0) / 0.001
        assert c[0] == pytest.approx(min(1.0, 1.0 / (s + 1e-4)) if s > 0 else 1.0, rel=1e-4)
        assert c[0] == pytest.approx(want, rel=1e-3)
    # beside the capsule: lateral distance counts in full
    c, _ = contact_from_hand_points(pts, nrm, [[0.004, 0.0, 0.0]], [0], d)
    assert c[0] == pytest.approx(0.25, rel=1e-3)


def test_patch_and_nearest_part():
    pts, nrm = _plane()
    hand = np.array([[-0.01, 0.0, 0.0004], [0.01, 0.0, 0.0004]])
    part = ["thumb_distal", "index_distal"]
    c, p = contact_from_hand_points(pts, nrm, hand, part)
    assert c.shape == (len(pts),) and c.dtype == np.float32 and p.dtype == np.int64
    i_left = np.argmin(np.linalg.norm(pts - [-0.01, 0, 0], axis=1))
    i_mid = np.argmin(np.linalg.norm(pts - [0.0, 0.02, 0], axis=1))
    assert c[i_left] == pytest.approx(1.0)
    assert 0 < c[i_mid] < 0.1  # decays smoothly with distance
    assert HUMAN_PARTS[p[i_left]] == "thumb_distal"
    assert HUMAN_PARTS[p[np.argmin(np.linalg.norm(pts - [0.012, 0.01, 0], axis=1))]] == "index_distal"
    # indices and names give the same maps; the chunk size changes nothing
    c2, p2 = contact_from_hand_points(pts, nrm, hand, [HUMAN_PARTS.index(n) for n in part], ContactDefinition(chunk=7))
    np.testing.assert_array_equal(c, c2)
    np.testing.assert_array_equal(p, p2)


@pytest.mark.parametrize("decay", ["inverse", "inverse_square", "sigmoid", "linear"])
def test_decays_are_monotone(decay):
    pts, nrm = _plane()
    c, _ = contact_from_hand_points(pts, nrm, [[0.0, 0.0, 0.0004]], [0], ContactDefinition(decay=decay))
    r = np.linalg.norm(pts, axis=1)
    order = np.argsort(r)
    assert np.all(np.diff(c[order]) <= 1e-6)
    assert c.max() <= 1 and c.min() >= 0


def test_bad_inputs():
    pts, nrm = _plane(5)
    with pytest.raises(InputError, match="hand_part.*wrist_distal"):
        contact_from_hand_points(pts, nrm, [[0, 0, 0.001]], ["wrist_distal"])
    with pytest.raises(InputError, match="object_normals"):
        contact_from_hand_points(pts, None, [[0, 0, 0.001]], [0])
    with pytest.raises(InputError, match="object_normals.*shape"):
        contact_from_hand_points(pts, nrm[:3], [[0, 0, 0.001]], [0])
    with pytest.raises(InputError, match="hand_part"):
        contact_from_hand_points(pts, nrm, [[0, 0, 0.001]], [16])
    with pytest.raises(InputError, match="contact_definition.radius"):
        ContactDefinition.from_dict({"radius": 1.0})
    with pytest.raises(InputError, match="contact_definition.decay"):
        ContactDefinition(decay="gaussian")


def test_kd_tree_search_equals_the_full_distance_matrix():
    from cedex.contact.definition import contact_from_hand_points_dense
    from cedex.contact.synthetic import primitive_surface, synthetic_hand

    pts, nrm = primitive_surface("box", {"extents": (0.05, 0.08, 0.03)}, 512, 0)
    for seed, gt in enumerate(["pinch", "power"]):
        hand, lab = synthetic_hand(pts, nrm, gt, np.random.default_rng(seed))
        for d in (ContactDefinition(), ContactDefinition(caps_top=0.002, caps_bot=0.0005, caps_rad=0.003, decay="linear")):
            c, p = contact_from_hand_points(pts, nrm, hand, lab, d)
            c2, p2 = contact_from_hand_points_dense(pts, nrm, hand, lab, d)
            np.testing.assert_allclose(c, c2, atol=1e-6)
            assert (p != p2).mean() < 0.01  # only exact ties may differ
