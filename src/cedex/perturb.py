"""Rounding-perturbation mode: find the results (and tests) that hold only by luck.

Another CPU, BLAS/OpenMP build or thread count rounds floats differently, and a small
chaotic optimisation followed by a physics test then ends somewhere else. Setting

    CEDEX_PERTURB="seed=1,threads=2,jitter=1e-6"

makes the project's own code perturb what such rounding perturbs (every key optional):

- ``seed``: an offset that every derived seed (:func:`cedex.seeding.derive_seed`) takes as
  one more key, so every seeded draw changes;
- ``threads``: the torch CPU thread count wherever a command would set its own;
- ``jitter``: initial grasps (wrist position in metres, wrist rotation and joints in
  radians) are offset by seeded noise of this standard deviation.

Unset (the default), nothing changes. It is a testing tool: the README's "Robustness of
the tests" runs the suite under several settings, and a test that flips is fragile.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from functools import lru_cache

import torch

ENV = "CEDEX_PERTURB"


@dataclass(frozen=True)
class Perturbation:
    seed: int = 0
    threads: int = 0  # 0: leave the command's own thread count
    jitter: float = 0.0

    @property
    def active(self) -> bool:
        return bool(self.seed or self.threads or self.jitter)

    def describe(self) -> str:
        return f"seed={self.seed},threads={self.threads},jitter={self.jitter:g}" if self.active else "off"


def parse(text: str | None) -> Perturbation:
    """``"seed=1,threads=2,jitter=1e-6"`` -> :class:`Perturbation`; a bad item names the variable."""
    from .errors import InputError

    values: dict = {}
    for item in (text or "").replace(";", ",").split(","):
        item = item.strip()
        if not item:
            continue
        key, sep, val = item.partition("=")
        key = key.strip()
        try:
            if not sep or key not in ("seed", "threads", "jitter"):
                raise ValueError
            values[key] = float(val) if key == "jitter" else int(val)
            if values[key] < 0:
                raise ValueError
        except ValueError:
            raise InputError(None, f"environment variable {ENV}",
                             "comma-separated seed=INT, threads=INT, jitter=FLOAT (each >= 0)", item) from None
    return Perturbation(**values)


@lru_cache(maxsize=None)
def _from_env(text: str | None) -> Perturbation:
    return parse(text)


def current() -> Perturbation:
    """The perturbation the environment asks for (read each call: tests may set it)."""
    return _from_env(os.environ.get(ENV))


def seed_keys() -> tuple:
    """Extra keys for :func:`cedex.seeding.derive_seed`: none unless a seed offset is set."""
    p = current()
    return ("perturb", p.seed) if p.seed else ()


def set_threads(n: int | None) -> None:
    """``torch.set_num_threads(n)``, or the perturbation's thread count where one is set."""
    p = current()
    n = p.threads or n
    if n:
        torch.set_num_threads(int(n))


def jitter_pose(pos: torch.Tensor, rot: torch.Tensor, q: torch.Tensor, lower: torch.Tensor, upper: torch.Tensor):
    """Initial grasps offset by the perturbation's jitter (unchanged when it is 0).

    pos: (n, 3) metres, rot: (n, 3, 3), q: (n, D) radians, kept within lower/upper (D,); the
    noise comes from its own generator (seeded by the offset and n), so the caller's random
    draws are untouched.
    """
    p = current()
    if not p.jitter:
        return pos, rot, q
    from .rotations import axis_angle_to_matrix

    g = torch.Generator().manual_seed(1_000_003 * (p.seed + 1) + pos.shape[0])
    n = pos.shape[0]
    dpos = torch.randn(n, 3, generator=g, dtype=torch.float64).to(pos)
    axis = torch.randn(n, 3, generator=g, dtype=torch.float64)
    angle = p.jitter * torch.randn(n, generator=g, dtype=torch.float64)
    drot = axis_angle_to_matrix(axis / axis.norm(dim=-1, keepdim=True), angle).to(rot)
    pos = pos + p.jitter * dpos
    rot = drot @ rot
    q = q + p.jitter * torch.randn(q.shape, generator=g, dtype=torch.float64).to(q)
    return pos, rot, torch.minimum(torch.maximum(q, lower.to(q)), upper.to(q))
