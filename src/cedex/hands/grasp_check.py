"""Does a new spec make grasps that hold? One small run of the whole method on a sphere and a cube.

The onboarding report's last test: each object ingested as the workflow does, K contact maps
from the shipped CVAE, M poses per map optimised with the default optimiser settings, the top T
per map kept and tested by the physics test (reference and strict profiles). A spec whose palm,
approach or closing directions are wrong shows here as grasps that do not hold, which the
kinematic checks above it in the report cannot see.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from pathlib import Path

log = logging.getLogger(__name__)

CHECK_OBJECTS = ("sphere_m", "cube_m")


@dataclass(frozen=True)
class GraspCheckSettings:
    """Sizes of the check: K maps x M poses -> T kept per map, per object."""

    maps: int = 4
    poses: int = 8
    top_k: int = 2
    iterations: int = 200
    seed: int = 0


@dataclass(frozen=True)
class GraspCheck:
    """One object's outcome: grasps tested, held in the reference and the strict profile."""

    object_id: str
    grasps: int
    held: int
    held_strict: int
    seconds: float

    @property
    def rate(self) -> float:
        return self.held / self.grasps if self.grasps else 0.0


def grasp_check(spec_path: str | Path, workdir: str | Path, objects: tuple[str, ...] = CHECK_OBJECTS,
                settings: GraspCheckSettings = GraspCheckSettings()) -> list[GraspCheck]:
    """Ingest, sample, optimise and filter each object, the files in ``workdir``."""
    import h5py

    from ..contact.sample import sample_to_file
    from ..objects.prepare import prepare_object
    from ..optimize.config import OptimizeConfig
    from ..optimize.run import run_optimize
    from ..sim.protocol import SimConfig
    from ..sim.run import run_filter

    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    spec = str(spec_path)
    opt = OptimizeConfig(n_init=settings.poses, top_k=settings.top_k, iterations=settings.iterations,
                         seed=settings.seed)
    out = []
    for o in objects:
        t0 = time.perf_counter()
        obj = workdir / f"{o}.h5"
        prepare_object(f"builtin:{o}", obj)
        contacts = sample_to_file(obj, workdir / f"{o}.contacts.h5", k=settings.maps, seed=settings.seed)
        grasps = workdir / f"{o}.grasps.h5"
        run_optimize(spec, obj, contacts, grasps, opt, progress=False)
        filtered = workdir / f"{o}.filtered.h5"
        run_filter(spec, grasps, obj, filtered, SimConfig(engines=("pybullet",)), progress=False)  # pybullet's rate
        with h5py.File(filtered, "r") as f:
            ok, strict = f["success"][()], f["success_strict"][()]
        out.append(GraspCheck(o, len(ok), int(ok.sum()), int(strict.sum()), time.perf_counter() - t0))
        log.info("grasp check %s: %d of %d hold (strict %d) in %.0f s", o, out[-1].held, len(ok), out[-1].held_strict,
                 out[-1].seconds)
    return out


def check_section(checks: list[GraspCheck], settings: GraspCheckSettings) -> list[str]:
    """The report's Markdown lines for the check."""
    lines = ["## Grasps on a sphere and a cube", "",
             f"K = {settings.maps} maps from the shipped contact CVAE x M = {settings.poses} poses, "
             f"{settings.iterations} iterations, the top {settings.top_k} per map kept, then the physics test "
             f"(pybullet, six directions; seed {settings.seed}):", "",
             "| object | grasps | hold (reference) | hold (strict) |", "| --- | --- | --- | --- |"]
    for c in checks:  # no wall times here: the report is a result file (same seed, same bytes); they go to the log
        lines.append(f"| {c.object_id} | {c.grasps} | {c.held} ({100 * c.rate:.0f} %) | {c.held_strict} |")
    total = sum(c.grasps for c in checks)
    held = sum(c.held for c in checks)
    lines += ["", f"{held} of {total} grasps hold (for comparison, the built-in Allegro spec with the default "
              "settings: 11 of 16, sphere 3 and cube 8 of 8). Far fewer points at the palm frame, the approach "
              "direction or the closing directions.", ""]
    return lines
