"""Topological merging on constructed contact maps."""

from __future__ import annotations

import math

import pytest
import torch

from cedex.align import align_contacts, merge_pair, merge_parts, remap_toward
from cedex.human_parts import HUMAN_PARTS
from cedex.optimize.init import fibonacci_sphere

R = 0.05
PTS = fibonacci_sphere(4096) * R
CENTRE = torch.zeros(3, dtype=torch.float64)


def patch(direction, width=0.3):
    d = torch.nn.functional.normalize(torch.tensor(direction, dtype=torch.float64), dim=0)
    ang = torch.acos((PTS / R @ d).clamp(-1, 1))
    return (1 - ang / width).clamp(0, 1)


def centroid_dir(c):
    m = (c[:, None] * PTS).sum(0) / c.sum()
    return torch.nn.functional.normalize(m, dim=0)


def angle(a, b):
    return math.degrees(float(torch.acos((a @ b).clamp(-1, 1))))


def test_merged_patch_lies_between_the_two_patches():
    a, b = patch([1.0, 0.0, 0.0]), patch([0.0, 1.0, 0.0])
    merged = merge_pair(PTS, a, b, CENTRE)
    da, db, dm = centroid_dir(a), centroid_dir(b), centroid_dir(merged)
    assert angle(da, db) == pytest.approx(90, abs=1)
    # each patch moves halfway toward the other: both land around the 45-degree bisector
    assert angle(dm, da) == pytest.approx(45, abs=5) and angle(dm, db) == pytest.approx(45, abs=5)
    bisector = torch.nn.functional.normalize(da + db, dim=0)
    contacted = merged > 0
    # the merged region is compact around the bisector, not two separate patches
    assert max(angle(torch.nn.functional.normalize(p, dim=0), bisector) for p in PTS[contacted]) < 35
    assert float(merged[(PTS / R @ da) > math.cos(math.radians(10))].sum()) == 0.0


def test_sum_rule_where_both_remapped_parts_land():
    a, b = patch([1.0, 0.0, 0.0]), patch([0.0, 1.0, 0.0])
    ma = (a[:, None] * PTS).sum(0) / a.sum()
    mb = (b[:, None] * PTS).sum(0) / b.sum()
    ra, rb = remap_toward(PTS, a, mb, CENTRE), remap_toward(PTS, b, ma, CENTRE)
    merged = merge_pair(PTS, a, b, CENTRE)
    assert torch.equal(merged, ra + rb)
    both = (ra > 0) & (rb > 0)
    assert both.sum() > 10  # the two remapped patches overlap ...
    assert torch.all(merged[both] > torch.maximum(ra, rb)[both])  # ... and there their values add


def test_one_to_one_mapping_leaves_the_maps_unchanged():
    g = torch.Generator().manual_seed(0)
    contact = patch([1.0, 0.2, 0.0]) + patch([-1.0, 0.0, 0.3])
    contact = contact.clamp(0, 1)
    labels = torch.randint(0, 16, (PTS.shape[0],), generator=g)
    part = torch.nn.functional.one_hot(labels, 16).double()
    mapping = [(h, (h,)) for h in HUMAN_PARTS]
    out = align_contacts(PTS, contact, part, mapping)
    assert torch.allclose(out.contact, contact)
    on = contact > 0
    assert torch.allclose(out.part[on], part[on])


def test_three_parts_merge_as_the_pairwise_sequence():
    a, b, c = patch([1.0, 0.0, 0.0]), patch([0.0, 1.0, 0.0]), patch([0.0, 0.0, 1.0])
    seq = merge_pair(PTS, merge_pair(PTS, a, b, CENTRE), c, CENTRE)
    assert torch.equal(merge_parts(PTS, [a, b, c], CENTRE), seq)
    # and through align_contacts with a spec-style mapping
    part = torch.zeros(PTS.shape[0], 16, dtype=torch.float64)
    names = ["ring_distal", "little_distal", "middle_distal"]
    stacked = torch.stack([a, b, c], 1)
    owner = stacked.argmax(1)
    for i, n in enumerate(names):
        part[:, HUMAN_PARTS.index(n)] = (owner == i).double()
    contact = stacked.amax(1)
    out = align_contacts(PTS, contact, part, [("merged", tuple(names))])
    expect = merge_parts(PTS, [contact * part[:, HUMAN_PARTS.index(n)] for n in names], CENTRE)
    assert torch.allclose(out.per_part[0], expect)


def test_unmapped_human_parts_are_dropped_and_parts_normalised():
    a, b = patch([1.0, 0.0, 0.0]), patch([-1.0, 0.0, 0.0])
    part = torch.zeros(PTS.shape[0], 16, dtype=torch.float64)
    part[:, HUMAN_PARTS.index("thumb_distal")] = (a > 0).double()
    part[:, HUMAN_PARTS.index("ring_distal")] = (b > 0).double()
    out = align_contacts(PTS, torch.maximum(a, b), part, [("tip", ("thumb_distal",)), ("palm", ("palm",))])
    assert torch.allclose(out.contact, a)
    assert torch.allclose(out.part[a > 0].sum(1), torch.ones(int((a > 0).sum()), dtype=torch.float64))
