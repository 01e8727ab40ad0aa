"""Adam for the optimiser's few parameter tensors, without ``torch.optim``.

The first ``torch.optim`` optimizer of a process imports ``torch._dynamo`` (about 2.5
core-seconds, once per optimize job: more than a shard's descent costs at the default
iterations). This is the same update as ``torch.optim.Adam``'s single-tensor form (default
betas and eps, no weight decay, no amsgrad), one learning rate per tensor.
"""

from __future__ import annotations

import torch


class Adam:
    """Adam on ``params`` (tensors that require grad), each with its own base learning rate;
    ``set_factor(f)`` scales them all (a schedule: lr = base x f)."""

    def __init__(self, params: list[torch.Tensor], lrs: list[float], betas: tuple[float, float] = (0.9, 0.999),
                 eps: float = 1e-8):
        self.params, self.base, self.lrs = list(params), list(lrs), list(lrs)
        self.beta1, self.beta2 = betas
        self.eps = eps
        self.exp_avg = [torch.zeros_like(p, memory_format=torch.preserve_format) for p in self.params]
        self.exp_avg_sq = [torch.zeros_like(p, memory_format=torch.preserve_format) for p in self.params]
        self.steps = 0

    def rows(self, idx: torch.Tensor, params: list[torch.Tensor]) -> "Adam":
        """This optimiser's state at rows ``idx`` of every tensor, stepping ``params`` (those rows
        of the current parameters, as new tensors): the rows' next steps are the ones they would take here."""
        sub = Adam(params, self.base, (self.beta1, self.beta2), self.eps)
        sub.lrs = list(self.lrs)
        sub.exp_avg = [m.index_select(0, idx) for m in self.exp_avg]
        sub.exp_avg_sq = [v.index_select(0, idx) for v in self.exp_avg_sq]
        sub.steps = self.steps
        return sub

    def set_factor(self, factor: float) -> None:
        self.lrs = [b * factor for b in self.base]

    def zero_grad(self) -> None:
        for p in self.params:
            p.grad = None

    @torch.no_grad()
    def step(self) -> None:
        self.steps += 1
        step = float(self.steps)
        bias1 = 1 - self.beta1 ** step
        bias2_sqrt = (1 - self.beta2 ** step) ** 0.5
        for p, m, v, lr in zip(self.params, self.exp_avg, self.exp_avg_sq, self.lrs):
            g = p.grad
            if g is None:
                continue
            m.lerp_(g, 1 - self.beta1)
            v.mul_(self.beta2).addcmul_(g, g, value=1 - self.beta2)
            p.addcdiv_(m, (v.sqrt() / bias2_sqrt).add_(self.eps), value=-(lr / bias1))
