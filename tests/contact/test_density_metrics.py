"""Issue 13's density and opposition numbers, and the Bernoulli contact loss, on known cases."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from cedex.contact.config import TrainConfig
from cedex.contact.evaluate import acceptance, opposed_maps
from cedex.contact.model import ContactCVAE
from cedex.errors import InputError
from cedex.human_parts import HUMAN_PARTS


def _sphere(n=2000, seed=0):
    v = np.random.default_rng(seed).normal(size=(n, 3))
    return 0.03 * v / np.linalg.norm(v, axis=1, keepdims=True)


def _map(pts, patches):
    """contact (N,) and part (N,) with each (direction, part name) patch: the points within 40
    degrees of the direction."""
    c, p = np.zeros(len(pts)), np.zeros(len(pts), dtype=np.int64)
    u = pts / np.linalg.norm(pts, axis=1, keepdims=True)
    for d, name in patches:
        sel = u @ (np.asarray(d, float) / np.linalg.norm(d)) > np.cos(np.radians(40))
        c[sel], p[sel] = 1.0, HUMAN_PARTS.index(name)
    return c, p


@pytest.mark.parametrize("angle,expected", [(180, True), (120, True), (60, False), (0, False)])
def test_opposition_follows_the_angle_between_thumb_and_finger(angle, expected):
    pts = _sphere()
    a = np.radians(angle)
    c, p = _map(pts, [((1, 0, 0), "thumb_distal"), ((np.cos(a), np.sin(a), 0), "index_distal")])
    if angle == 0:  # the same patch: all index
        c, p = _map(pts, [((1, 0, 0), "index_distal")])
    assert opposed_maps(pts, c[None], p[None])[0] == expected


def test_opposition_needs_a_thumb_and_counts_other_fingers_not_the_palm():
    pts = _sphere()
    c, p = _map(pts, [((1, 0, 0), "index_distal"), ((-1, 0, 0), "middle_distal")])
    assert not opposed_maps(pts, c[None], p[None])[0]  # two fingers opposed, no thumb
    c, p = _map(pts, [((1, 0, 0), "thumb_distal"), ((-1, 0, 0), "palm")])
    assert not opposed_maps(pts, c[None], p[None])[0]  # thumb against the palm only
    c, p = _map(pts, [((1, 0, 0), "thumb_proximal"), ((0, 1, 0), "index_distal"), ((-1, 0, 0), "little_distal")])
    assert opposed_maps(pts, c[None], p[None])[0]  # the little finger opposes the thumb
    # part probabilities (K, N, P) give the same answer as indices
    probs = np.eye(len(HUMAN_PARTS))[p][None]
    assert opposed_maps(pts, c[None], probs)[0]


def test_acceptance_density_within_a_quarter_of_the_data():
    base = {"improvement": 0.45, "diversity": 0.1, "sample_coherence": 0.9, "sample_opposed": 0.85,
            "data_contact_area": 0.08}
    assert acceptance({**base, "sample_contact_area": 0.09})["contact_area_within_25pct_of_data"]
    assert not acceptance({**base, "sample_contact_area": 0.05})["contact_area_within_25pct_of_data"]
    a = acceptance({**base, "sample_contact_area": 0.07})
    assert a["reconstruction_40pct_below_baseline"] and a["opposed_maps_at_least_0.8"]
    assert not acceptance({**base, "improvement": 0.35})["reconstruction_40pct_below_baseline"]


@pytest.mark.parametrize("w,c", [(1.0, 0.3), (3.0, 0.3), (3.0, 0.8), (10.0, 0.05)])
def test_bce_loss_is_minimised_at_the_weighted_odds(w, c):
    """The per-point minimum of -(w c log s + (1 - c) log(1 - s)) is s* = w c / (w c + 1 - c): the
    gradient vanishes there and points away from it on either side."""
    cfg = TrainConfig(contact_loss="bce", contact_pos_weight=w, lambda_part=0.0, lambda_kl=0.0)
    s_star = w * c / (w * c + 1 - c)

    def grad_at(s):
        logit = torch.tensor([[[np.log(s / (1 - s))]]], dtype=torch.float64, requires_grad=True)
        out = {"contact_logits": logit, "part_logits": torch.zeros(1, 1, 1, 16, dtype=torch.float64),
               "kl_contact": torch.zeros(1, dtype=torch.float64), "kl_part": torch.zeros(1, dtype=torch.float64)}
        total, terms = ContactCVAE.loss(out, torch.tensor([[[c]]], dtype=torch.float64),
                                        torch.zeros(1, 1, 1, dtype=torch.long), 0.0, cfg)
        total.backward()
        assert float(terms["l1"]) == pytest.approx(abs(s - c))  # L1 is still what is logged
        return float(logit.grad)

    assert grad_at(s_star) == pytest.approx(0.0, abs=1e-12)
    assert grad_at(min(0.999, s_star + 0.05)) > 0 > grad_at(max(0.001, s_star - 0.05))


def test_contact_loss_settings_are_checked():
    with pytest.raises(InputError, match="contact_loss"):
        TrainConfig(contact_loss="focal")
    with pytest.raises(InputError, match="contact_pos_weight"):
        TrainConfig(contact_pos_weight=0.0)


def test_training_keeps_only_opposed_maps_when_asked():
    """keep_opposed_maps drops exactly the maps opposed_maps refuses, and objects left without maps."""
    from cedex.contact.config import EvalConfig
    from cedex.contact.data import ObjectMaps
    from cedex.contact.train import keep_opposed_maps

    pts = _sphere()
    maps = [_map(pts, [((1, 0, 0), "thumb_distal"), ((-1, 0, 0), "index_distal")]),  # opposed
            _map(pts, [((1, 0, 0), "thumb_distal"), ((1, 0.3, 0), "index_distal")])]  # same side
    c = torch.tensor(np.stack([m[0] for m in maps]), dtype=torch.float32)
    p = torch.tensor(np.stack([m[1] for m in maps]))
    t = torch.tensor(pts, dtype=torch.float32)
    mk = lambda oid, idx: ObjectMaps(oid, "train", t, t, c[idx], p[idx], None, "", "")  # noqa: E731
    kept, dropped = keep_opposed_maps([mk("a", [0, 1]), mk("b", [1])], 90.0, EvalConfig())
    assert dropped == 2 and [o.object_id for o in kept] == ["a"] and kept[0].n_maps == 1
    assert torch.equal(kept[0].contact[0], c[0])
