"""Seeds derived from (global seed, stage, hand, object): reruns give the same bytes."""

from __future__ import annotations

import hashlib

import numpy as np
import torch

from .perturb import seed_keys


def derive_seed(global_seed: int, *keys: str | int) -> int:
    """A 63-bit seed that depends on the global seed and every key, in order.

    Under ``CEDEX_PERTURB=seed=S`` (:mod:`cedex.perturb`) the offset is one more key.
    """
    h = hashlib.sha256(str(int(global_seed)).encode())
    for k in keys + seed_keys():
        h.update(b"\x1f")
        h.update(str(k).encode())
    return int.from_bytes(h.digest()[:8], "little") & ((1 << 63) - 1)


def numpy_rng(global_seed: int, *keys: str | int) -> np.random.Generator:
    return np.random.default_rng(derive_seed(global_seed, *keys))


def torch_generator(global_seed: int, *keys: str | int, device: str | torch.device = "cpu") -> torch.Generator:
    g = torch.Generator(device=device)
    g.manual_seed(derive_seed(global_seed, *keys))
    return g
