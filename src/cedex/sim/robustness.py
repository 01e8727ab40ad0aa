"""A robustness label per grasp: how many small perturbations of it still pass pybullet's reference test.

Perturbation k of grasp i (``perturbations`` of them) moves the wrist ``wrist_shift`` m in a
random direction (drawn from :func:`cedex.seeding.numpy_rng` with the keys (seed,
"robustness", hand, object, i, k), so a grasp's perturbations depend on nothing else) and
changes the object's mass by ``+mass_change`` (even k) or ``-mass_change`` (odd k), inertia
with it; the test's force is a fraction of the mass, so it scales too. The label is the share of
the perturbations under which the six-direction test (:func:`.six_direction.run_six_direction`,
reference profile, the same ``sim`` settings) still holds: (G,) in [0, 1], NaN for grasps that
fail the unperturbed reference test (they are not perturbed, which bounds the physics time).

The settings are the ``sim.robustness`` mapping (:class:`RobustnessConfig`). They live here, not in
:class:`.protocol.SimConfig`: :func:`sim_settings` splits them off the ``sim`` mapping before the
rest becomes a ``SimConfig``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..closed_config import field_names, reject_unknown_keys
from ..errors import InputError
from ..seeding import numpy_rng
from .parallel import simulate_grasps
from .protocol import SimConfig

SECTION = "robustness"
MAX_PERTURBATIONS = 64
MAX_WRIST_SHIFT = 0.005  # m
MAX_MASS_CHANGE = 0.9


@dataclass(frozen=True)
class RobustnessConfig:
    """``sim.robustness``: ``perturbations`` per held grasp (0: no label), ``wrist_shift`` (m),
    ``mass_change`` (fraction of the mass), ``seed`` (the perturbations' global seed)."""

    perturbations: int = 0
    wrist_shift: float = 5e-4
    mass_change: float = 0.2
    seed: int = 0

    def __post_init__(self):
        def bad(name, expected, got):
            raise InputError(None, f"sim.{SECTION}.{name}", expected, got)

        p = self.perturbations
        if not (isinstance(p, int) and not isinstance(p, bool) and 0 <= p <= MAX_PERTURBATIONS):
            bad("perturbations", f"an integer in [0, {MAX_PERTURBATIONS}]", p)
        for name, hi in (("wrist_shift", MAX_WRIST_SHIFT), ("mass_change", MAX_MASS_CHANGE)):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and 0 <= v <= hi):
                bad(name, f"a number in [0, {hi}]", v)
        if not (isinstance(self.seed, int) and not isinstance(self.seed, bool) and self.seed >= 0):
            bad("seed", "a non-negative integer", self.seed)

    @property
    def enabled(self) -> bool:
        return self.perturbations > 0

    @classmethod
    def from_dict(cls, data: Any, file: str | Path | None = None) -> "RobustnessConfig":
        if data is None:
            return cls()
        if not isinstance(data, dict):
            raise InputError(file, f"sim.{SECTION}", "a mapping of settings", type(data).__name__)
        reject_unknown_keys(data, field_names(cls), f"sim.{SECTION}", file)
        try:
            return cls(**data)
        except InputError as e:
            raise InputError(file, e.field, e.expected, e.got) from None

    def to_dict(self) -> dict:
        return asdict(self)


def sim_settings(data: Any, file: str | Path | None = None) -> tuple[SimConfig, RobustnessConfig]:
    """The ``sim`` mapping -> (the test's :class:`SimConfig`, its ``robustness`` settings)."""
    if isinstance(data, dict) and SECTION in data:
        data = dict(data)
        rob = RobustnessConfig.from_dict(data.pop(SECTION), file)
    else:
        rob = RobustnessConfig()
    return SimConfig.from_dict(data, file), rob


def perturbations(cfg: RobustnessConfig, hand: str, object_id: str, grasp: int) -> tuple[np.ndarray, np.ndarray]:
    """Grasp row ``grasp``'s perturbations: wrist shifts (P, 3) in m (object frame), mass factors (P,)."""
    shifts = np.zeros((cfg.perturbations, 3))
    for k in range(cfg.perturbations):
        d = numpy_rng(cfg.seed, SECTION, hand, object_id, int(grasp), k).normal(size=3)
        shifts[k] = cfg.wrist_shift * d / np.linalg.norm(d)
    factors = 1.0 + cfg.mass_change * np.where(np.arange(cfg.perturbations) % 2 == 0, 1.0, -1.0)
    return shifts, factors


def with_mass_factor(record, factor: float):
    """``record`` with mass and inertia times ``factor`` (its density kept, so ``sim.density`` still rescales it)."""
    if factor == 1.0:
        return record
    return replace(record, mass=float(record.mass) * factor, inertia=np.asarray(record.inertia) * factor)


def grasp_robustness(hand, record, wrist_pos: np.ndarray, wrist_quat_wxyz: np.ndarray, q: np.ndarray,
                     held: np.ndarray, config: SimConfig, cfg: RobustnessConfig, workers: int = 1,
                     progress: bool = True) -> np.ndarray:
    """(G,) float32 robustness of every grasp (wrist_pos (G,3), wrist_quat_wxyz (G,4), q (G,D) in the object
    frame; ``held`` (G,) its unperturbed reference result; NaN where not held). ``hand``: a
    :class:`.world.HandAsset`; one pybullet world per mass factor, the same bits with any ``workers``."""
    G = len(wrist_pos)
    out = np.full(G, np.nan, np.float32)
    rows = np.flatnonzero(np.asarray(held, bool))
    if not cfg.enabled or len(rows) == 0:
        return out
    shifts, factors = zip(*(perturbations(cfg, hand.name, record.object_id, i) for i in rows))
    shifts, factors = np.stack(shifts), np.stack(factors)  # (H, P, 3), (H, P)
    wins = np.zeros(shifts.shape[:2])
    for f in np.unique(factors):
        h, k = np.nonzero(factors == f)
        res = simulate_grasps(hand, with_mass_factor(record, float(f)), wrist_pos[rows[h]] + shifts[h, k],
                              wrist_quat_wxyz[rows[h]], q[rows[h]], config, workers=workers, progress=progress,
                              desc=f"robustness (mass x {f:g})", profiles=(config.reference.name,))
        wins[h, k] = res[config.reference.name].success
    out[rows] = wins.mean(axis=1)
    return out
