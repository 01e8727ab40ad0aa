"""The optimiser's own Adam is torch.optim.Adam's update, bit for bit, under the cosine schedule."""

from __future__ import annotations

import torch

from cedex.optimize.adam import Adam
from cedex.optimize.config import OptimizeConfig
from cedex.optimize.optimizer import cosine_factor


def _loss(ps):
    a, b = ps
    return (a.sin() * 3 + a ** 2).sum() + (b - 0.3).abs().pow(1.5).sum() + (a[:, :1] * b).sum()


def test_same_steps_as_torch_adam():
    cfg = OptimizeConfig(iterations=25)
    g = torch.Generator().manual_seed(0)
    for dtype in (torch.float32, torch.float64):
        start = [torch.randn(6, 3, generator=g).to(dtype), torch.randn(6, 2, generator=g).to(dtype)]
        mine = [t.clone().requires_grad_(True) for t in start]
        ref = [t.clone().requires_grad_(True) for t in start]
        lrs = [3e-2, 1e-1]
        opt = Adam(mine, lrs)
        topt = torch.optim.Adam([{"params": [p], "lr": lr} for p, lr in zip(ref, lrs)])
        sched = torch.optim.lr_scheduler.LambdaLR(topt, lambda i: cosine_factor(cfg, i))
        for i in range(cfg.iterations):
            opt.set_factor(cosine_factor(cfg, i))
            for o, ps in ((opt, mine), (topt, ref)):
                o.zero_grad()
                _loss(ps).backward()
                o.step()
            sched.step()
            for p, r in zip(mine, ref):
                assert torch.equal(p, r), (dtype, i)
        assert not torch.equal(mine[0], start[0])  # it moved
