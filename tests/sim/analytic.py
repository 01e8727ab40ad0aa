"""The analytic path of a free object under the six-direction test's forces."""

from __future__ import annotations

import numpy as np

from cedex.sim.protocol import SimConfig, SimProfile, direction_vector


def free_displacements(cfg: SimConfig, prof: SimProfile) -> list[float]:
    """Displacement (m) from the start after each force phase of a free object (no hand).

    Semi-implicit Euler, n steps of dt at acceleration a: x = a dt^2 n (n + 1) / 2, v = a dt n.
    """
    a, dt, n = prof.force_per_mass, cfg.force_dt, cfg.force_steps * cfg.force_step_count
    pos, vel, out = np.zeros(3), np.zeros(3), []
    for d in cfg.directions:
        u = direction_vector(d)
        pos = pos + vel * n * dt + u * a * dt * dt * n * (n + 1) / 2
        vel = vel + u * a * dt * n
        out.append(float(np.linalg.norm(pos)))
    return out
