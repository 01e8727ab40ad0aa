"""The rounding-perturbation mode (CEDEX_PERTURB): exactly what it says, and nothing when unset."""

from __future__ import annotations

import hashlib

import pytest
import torch

from cedex import perturb
from cedex.errors import InputError
from cedex.seeding import derive_seed


def _plain_seed(seed, *keys):
    h = hashlib.sha256(str(seed).encode())
    for k in keys:
        h.update(b"\x1f" + str(k).encode())
    return int.from_bytes(h.digest()[:8], "little") & ((1 << 63) - 1)


def test_parse():
    assert perturb.parse("seed=2, threads=1 ,jitter=1e-6") == perturb.Perturbation(2, 1, 1e-6)
    assert perturb.parse("") == perturb.Perturbation() and not perturb.parse(None).active
    for bad in ("seed=x", "colour=2", "jitter=-1", "seed"):
        with pytest.raises(InputError, match="CEDEX_PERTURB"):
            perturb.parse(bad)


def test_seed_offset_is_one_more_key(monkeypatch):
    monkeypatch.delenv(perturb.ENV, raising=False)
    assert derive_seed(7, "optimize", "allegro", "cube_s") == _plain_seed(7, "optimize", "allegro", "cube_s")
    monkeypatch.setenv(perturb.ENV, "seed=3")
    assert derive_seed(7, "optimize", "allegro") == _plain_seed(7, "optimize", "allegro", "perturb", 3)
    monkeypatch.setenv(perturb.ENV, "jitter=1e-6")  # no seed offset: seeds unchanged
    assert derive_seed(7, "x") == _plain_seed(7, "x")


def test_jitter_moves_initial_poses_by_its_size(monkeypatch):
    from cedex.hands.model import HandModel
    from cedex.optimize.init import initial_poses

    model = HandModel.load("allegro")
    pts = torch.randn(256, 3, generator=torch.Generator().manual_seed(0), dtype=torch.float64) * 0.03
    monkeypatch.delenv(perturb.ENV, raising=False)
    base = initial_poses(model, pts, 64, torch.Generator().manual_seed(1))
    monkeypatch.setenv(perturb.ENV, "jitter=1e-4")
    moved = initial_poses(model, pts, 64, torch.Generator().manual_seed(1))
    dpos = (moved[0] - base[0]).norm(dim=-1)
    # 3-D Gaussian of sigma 1e-4 per axis: mean norm 1.6e-4
    assert 0.5e-4 < float(dpos.mean()) < 3e-4
    R = moved[1] @ base[1].transpose(-1, -2)
    angle = torch.arccos(((R.diagonal(dim1=-2, dim2=-1).sum(-1) - 1) / 2).clamp(-1, 1))
    assert 0 < float(angle.mean()) < 5e-4
    torch.testing.assert_close(moved[1] @ moved[1].transpose(-1, -2), torch.eye(3, dtype=torch.float64).expand(64, 3, 3))
    lo, hi = model.lower.double(), model.upper.double()
    assert bool(((moved[2] >= lo) & (moved[2] <= hi)).all())
    assert 0 < float((moved[2] - base[2]).abs().max()) < 1e-3
    monkeypatch.setenv(perturb.ENV, "seed=0")  # no jitter: the same poses bit for bit
    again = initial_poses(model, pts, 64, torch.Generator().manual_seed(1))
    for a, b in zip(again, base):
        assert torch.equal(a, b)


def test_threads_override(monkeypatch):
    before = torch.get_num_threads()
    try:
        monkeypatch.setenv(perturb.ENV, "threads=2")
        perturb.set_threads(1)
        assert torch.get_num_threads() == 2
        monkeypatch.delenv(perturb.ENV)
        perturb.set_threads(1)
        assert torch.get_num_threads() == 1
    finally:
        torch.set_num_threads(before)
