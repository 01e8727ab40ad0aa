"""Optimizer configuration: a frozen dataclass built from a mapping or YAML file."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace
from pathlib import Path


from ..closed_config import closed_dataclass
from ..errors import InputError

MAX_BATCH_POSES = 65536  # the schema's bound too (workflow/schemas/config.schema.yaml)

PHYSICS_LOSS_SETS = {
    "none": (),
    "spf": ("spf",),
    "spf_erf": ("spf", "erf"),
    "all": ("spf", "erf", "srf"),
}


@dataclass(frozen=True)
class EnergyWeights:
    contact: float = 1.0
    spf: float = 0.02
    erf: float = 2.0
    srf: float = 2.0
    joint_limit: float = 1.0


@dataclass(frozen=True)
class OptimizeConfig:
    """How grasps are optimised for one hand x object.

    ``n_init`` initial wrist poses per contact map (spread on a sphere around the
    object), ``iterations`` Adam steps on the full energy, then
    ``penetration_iterations`` steps that only remove penetration, with the terms of the
    ``physics_losses`` named (none: no such steps; ``penetration_freeze``: each grasp only until it
    has none left); the ``top_k``
    lowest-energy grasps of each contact map are kept. ``batch_poses``: the most grasps
    optimised together; the contact maps of several objects share a batch (whole maps, at
    least one per batch), so a shard's objects take one descent instead of one each. 64: on
    one CPU core larger batches were not cheaper per grasp (measured on a loaded machine: the
    tensors leave the cache); a GPU wants thousands.
    """

    n_init: int = 64
    batch_poses: int = 64
    iterations: int = 200
    penetration_iterations: int = 30
    # a grasp stops moving once its penetration energy is 0 (at most penetration_tolerance): Adam's steps
    # do not scale with the depth, so a grasp already free of penetration would keep stepping away from the object
    penetration_freeze: bool = False
    # penetration_freeze: a grasp stops once its penetration energy is at most this (0: none left). The
    # phase's last grasps creep out of the surface by tiny amounts (README, "Where the time goes")
    penetration_tolerance: float = 0.0
    # successive halving: after prune_at main-phase steps each contact map keeps optimising only its
    # prune_keep lowest-energy grasps (the others keep their parameters and still face the selection);
    # None: every grasp runs every step
    prune_at: int | None = None
    prune_keep: int | None = None
    penetration_probe_points: int = 512
    penetration_probe_candidates: int = 96  # probe points per grasp tested against the hand (broad phase)
    penetration_lr_scale: float | None = None  # the penetration phase's learning rates / the main ones (None: lr_final_fraction)
    hand_points: int | None = 1024  # hand surface points of the physics losses (None: all)
    top_k: int = 8
    selection: str = "quality"  # quality | energy: how the top_k grasps per map are chosen
    selection_max_penetration: float = 0.01  # m, the physics test's max_penetration
    selection_contact_distance: float = 0.003  # m
    selection_friction: float = 1.0
    selection_penetration_step: float | None = 0.002  # m of penetration that count as one link fewer in contact
    # rank grasps that leave a mapped part away from the object after those that do not (issue 13's rule);
    # off: on the train-split selection study (docs/paper_results.md) it lowered the kept grasps' success
    # from 76.7 % to 71.5 % (Barrett, Allegro, Shadow); the counts are recorded under quality/ either way
    selection_mapped_parts: bool = False
    # map: each map's top_k from its own candidates; object: a map with fewer passing candidates
    # (quality.passes_selection) than top_k fills its rest from the object's other maps' passing ones
    selection_pool: str = "map"
    lr_position: float = 3e-3
    lr_rotation: float = 1e-2
    lr_joints: float = 3e-2
    lr_final_fraction: float = 0.1
    weights: EnergyWeights = field(default_factory=EnergyWeights)
    spf_threshold: float = 0.01
    spf_eta: float = 1.0
    contact_threshold: float = 0.05
    # the contact loss's pairs on this many well-spread object points (farthest-point sites, each
    # carrying the weights of the points nearest to it; energies.contact_cells); null: every point
    contact_points: int | None = None
    alignment: str = "aligned"  # "aligned" (topological merging) | "agnostic" (GenDexGrasp's contact loss, no alignment)
    physics_losses: str = "all"  # none | spf | spf_erf | all: the losses of both phases (optimizer.PENETRATION_TERMS)
    seed: int = 0
    device: str = "cpu"
    dtype: str = "float32"

    def __post_init__(self):
        if self.alignment not in ("aligned", "agnostic"):
            raise InputError(None, "optimize.alignment", "'aligned' or 'agnostic'", self.alignment)
        if self.physics_losses not in PHYSICS_LOSS_SETS:
            raise InputError(None, "optimize.physics_losses", f"one of {sorted(PHYSICS_LOSS_SETS)}", self.physics_losses)
        if self.selection not in ("quality", "energy"):
            raise InputError(None, "optimize.selection", "'quality' or 'energy'", self.selection)
        if self.selection_pool not in ("map", "object"):
            raise InputError(None, "optimize.selection_pool", "'map' or 'object'", self.selection_pool)
        for name in ("selection_max_penetration", "selection_contact_distance", "selection_friction"):
            if not getattr(self, name) >= 0:
                raise InputError(None, f"optimize.{name}", "a number >= 0", getattr(self, name))
        if self.selection_penetration_step is not None and not self.selection_penetration_step > 0:
            raise InputError(None, "optimize.selection_penetration_step", "a depth > 0 in m, or null",
                             self.selection_penetration_step)
        if not (isinstance(self.batch_poses, int) and 1 <= self.batch_poses <= MAX_BATCH_POSES):
            raise InputError(None, "optimize.batch_poses", f"an integer in [1, {MAX_BATCH_POSES}]", self.batch_poses)
        if self.contact_points is not None and not (isinstance(self.contact_points, int) and self.contact_points >= 1):
            raise InputError(None, "optimize.contact_points", "an integer >= 1, or null (every point)", self.contact_points)
        if not (isinstance(self.penetration_tolerance, (int, float)) and self.penetration_tolerance >= 0):
            raise InputError(None, "optimize.penetration_tolerance", "a number >= 0 (0: a grasp stops with no penetration left)",
                             self.penetration_tolerance)
        if (self.prune_at is None) != (self.prune_keep is None):
            raise InputError(None, "optimize.prune_at" if self.prune_at is None else "optimize.prune_keep",
                             "set together with " + ("prune_keep" if self.prune_at is None else "prune_at"), None)
        if self.prune_at is not None:
            if not (isinstance(self.prune_at, int) and not isinstance(self.prune_at, bool)
                    and 1 <= self.prune_at < self.iterations):
                raise InputError(None, "optimize.prune_at", f"an integer in [1, iterations) = [1, {self.iterations})",
                                 self.prune_at)
            if not (isinstance(self.prune_keep, int) and not isinstance(self.prune_keep, bool)
                    and self.top_k <= self.prune_keep <= self.n_init):
                raise InputError(None, "optimize.prune_keep", f"an integer in [top_k, n_init] = [{self.top_k}, {self.n_init}]",
                                 self.prune_keep)
        if self.top_k > self.n_init:
            raise InputError(None, "optimize.top_k", f"at most n_init ({self.n_init})", self.top_k)

    @property
    def active_physics(self) -> tuple[str, ...]:
        return PHYSICS_LOSS_SETS[self.physics_losses]

    @classmethod
    def from_dict(cls, data: dict | None, file: str | Path | None = None) -> "OptimizeConfig":
        return closed_dataclass(cls, data, "optimize", file, sections={"weights": EnergyWeights})

    @classmethod
    def from_yaml(cls, path: str | Path) -> "OptimizeConfig":
        from ..settings import section_of

        return cls.from_dict(section_of(path, "optimize"), path)

    def to_dict(self) -> dict:
        return asdict(self)

    def with_(self, **kw) -> "OptimizeConfig":
        return replace(self, **kw)
