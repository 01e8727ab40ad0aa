"""Grasp optimisation: a batch of (contact map x initial pose) grasps, Adam on the energy.

Parameters per grasp: wrist position (3), wrist rotation as rot6d (6), joints q (D).
The batch is K contact maps x M initial poses; the hot loop has no host sync and no
Python loop over grasps. After ``iterations`` steps on the full energy, a short
phase only removes penetration, with the terms of the active physics losses only
(:data:`PENETRATION_TERMS`; none active: no such phase); ``top_k`` grasps per map are kept:
the lowest-energy ones, or (``selection: quality``) those that pass the pre-simulation tests
of :mod:`.quality` first. The contact loss is the aligned one (:mod:`.energies`) or, with
``alignment: agnostic``, GenDexGrasp's (:mod:`.agnostic`).
"""

from __future__ import annotations

import dataclasses
import logging
import math
from dataclasses import dataclass, field

import numpy as np
import torch

from ..align import AlignedMaps
from ..hands.model import HandModel
from ..io.grasps import Grasps
from ..rotations import matrix_to_quat_wxyz, matrix_to_rot6d, rot6d_to_matrix
from ..seeding import torch_generator
from .adam import Adam
from .agnostic import AgnosticTargets, build_agnostic_targets, sdf_normals
from .config import OptimizeConfig
from .energies import (
    ContactTargets,
    build_contact_targets,
    contact_cells,
    erf,
    merge_contact_targets,
    joint_limit,
    object_sdf_at,
    part_point_table,
    penetration_sum,
    shallow_penetration_sum,
    spf,
    srf,
)
from .init import initial_poses
from .quality import (grasp_quality, log_rejections, mapped_parts, passes_selection, pooled_top_k, rejected_per_map,
                      selection_key)

log = logging.getLogger(__name__)

TERMS = ("contact", "spf", "erf", "srf", "joint_limit")

# The penetration phase's terms, by the physics loss they belong to (docs/design.md,
# "Optimisation"): each active loss brings its own, none active means no penetration phase.
PENETRATION_TERMS = {
    "spf": "hand points less than spf_threshold inside the object (SPF's band, its inside half)",
    "erf": "hand points inside the object at any depth, and the object's probe points inside the hand",
    "srf": "w_srf x SRF, the keypoint spheres of different links overlapping",
}


@dataclass
class GraspResult(Grasps):
    """Kept grasps (G = K x top_k, the record of :class:`~cedex.io.grasps.Grasps`) and what produced them."""

    init_wrist_pos: np.ndarray  # (M, 3)
    init_wrist_quat_wxyz: np.ndarray  # (M, 4)
    init_q: np.ndarray  # (M, D)
    energy_history: np.ndarray  # (I, K) mean energy per map, I = iterations (+ penetration_iterations where that phase runs)
    energy_history_min: np.ndarray  # same, lowest per map
    all_energy: np.ndarray  # (K, M) final energy of every grasp
    extra: dict = field(default_factory=dict)


class ContactEnergy:
    """The contact energy of docs/design.md: weighted contact loss plus physics-aware losses.

    ``targets``: the aligned setting's (point, part) pairs (:class:`ContactTargets`) or the
    agnostic setting's per-point targets (:class:`~.agnostic.AgnosticTargets`)."""

    def __init__(self, model: HandModel, sdf, targets: ContactTargets | AgnosticTargets, config: OptimizeConfig):
        self.model, self.sdf, self.targets, self.cfg = model, sdf, targets, config
        self.points = model.surface_subset(config.hand_points)
        self.part_table = part_point_table(model, self.points)
        self.active = set(config.active_physics)

    def terms(self, pos, rot6, q) -> tuple[dict[str, torch.Tensor], torch.Tensor]:
        pose = self.model.forward(pos, rot6d_to_matrix(rot6), q)
        hand = self.model.surface_positions(pose, self.points)  # (B, P, 3)
        d = object_sdf_at(self.sdf, hand)  # (B, P) at the hand surface
        return self.terms_at(pose, d, q, hand=hand), d

    def terms_at(self, pose, d: torch.Tensor, q: torch.Tensor, srf_value: torch.Tensor | None = None,
                 hand: torch.Tensor | None = None) -> dict[str, torch.Tensor]:
        """The terms at a computed pose, ``d`` the object SDF at ``self.points`` (B, P), ``hand`` their
        positions (B, P, 3) where known (computed here when the contact loss needs them)."""
        m = self.model
        if hand is None and self.targets.needs_hand:
            hand = m.surface_positions(pose, self.points)
        return {
            "contact": self.targets.loss(m, pose, hand),
            "spf": spf(d, self.cfg.spf_threshold, self.cfg.spf_eta),
            "erf": erf(d, self.part_table),
            "srf": srf(m, pose) if srf_value is None else srf_value,
            "joint_limit": joint_limit(m, q),
        }

    def rows(self, idx: torch.Tensor, batch: int) -> "ContactEnergy":
        """The energy of rows ``idx`` (B',) (ascending) of its batch of ``batch`` grasps: their SDFs
        and contact targets."""
        from ..objects.sdf_stack import SDFStack

        sub = object.__new__(ContactEnergy)
        sub.__dict__.update(self.__dict__)
        if isinstance(self.sdf, SDFStack):
            sub.sdf = self.sdf.rows(idx)
        sub.targets = self.targets.rows(idx, batch)
        return sub

    def total(self, t: dict[str, torch.Tensor]) -> torch.Tensor:
        w = self.cfg.weights
        e = w.contact * t["contact"] + w.joint_limit * t["joint_limit"]
        if "spf" in self.active:
            e = e + w.spf * t["spf"]
        if "erf" in self.active:
            e = e + w.erf * t["erf"]
        if "srf" in self.active:
            e = e + w.srf * t["srf"]
        return e


def _adam(params, cfg: OptimizeConfig, scale: float = 1.0) -> Adam:
    """Adam on (pos, rot6, q) with their own learning rates, times ``scale``."""
    return Adam(list(params), [cfg.lr_position * scale, cfg.lr_rotation * scale, cfg.lr_joints * scale])


def cosine_factor(cfg: OptimizeConfig, i: int) -> float:
    """The main phase's learning-rate factor at step i: cosine from 1 down to lr_final_fraction."""
    return cfg.lr_final_fraction + (1 - cfg.lr_final_fraction) * 0.5 * (1 + math.cos(math.pi * min(1.0, i / max(1, cfg.iterations))))


@dataclass
class Descent:
    """Final parameters, energy terms and energy curves of one batch descent."""

    pos: torch.Tensor  # (B, 3)
    rot: torch.Tensor  # (B, 3, 3)
    q: torch.Tensor  # (B, D)
    terms: dict[str, torch.Tensor]  # name -> (B,)
    energy: torch.Tensor  # (B,)
    history: torch.Tensor  # (I, K) mean energy per group
    history_min: torch.Tensor  # (I, K)


def penetration_energy(model: HandModel, pose, d: torch.Tensor, probe: torch.Tensor | None, cfg: OptimizeConfig
                       ) -> tuple[torch.Tensor, torch.Tensor | None]:
    """The penetration phase's energy (B,) of the active physics losses' terms (:data:`PENETRATION_TERMS`),
    and SRF (B,) where it is one of them (else None). ``d``: the object SDF at every hand point (B, P);
    ``probe``: the object's probe points, needed where ERF is active."""
    active = set(cfg.active_physics)
    e = d.new_zeros(d.shape[0])
    if "erf" in active:  # every depth: SPF's band is part of it, counted once
        e = e + penetration_sum(d) + torch.relu(-model.hand_sdf_candidates(pose, probe, cfg.penetration_probe_candidates)).sum(-1)
    elif "spf" in active:
        e = e + shallow_penetration_sum(d, cfg.spf_threshold)
    s = None
    if "srf" in active:
        s = srf(model, pose)
        e = e + cfg.weights.srf * s
    return e, s


def descend(model: HandModel, energy, pos0: torch.Tensor, rot0: torch.Tensor, q0: torch.Tensor,
            cfg: OptimizeConfig, object_points, groups: int = 1, desc: str | None = None,
            object_of_pose: torch.Tensor | None = None) -> Descent:
    """Adam on ``energy`` from B initial grasps, then the penetration-only phase (of the active
    physics losses' terms; skipped when none is active).

    ``object_points``: the object's points (N, 3), or a list of O objects' points with
    ``object_of_pose`` (B,) the object of each grasp (a batch over several objects).

    ``energy`` provides ``points`` (the hand surface points it evaluates the object SDF at),
    ``terms(pos, rot6, q) -> (dict of (B,), object SDF at those points (B, P))``,
    ``terms_at(pose, d, q, srf_value=None) -> dict`` (the same at a computed pose) and
    ``total(terms) -> (B,)``. The B grasps form ``groups`` equal groups (contact maps)
    for the energy curves (and, with ``prune_at``, the groups that each keep their ``prune_keep``
    lowest-energy grasps after that many main-phase steps; the rest keep that step's parameters and
    energy). The loop has no host sync and no Python loop over grasps.
    """
    ta = model.tensor_args
    pos = ta.tensor(pos0).clone().requires_grad_(True)
    rot6 = ta.tensor(matrix_to_rot6d(ta.tensor(rot0))).clone().requires_grad_(True)
    q = ta.tensor(q0).clone().requires_grad_(True)
    params = (pos, rot6, q)
    history, history_min = [], []
    pen_iterations = cfg.penetration_iterations if cfg.active_physics else 0
    bar = None
    if desc is not None:
        from tqdm import tqdm

        bar = tqdm(total=cfg.iterations + pen_iterations, desc=desc, unit="it", leave=False)

    def project(q_rows: torch.Tensor):
        with torch.no_grad():
            q_rows.copy_(model.clamp(q_rows))

    def record(e: torch.Tensor):
        ek = e.detach().reshape(groups, -1)
        history.append(ek.mean(1))
        history_min.append(ek.amin(1))
        if bar is not None:
            bar.update(1)

    # main phase: the full energy, cosine-decayed learning rates; at step prune_at each map keeps its
    # prune_keep lowest-energy grasps (the others keep their parameters from there on)
    B = pos.shape[0]
    opt = _adam(params, cfg)
    rows = None  # (B',) ascending: the grasps still optimised after the prune (None: every grasp)
    sub, sub_energy = params, energy
    recorded = None  # (B,) every grasp's energy at its latest step
    for i in range(cfg.iterations):
        if i == cfg.prune_at and cfg.prune_keep < B // groups:
            if not hasattr(energy, "rows"):
                raise ValueError("optimize.prune_at needs an energy that can select rows (energy.rows)")
            rows = prune_rows(recorded, groups, cfg.prune_keep)
            sub, opt, sub_energy = _batch_rows(params, rows, opt, rows, energy)
        opt.set_factor(cosine_factor(cfg, i))
        t, _ = sub_energy.terms(*sub)
        e = sub_energy.total(t)
        opt.zero_grad()
        e.sum().backward()
        opt.step()
        project(sub[2])
        recorded = e.detach() if rows is None else recorded.index_copy(0, rows, e.detach())
        record(recorded)

    # penetration phase, the active losses' terms: hand points in the object, object points in the
    # hand (a farthest-point subset: edges and corners that poke between hand points), self-collision.
    # One pose per step: the full energy of that pose is only recorded (no graph). Pruned grasps take no part.
    probe = None
    if pen_iterations and "erf" in cfg.active_physics:
        probe = penetration_probe(model, object_points, cfg.penetration_probe_points, object_of_pose)
        if rows is not None:
            probe = _probe_rows(probe, rows)
    record_sub = record
    if rows is not None:
        before = recorded

        def record_sub(e_sub: torch.Tensor) -> None:
            record(before.index_copy(0, rows, e_sub))

    scale = cfg.lr_final_fraction if cfg.penetration_lr_scale is None else cfg.penetration_lr_scale
    opt = _adam(list(sub), cfg, scale=scale)
    if cfg.penetration_freeze:
        _frozen_penetration_phase(model, sub_energy, sub, opt, probe, cfg, pen_iterations, record_sub)
    else:
        for _ in range(pen_iterations):
            opt.zero_grad()
            _, e_rec = _penetration_step(model, sub_energy, sub, probe, cfg)
            record_sub(e_rec)
            opt.step()
            project(sub[2])
    if rows is not None:
        _write_rows(params, sub, rows)
    if bar is not None:
        bar.close()

    with torch.no_grad():
        t, _ = energy.terms(pos, rot6, q)
        e = energy.total(t)
    empty = torch.zeros(0, groups)
    return Descent(
        pos.detach(), rot6d_to_matrix(rot6.detach()), q.detach(), {k: v.detach() for k, v in t.items()}, e.detach(),
        torch.stack(history) if history else empty, torch.stack(history_min) if history_min else empty,
    )


def prune_rows(energy: torch.Tensor, groups: int, keep: int) -> torch.Tensor:
    """The rows (G x keep,) ascending of the ``keep`` lowest-energy grasps of each of ``groups`` equal,
    consecutive groups of ``energy`` (B,); ties go to the lower row."""
    ek = energy.reshape(groups, -1)
    best = torch.argsort(ek, dim=1, stable=True)[:, :keep]  # (G, keep)
    offset = torch.arange(groups, device=energy.device)[:, None] * ek.shape[1]
    return (best + offset).reshape(-1).sort().values


def _penetration_step(model: HandModel, energy, params, probe: torch.Tensor | None, cfg: OptimizeConfig
                      ) -> tuple[torch.Tensor, torch.Tensor]:
    """One penetration-phase evaluation of grasps ``params`` (pos, rot6, q): the gradient of
    their penetration energy in the parameters' ``grad``; returns that energy (B,) and the full
    energy (B,) of the same pose, which the energy curves record."""
    pos, rot6, q = params
    pose = model.forward(pos, rot6d_to_matrix(rot6), q)
    d = object_sdf_at(energy.sdf, model.surface_positions(pose))  # every hand point, not the subset
    e_pen, s = penetration_energy(model, pose, d, probe, cfg)
    e_pen.sum().backward()
    with torch.no_grad():
        subset = energy.points.index
        d_sub = d if subset is None else d[:, subset]
        e_rec = energy.total(energy.terms_at(pose, d_sub, q, srf_value=s))
    return e_pen.detach(), e_rec


def _frozen_penetration_phase(model: HandModel, energy, params, opt: Adam, probe: torch.Tensor | None,
                              cfg: OptimizeConfig, iterations: int, record) -> None:
    """``penetration_freeze``: each grasp steps until its penetration energy is at most
    ``penetration_tolerance`` (0: none left), then keeps its parameters (it has stopped for good: its
    energy depends on its own parameters only).

    Every FREEZE_CHECK steps (one host sync) the grasps that have stopped leave the batch: the
    rest go on as a smaller batch, with their rows of the energy (``energy.rows``) and of Adam's
    state, so a step costs what its moving grasps cost. Once none moves, the phase ends and the
    energy curves repeat the last recorded energies. ``params`` (pos, rot6, q) (B, .) are updated
    in place."""
    full = params
    rows = torch.arange(full[0].shape[0], device=full[0].device)  # (B',) the batch's grasps still moving
    sub, sub_energy, sub_probe = full, energy, probe
    recorded = None  # (B,) every grasp's energy at its current parameters
    for it in range(iterations):
        opt.zero_grad()
        e_pen, e_rec = _penetration_step(model, sub_energy, sub, sub_probe, cfg)
        recorded = e_rec.clone() if recorded is None else recorded.index_copy(0, rows, e_rec)
        record(recorded)
        moving = e_pen > cfg.penetration_tolerance  # (B',) a grasp within the tolerance keeps its parameters
        before = [p.detach().clone() for p in sub]
        opt.step()
        with torch.no_grad():
            sub[2].copy_(model.clamp(sub[2]))
            for p, b in zip(sub, before):
                p.copy_(torch.where(moving[:, None], p, b))
        if (it + 1) % FREEZE_CHECK or it + 1 == iterations:
            continue
        keep = torch.nonzero(moving).squeeze(1)  # one host sync
        if keep.numel() == 0:  # every grasp has stopped: the remaining steps would record these energies
            for _ in range(iterations - it - 1):
                record(recorded)
            break
        if keep.numel() == rows.numel() or not hasattr(energy, "rows"):
            continue
        _write_rows(full, sub, rows)
        rows = rows.index_select(0, keep)
        sub, opt, sub_energy = _batch_rows(full, rows, opt, keep, energy)
        sub_probe = _probe_rows(probe, rows)
    _write_rows(full, sub, rows)


def _batch_rows(full, rows: torch.Tensor, opt: Adam, opt_rows: torch.Tensor, energy):
    """The grasps ``rows`` (B',) ascending of the batch ``full`` (pos, rot6, q) as a smaller batch: their
    parameters (new leaf tensors), Adam on them with rows ``opt_rows`` of ``opt``'s state, and their energy."""
    sub = tuple(p.detach().index_select(0, rows).requires_grad_(True) for p in full)
    return sub, opt.rows(opt_rows, list(sub)), energy.rows(rows, full[0].shape[0])


def _probe_rows(probe: torch.Tensor | None, rows: torch.Tensor) -> torch.Tensor | None:
    """The penetration probe of grasps ``rows``: a shared (n, 3) probe as it is, a per-grasp (B, n', 3) one's rows."""
    return probe if probe is None or probe.dim() == 2 else probe.index_select(0, rows)


def _write_rows(full, sub, rows: torch.Tensor) -> None:
    """Copy the batch's rows ``rows`` of parameters ``sub`` into ``full`` (no copy when they are the same tensors)."""
    if sub is full:
        return
    with torch.no_grad():
        for f, p in zip(full, sub):
            f.index_copy_(0, rows, p.detach())


def _object_probe(model: HandModel, object_points: torch.Tensor, n: int) -> torch.Tensor:
    """``n`` well-spread object points (farthest-point subset): (n, 3) on the model's device."""
    from ..hands.geometry import farthest_point_indices

    pts = object_points.detach().cpu().double().numpy()
    idx = farthest_point_indices(pts, min(n, len(pts)))
    return model.tensor_args.tensor(pts[idx])


FREEZE_CHECK = 10  # penetration_freeze: every this many steps one host sync asks whether any grasp still moves
FAR = 100.0  # m: where padded probe points lie, outside every hand (their penetration is 0)


def penetration_probe(model: HandModel, object_points, n: int, object_of_pose: torch.Tensor | None = None) -> torch.Tensor:
    """The penetration phase's object points: (n, 3) for one object, else (B, n', 3), each
    grasp its object's probe. Objects with fewer than n points are padded with points FAR
    away, which no hand reaches, so each grasp's penetration sum is its object's own."""
    if isinstance(object_points, torch.Tensor):
        return _object_probe(model, object_points, n)
    probes = [_object_probe(model, p, n) for p in object_points]
    if len(probes) == 1:
        return probes[0]
    size = max(len(p) for p in probes)
    pad = [torch.cat([p, p.new_full((size - len(p), 3), FAR)]) for p in probes]
    return torch.stack(pad).index_select(0, object_of_pose.to(pad[0].device))  # (B, n', 3)


@dataclass
class ObjectTask:
    """One object of a batch: points (N, 3) in the object frame (centred at the origin), its
    SDF (an :class:`~cedex.objects.sdf.SDFGrid`, or any SDF with ``query`` when it is optimised
    alone), K aligned contact maps and the keys that make its draw of initial poses its own."""

    points: torch.Tensor
    sdf: object
    maps: list[AlignedMaps]
    seed_keys: tuple = ()
    normals: torch.Tensor | None = None  # (N, 3) outward; the agnostic loss's (None: from the SDF's gradient)


def optimize_grasps(
    model: HandModel,
    object_points: torch.Tensor,
    object_sdf,
    maps: list[AlignedMaps],
    config: OptimizeConfig,
    seed_keys: tuple = (),
    progress: bool = False,
    object_normals: torch.Tensor | None = None,
) -> GraspResult:
    """Optimise K x M grasps of ``model`` on one object.

    object_points: (N, 3) in the object frame (the object centred at the origin);
    object_sdf: an SDF grid with ``query(points (..., 3)) -> (...)``; maps: K aligned
    contact maps. ``seed_keys`` (e.g. hand and object names) make the draw of
    initial poses specific to the job. ``object_normals`` (N, 3): outward, for
    ``alignment: agnostic`` (None: the SDF's gradient at the points).
    """
    task = ObjectTask(object_points, object_sdf, maps, seed_keys, object_normals)
    return optimize_objects(model, [task], config, progress)[0]


@dataclass(frozen=True)
class _Unit:
    """One contact map of one object: M grasps, the batches' building block."""

    task: int
    map: int


def plan_batches(tasks: list[ObjectTask], n_init: int, batch_poses: int) -> list[list[_Unit]]:
    """The contact maps of all objects, in order, cut into batches of at most ``batch_poses``
    grasps (at least one map each). A batch mixes objects only when their SDFs are grids of
    one shape (one :class:`~cedex.objects.sdf_stack.SDFStack`)."""
    from ..objects.sdf import SDFGrid

    batches, size, key = [], 0, None
    for i, t in enumerate(tasks):
        k = t.sdf.shape if isinstance(t.sdf, SDFGrid) else ("own", i)
        for m in range(len(t.maps)):
            if not batches or k != key or size + n_init > batch_poses:
                batches.append([])
                size, key = 0, k
            batches[-1].append(_Unit(i, m))
            size += n_init
    return batches


def optimize_objects(model: HandModel, tasks: list[ObjectTask], config: OptimizeConfig,
                     progress: bool = False) -> list[GraspResult]:
    """Optimise K x M grasps of ``model`` on each object, the maps of several objects in one
    batch (``config.batch_poses``): one result per object, as if it were optimised alone
    (within float rounding; the grasps do not interact), selection per object."""
    cfg = config
    M = cfg.n_init
    inits = [initial_poses(model, t.points, M, torch_generator(cfg.seed, "optimize", *t.seed_keys)) for t in tasks]
    parts: list[list[Descent]] = [[] for _ in tasks]
    batches = plan_batches(tasks, M, cfg.batch_poses)
    for b, units in enumerate(batches):
        desc = None
        if progress:
            names = sorted({"/".join(map(str, tasks[u.task].seed_keys)) for u in units})
            desc = f"optimize {', '.join(names)}" + (f" [{b + 1}/{len(batches)}]" if len(batches) > 1 else "")
        run = _descend_units(model, tasks, inits, units, cfg, desc)
        for j, u in enumerate(units):
            parts[u.task].append(_rows(run, j, M))
    return [_select(model, t, init, _cat(p), cfg) for t, init, p in zip(tasks, inits, parts)]


def _descend_units(model: HandModel, tasks: list[ObjectTask], inits, units: list[_Unit], cfg: OptimizeConfig,
                   desc: str | None) -> Descent:
    """One descent over the maps ``units`` (grasps unit-major, M per unit, one energy group each)."""
    from ..objects.sdf_stack import pose_sdf

    M = cfg.n_init
    order = sorted({u.task for u in units})
    slot = {t: i for i, t in enumerate(order)}  # the batch's own object index
    init_of = torch.arange(M)
    pos0 = torch.cat([inits[u.task][0][init_of] for u in units])
    rot0 = torch.cat([inits[u.task][1][init_of] for u in units])
    q0 = torch.cat([inits[u.task][2][init_of] for u in units])
    object_of = torch.tensor([slot[u.task] for u in units]).repeat_interleave(M)  # (B,)
    sdf = pose_sdf([tasks[t].sdf for t in order], object_of)
    if cfg.alignment == "agnostic":
        objects = [(tasks[t].points, _normals(model, tasks[t])) for t in order]
        targets = build_agnostic_targets(model.tensor_args, objects, [tasks[u.task].maps[u.map].contact for u in units],
                                         [slot[u.task] for u in units], M)
    else:
        targets = _aligned_targets(model, tasks, units, order, cfg)
    energy = ContactEnergy(model, sdf, targets, cfg)
    points = tasks[order[0]].points if len(order) == 1 else [tasks[t].points for t in order]
    return descend(model, energy, pos0, rot0, q0, cfg, points, groups=len(units), desc=desc,
                   object_of_pose=object_of.to(model.tensor_args.device))


def _aligned_targets(model: HandModel, tasks: list[ObjectTask], units: list[_Unit], order: list[int],
                     cfg: OptimizeConfig) -> ContactTargets:
    """The aligned contact loss's pairs of a batch: each object's maps, merged in the batch's order."""
    M = cfg.n_init
    targets, offset = [], 0
    for t in order:
        maps = [tasks[t].maps[u.map] for u in units if u.task == t]
        map_of = torch.arange(len(maps)).repeat_interleave(M)
        points = tasks[t].points.detach().cpu()
        targets.append((offset, build_contact_targets(model, points, [_cpu(m) for m in maps], map_of,
                                                      cfg.contact_threshold, contact_cells(points, cfg.contact_points))))
        offset += len(map_of)
    return merge_contact_targets(targets)


def _normals(model: HandModel, task: ObjectTask) -> torch.Tensor:
    """The object's outward normals (N, 3): given, else the SDF's gradient at its points."""
    if task.normals is not None:
        return task.normals
    return sdf_normals(task.sdf, model.tensor_args.tensor(task.points))


def _rows(run: Descent, unit: int, M: int) -> Descent:
    """The grasps and energy curve of one unit (its M rows, its history column) of a descent."""
    r = slice(unit * M, (unit + 1) * M)
    c = slice(unit, unit + 1)
    return Descent(run.pos[r], run.rot[r], run.q[r], {k: v[r] for k, v in run.terms.items()}, run.energy[r],
                   run.history[:, c], run.history_min[:, c])


def _cat(parts: list[Descent]) -> Descent:
    """Descents of consecutive maps of one object joined: grasps map-major, one column per map."""
    return Descent(torch.cat([p.pos for p in parts]), torch.cat([p.rot for p in parts]),
                   torch.cat([p.q for p in parts]), {k: torch.cat([p.terms[k] for p in parts]) for k in parts[0].terms},
                   torch.cat([p.energy for p in parts]), torch.cat([p.history for p in parts], 1),
                   torch.cat([p.history_min for p in parts], 1))


def _select(model: HandModel, task: ObjectTask, init, run: Descent, cfg: OptimizeConfig) -> GraspResult:
    """The ``top_k`` grasps of each of the object's K maps (by energy, or quality first)."""
    pos0, rot0, q0 = init
    K, M = len(task.maps), cfg.n_init
    map_of = torch.arange(K).repeat_interleave(M)  # (B,)
    init_of = torch.arange(M).repeat(K)
    ek = run.energy.reshape(K, M)
    key, extra = run.energy, {}
    if cfg.selection == "quality":
        pose = model.forward(run.pos, run.rot, run.q)
        targets = build_contact_targets(model, task.points.detach().cpu(), [_cpu(m) for m in task.maps], map_of,
                                        cfg.contact_threshold)
        quality = grasp_quality(model, task.sdf, pose, cfg.selection_contact_distance, cfg.selection_friction,
                                mapped=mapped_parts(targets, K * M, len(model.part_names)))
        ranked = quality if cfg.selection_mapped_parts else dataclasses.replace(quality, untouched_parts=None)
        key = selection_key(run.energy, ranked, cfg.selection_max_penetration, cfg.selection_penetration_step)
        extra = {"quality": quality}
    if "quality" in extra and cfg.selection_pool == "object":
        passing = passes_selection(ranked, cfg.selection_max_penetration).reshape(K, M)
        sel = pooled_top_k(key.reshape(K, M), passing, cfg.top_k).reshape(-1)  # (K x T,)
    else:
        top = torch.topk(key.reshape(K, M), k=cfg.top_k, dim=1, largest=False, sorted=True).indices  # (K, T)
        sel = (torch.arange(K, device=top.device)[:, None] * M + top).reshape(-1)
    if "quality" in extra:
        log_rejections(extra["quality"], sel, K, "/".join(map(str, task.seed_keys)), cfg.selection_mapped_parts)
    return GraspResult(
        wrist_pos=_np(run.pos[sel]),
        wrist_quat_wxyz=_np(matrix_to_quat_wxyz(run.rot[sel])),
        q=_np(run.q[sel]),
        energy=_np(run.energy[sel]),
        energy_terms={k: _np(v[sel]) for k, v in run.terms.items()},
        contact_index=map_of[sel.cpu()].numpy().astype(np.int64),
        init_index=init_of[sel.cpu()].numpy().astype(np.int64),
        init_wrist_pos=pos0.numpy(),
        init_wrist_quat_wxyz=matrix_to_quat_wxyz(rot0).numpy(),
        init_q=q0.numpy(),
        energy_history=_np(run.history),
        energy_history_min=_np(run.history_min),
        all_energy=_np(ek),
        extra={k: _kept(v, sel, K) for k, v in extra.items()},
    )


def _kept(quality, sel: torch.Tensor, K: int) -> dict[str, np.ndarray]:
    """The quality tests of the kept grasps (G,), and per map (K,) the candidates the
    mapped-part rule rejected, as numpy arrays."""
    return {"penetration_m": _np(quality.penetration[sel]), "links_in_contact": _np(quality.links_in_contact[sel]),
            "closure_margin": _np(quality.closure_margin[sel]), "force_closure": _np(quality.force_closure[sel]),
            "untouched_parts": _np(quality.untouched_parts[sel]).astype(np.int64),
            "rejected_per_map": _np(rejected_per_map(quality, K)).astype(np.int64)}


def _np(t: torch.Tensor) -> np.ndarray:
    return t.detach().cpu().numpy()


def _cpu(m: AlignedMaps) -> AlignedMaps:
    return AlignedMaps(m.contact.detach().cpu(), m.part.detach().cpu(), m.per_part.detach().cpu(), m.part_names)
