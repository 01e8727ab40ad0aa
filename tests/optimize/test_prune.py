"""``optimize.prune_at`` / ``prune_keep``: successive halving in the main phase. After ``prune_at``
steps each contact map goes on with its ``prune_keep`` lowest-energy grasps only; the others keep
the parameters they had then. The grasps do not interact, so a survivor ends exactly where the
unpruned run takes it, and a pruned grasp ends where the unpruned run had it at that step."""

from __future__ import annotations

import numpy as np
import pytest
import torch

import cedex.optimize.optimizer as optimizer
from cedex.errors import InputError
from cedex.hands.model import HandModel
from cedex.optimize.config import OptimizeConfig
from cedex.optimize.optimizer import ContactEnergy, optimize_grasps, optimize_objects, prune_rows

from .test_batch import F32, HAND, _close, _tasks

CFG = OptimizeConfig(n_init=6, top_k=2, iterations=12, penetration_iterations=6, penetration_freeze=True)
PRUNE_AT, KEEP = 5, 3


def test_prune_rows_keeps_each_groups_lowest_in_row_order():
    e = torch.tensor([0.5, 0.1, 0.9, 0.3,   # group 0: 0.1 (row 1), 0.3 (row 3)
                      0.2, 0.2, 0.7, 0.2])  # group 1: a three-way tie, the lower rows win
    assert prune_rows(e, 2, 2).tolist() == [1, 3, 4, 5]
    assert prune_rows(e, 1, 3).tolist() == [1, 4, 5]  # one group of 8: 0.1, then the first two 0.2s
    assert prune_rows(e, 4, 2).tolist() == list(range(8))  # keep the whole group: every row


def _energies_per_step(monkeypatch) -> list[torch.Tensor]:
    """Every ContactEnergy.total of the run that follows, in call order (the main phase's first)."""
    calls: list[torch.Tensor] = []
    inner = ContactEnergy.total

    def total(self, t):
        e = inner(self, t)
        calls.append(e.detach().clone())
        return e

    monkeypatch.setattr(ContactEnergy, "total", total)
    return calls


def test_survivors_end_as_unpruned_and_the_pruned_stop_at_the_prune(monkeypatch):
    model = HandModel.load(HAND, F32)
    task = _tasks(model)[1]  # the box: 3 maps
    K, M = len(task.maps), CFG.n_init
    steps = _energies_per_step(monkeypatch)
    full = optimize_grasps(model, task.points, task.sdf, task.maps, CFG, seed_keys=task.seed_keys)
    main = steps[:CFG.iterations]  # (B,) each: the energy of step i's parameters, before its update
    kept = []
    inner = optimizer.prune_rows
    monkeypatch.setattr(optimizer, "prune_rows", lambda *a: kept.append(inner(*a)) or kept[-1])
    pruned = optimize_grasps(model, task.points, task.sdf, task.maps,
                             CFG.with_(prune_at=PRUNE_AT, prune_keep=KEEP), seed_keys=task.seed_keys)
    # the survivors: each map's KEEP lowest energies of the step before the prune (an independent argsort)
    before = main[PRUNE_AT - 1].numpy().reshape(K, M)
    want = sorted(k * M + int(j) for k in range(K) for j in np.argsort(before[k], kind="stable")[:KEEP])
    assert len(kept) == 1 and kept[0].tolist() == want
    survivors = np.zeros(K * M, dtype=bool)
    survivors[want] = True
    # a survivor's final energy is the unpruned run's (the other grasps never touched it) ...
    np.testing.assert_allclose(pruned.all_energy.reshape(-1)[survivors], full.all_energy.reshape(-1)[survivors],
                               rtol=1e-5, atol=1e-6)
    # ... and a pruned grasp kept the parameters of step PRUNE_AT: its energy is the unpruned run's there
    np.testing.assert_allclose(pruned.all_energy.reshape(-1)[~survivors], main[PRUNE_AT].numpy()[~survivors],
                               rtol=1e-5, atol=1e-6)
    assert not np.allclose(pruned.all_energy.reshape(-1)[~survivors], full.all_energy.reshape(-1)[~survivors])
    assert pruned.energy_history.shape == full.energy_history.shape == (CFG.iterations + CFG.penetration_iterations, K)
    np.testing.assert_array_equal(pruned.energy_history[:PRUNE_AT], full.energy_history[:PRUNE_AT])


def test_pruned_batches_agree_with_each_object_alone_and_repeat_bytes():
    """Pruning is per contact map: three objects in one batch (or cut into batches of 8 grasps) give each
    object what it gets alone; the same inputs give the same numbers twice."""
    model = HandModel.load(HAND, F32)
    tasks = _tasks(model)
    cfg = CFG.with_(prune_at=PRUNE_AT, prune_keep=KEEP)
    alone = [optimize_grasps(model, t.points, t.sdf, t.maps, cfg, seed_keys=t.seed_keys) for t in tasks]
    for limit in (cfg.batch_poses, 12):
        batched = optimize_objects(model, tasks, cfg.with_(batch_poses=limit))
        for t, a, b in zip(tasks, alone, batched):
            _close(b, a, f"{t.seed_keys[1]}, batch_poses={limit}")
    again = optimize_objects(model, tasks, cfg)
    for a, b in zip(optimize_objects(model, tasks, cfg), again):
        assert np.array_equal(a.wrist_pos, b.wrist_pos) and np.array_equal(a.q, b.q)
        assert np.array_equal(a.all_energy, b.all_energy)


def test_prune_settings_are_checked():
    with pytest.raises(InputError, match="optimize.prune_keep"):
        OptimizeConfig(prune_at=100)
    with pytest.raises(InputError, match="optimize.prune_at"):
        OptimizeConfig(prune_keep=8)
    with pytest.raises(InputError, match=r"optimize.prune_at.*\[1, 200\)"):
        OptimizeConfig(prune_at=200, prune_keep=8)
    with pytest.raises(InputError, match=r"optimize.prune_keep.*\[8, 64\]"):
        OptimizeConfig(prune_at=100, prune_keep=4)  # below top_k (8)
    with pytest.raises(InputError, match="optimize.prune_keep"):
        OptimizeConfig(prune_at=100, prune_keep=65)
    assert OptimizeConfig.from_dict({"prune_at": 100, "prune_keep": 32}).prune_keep == 32
