"""``results/audit/{hand}/{object}.rrd``: a rerun recording of one (hand, object) job.

Entities (object frame = rerun's world, metres, +z up; see the recording's README):

- ``/world/object/mesh`` (static ``Mesh3D``), ``/world/object/points`` (the N surface
  points), ``/world/object/com`` (centre of mass);
- ``/world/hand/{link}`` one ``Transform3D`` per grasp step on the ``grasp`` timeline,
  with the link's meshes under ``/world/hand/{link}/geom_{i}`` (static, coloured by
  robot part);
- ``/world/grasp/outcome``: a box around the object, green for a successful grasp,
  red for a failed one, labelled with the outcome;
- ``/world/physics/displacement``: per force phase an arrow from the centre of mass
  along the push direction whose length is the measured displacement (green under
  the threshold, red over it, grey when the phase was not simulated);
  ``/world/physics/trajectory``: the object's path when the filtered file records
  ``trajectory/object_pos (G,T,3)`` (the physics test of this version does not: it
  records the displacement per phase, which is what the arrows, the bar chart
  ``/physics/displacement_mm`` and the scalars ``/grasp/metrics/displacement_mm/*`` show);
- ``/maps/human_contact``, ``/maps/human_part``, ``/maps/robot_contact``,
  ``/maps/robot_part``: the contact map the current grasp was optimised for, as
  coloured points (part maps by class id, names in an annotation context);
- ``/optimization/energy_mean/map_{k}`` and ``/optimization/energy_min/map_{k}``:
  scalars over the ``iteration`` timeline; ``/optimization/current_map``: a bar chart
  of the current grasp's map's mean energy per iteration (visible on any timeline);
- ``/grasp/metrics/*``: scalars over the ``grasp`` timeline (success, strict success,
  MuJoCo's success where the filtered file has it, energy, penetration, largest displacement, displacement per phase as
  ``displacement_mm/{x_pos,x_neg,...}``); ``/grasp/summary`` a markdown document
  per grasp (with MuJoCo's verdicts, reasons and displacements beside pybullet's); ``/log`` a text log line per grasp; ``/README`` what is where.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io.atomic import atomic_path
from ..io.filtered import engine_flags
from .blueprint import GRASP_TIMELINE, ITERATION_TIMELINE, audit_blueprint
from .colors import (FAILURE_COLOR, OBJECT_COLOR, SKIPPED_COLOR, SUCCESS_COLOR, annotation_context, contact_colors,
                     part_class_ids, part_palette)
from .hand_meshes import link_meshes, link_poses

log = logging.getLogger(__name__)

APPLICATION_ID = "cedex_audit"
AXES = {"x": 0, "y": 1, "z": 2}


@dataclass(frozen=True)
class AuditResult:
    path: Path
    hand: str
    object_id: str
    grasps: int
    trajectory: bool


def _direction(name: str) -> np.ndarray:
    v = np.zeros(3)
    sign = -1.0 if name.startswith("-") else 1.0
    v[AXES[name.strip("+-")[-1]]] = sign
    return v


def phase_name(direction: str) -> str:
    """An entity-path-friendly name of a force phase: ``+x`` -> ``x_pos``, ``-z`` -> ``z_neg``."""
    axis = direction.strip("+-")
    return f"{axis}_neg" if direction.startswith("-") else f"{axis}_pos"


def _fmt(x, scale=1.0, digits=3) -> str:
    x = float(x)
    return "n/a" if not math.isfinite(x) else f"{x * scale:.{digits}f}"


def _summary(i: int, f, hand: str, object_id: str, directions, threshold: float, strict_disp) -> str:
    ok = bool(f.success[i])
    lines = [
        f"## grasp {i} of {f.count}: {'SUCCESS' if ok else 'FAILED'}" + ("" if ok else f" ({f.failure_reason[i]})"),
        "",
        f"hand `{hand}`, object `{object_id}`, contact map {int(f.grasps.contact_index[i])}, initial pose {int(f.grasps.init_index[i])}",
        "",
        "| quantity | value |",
        "| --- | --- |",
        f"| success | {ok} |",
        f"| success (strict profile) | {bool(f.success_strict[i])} |",
        *_mujoco_rows(i, f, directions),
        f"| energy | {_fmt(f.grasps.energy[i], digits=5)} |",
        *[f"| energy term `{k}` | {_fmt(v[i], digits=5)} |" for k, v in f.grasps.energy_terms.items()],
        f"| initial penetration (mm) | {_fmt(f.penetration_m[i], 1000, 2)} |",
        f"| displacement threshold (mm) | {_fmt(threshold, 1000, 1)} |",
        *[f"| displacement {d} (mm) | {_fmt(f.displacement_m[i, k], 1000, 2)}"
          + (f" (strict {_fmt(strict_disp[i, k], 1000, 2)})" if strict_disp is not None else "") + " |"
          for k, d in enumerate(directions)],
        f"| wrist position (m) | {', '.join(_fmt(x, digits=4) for x in f.grasps.wrist_pos[i])} |",
        f"| wrist quaternion (w, x, y, z) | {', '.join(_fmt(x, digits=4) for x in f.grasps.wrist_quat_wxyz[i])} |",
        "",
        "| joint | q | q after closing |",
        "| --- | --- | --- |",
        *[f"| `{n}` | {_fmt(f.grasps.q[i, j], digits=4)} | {_fmt(f.q_after_close[i, j], digits=4)} |"
          for j, n in enumerate(f.grasps.joint_names)],
    ]
    return "\n".join(lines)


def _mujoco_rows(i: int, f, directions) -> list[str]:
    """The second opinion, where the filtered file has MuJoCo's results: its verdicts, reasons and
    displacements beside pybullet's, so that a disagreement can be read off one grasp's summary."""
    x = f.extras
    flags = engine_flags(f.success, f.success_strict, x)
    if flags is None:
        return []
    pb, mj, mj_s = (bool(flags[k][i]) for k in ("pybullet", "mujoco", "mujoco_strict"))
    agree = "the engines agree" if pb == mj else f"the engines disagree: held in {'pybullet' if pb else 'MuJoCo'} only"
    rows = [f"| success in MuJoCo | {mj} ({agree}) |",
            f"| success in MuJoCo (strict profile) | {mj_s} |",
            f"| MuJoCo failure reason (reference / strict) | {x['mujoco/failure_reason'][i]} / "
            f"{x['mujoco/strict_failure_reason'][i]} |"]
    if "mujoco/close_displacement_m" in x:
        rows.append(f"| MuJoCo object motion while closing (mm) | {_fmt(x['mujoco/close_displacement_m'][i], 1000, 2)} |")
    if "mujoco/displacement_m" in x:
        rows += [f"| MuJoCo displacement {d} (mm) | {_fmt(x['mujoco/displacement_m'][i, k], 1000, 2)} |"
                 for k, d in enumerate(directions)]
    return rows


def _readme(hand: str, object_id: str, files: dict, has_trajectory: bool, G: int) -> str:
    src = "\n".join(f"- {k}: `{v}`" for k, v in files.items())
    physics = ("`/world/physics/trajectory` draws the object's path during the test (from `trajectory/object_pos`)."
               if has_trajectory else
               "The filtered file records no object trajectory (the physics test of this version records the "
               "displacement per force phase): `/world/physics/displacement` shows one arrow per phase instead, "
               "its length the measured displacement, and `/physics/displacement_mm` the same as a bar chart.")
    return f"""# Audit: `{hand}` on `{object_id}`

{G} grasps, one step each on the **`grasp`** timeline (scrub it in the time panel).

- **3-D view** (object frame: the object centred at the origin, metres): the object mesh and its surface points,
  the hand posed at the current grasp (links coloured by robot part), a box around the object that is
  **green when the grasp passed the physics test and red when it failed**, and the displacement arrows.
  {physics}
- **Maps** (right): the human contact and part maps the current grasp was optimised for and the robot maps
  aligned from them (topological merging); hover a point for its part's name.
- **Plots**: the mean energy of the current grasp's contact map per optimisation iteration (bar chart); all maps'
  curves are scalars on the **`iteration`** timeline (switch the time panel to it); the grasp metrics over the
  grasp index; the displacement per force phase of the current grasp.
- **Texts**: the current grasp's numbers, a log line per grasp, and this README.

Sources:
{src}
"""


def _load(hand: str, object_id: str, results: Path):
    from ..hands.model import HandModel
    from ..io.contacts import read_contacts
    from ..io.filtered import read_filtered
    from ..io.grasps import read_grasps
    from ..objects.record import ObjectRecord
    from ..dataset.sources import ResultsTree

    model = HandModel.load(hand)
    tree = ResultsTree(results)
    files = {"object": tree.object_file(object_id), "contacts": tree.contact_file(object_id),
             "filtered": tree.filtered_file(model.name, object_id), "grasps": tree.grasps_file(model.name, object_id)}
    for k in ("object", "contacts", "filtered"):
        if not files[k].is_file():
            raise InputError(files[k], None, f"an existing {k} file", "no such file")
    record = ObjectRecord.load(files["object"])
    maps = read_contacts(files["contacts"], n_points=record.points.shape[0])
    f = read_filtered(files["filtered"])
    groups = {n: f.group(n) for n in ("aligned", "history", "init", "strict", "trajectory")}
    groups = {n: g for n, g in groups.items() if g}
    if ("aligned" not in groups or "history" not in groups) and files["grasps"].is_file():
        g = read_grasps(files["grasps"]).groups
        for k in ("aligned", "history"):
            groups.setdefault(k, g.get(k, {}))
    return model, record, maps, f, groups, {k: str(v) for k, v in files.items() if v.is_file()}


def record_audit(hand: str, object_id: str, results: str | Path = "results", out: str | Path | None = None,
                 *, max_grasps: int | None = None, progress: bool = True) -> AuditResult:
    """Write the audit recording of ``hand`` (a built-in name or a spec path) on ``object_id``."""
    import rerun as rr

    results = Path(results)
    model, record, maps, f, groups, files = _load(hand, object_id, results)
    name = model.name
    out = Path(out) if out else results / "audit" / name / f"{object_id}.rrd"
    G = f.count if max_grasps is None else min(f.count, max_grasps)
    directions = f.directions
    threshold = float(f.attrs.get("displacement_threshold", 0.02))
    trajectory = groups.get("trajectory", {})
    has_traj = isinstance(trajectory.get("object_pos"), np.ndarray) and trajectory["object_pos"].shape[:1] == (f.count,)
    strict_disp = groups.get("strict", {}).get("displacement_m")
    strict_disp = strict_disp if isinstance(strict_disp, np.ndarray) and strict_disp.shape == f.displacement_m.shape else None
    aligned = groups.get("aligned", {})
    history = groups.get("history", {})

    rec = rr.RecordingStream(APPLICATION_ID, recording_id=f"{name}/{object_id}", send_properties=False)
    rr.set_log_time_enabled(False, recording=rec)
    rr.set_log_tick_enabled(False, recording=rec)
    with atomic_path(out, suffix=".rrd") as tmp:
        rec.save(tmp, default_blueprint=audit_blueprint(name, object_id))
        rr.send_recording_name(f"{name} x {object_id}", recording=rec)
        _log_static(rec, model, record, maps, aligned, name, object_id, files, has_traj, G)
        _log_history(rec, history)
        _log_grasps(rec, model, record, maps, f, aligned, history, G, directions, threshold, strict_disp,
                    trajectory if has_traj else None, name, object_id, progress)
        rec.flush()
        rec.disconnect()
    log.info("wrote %s (%d grasps, %.1f kB)", out, G, out.stat().st_size / 1024)
    return AuditResult(out, name, object_id, G, has_traj)


def _log_static(rec, model, record, maps, aligned, hand, object_id, files, has_traj, G) -> None:
    import rerun as rr

    rec.log("/", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    rec.log("README", rr.TextDocument(_readme(hand, object_id, files, has_traj, G), media_type="text/markdown"),
            static=True)
    mesh = record.surface_mesh()
    rec.log("world/object/mesh", rr.Mesh3D(vertex_positions=np.asarray(mesh.vertices, np.float32),
                                           triangle_indices=np.asarray(mesh.faces, np.uint32),
                                           vertex_normals=np.asarray(mesh.vertex_normals, np.float32),
                                           albedo_factor=OBJECT_COLOR), static=True)
    rec.log("world/object/points", rr.Points3D(record.points, radii=0.0008, colors=(90, 90, 110, 255)), static=True)
    rec.log("world/object/com", rr.Points3D([record.com], radii=0.002, colors=(0, 0, 0, 255), labels=["COM"]),
            static=True)
    pal = part_palette(max(1, len(model.part_names)))
    for m in link_meshes(model):
        path = f"world/hand/{rr.escape_entity_path_part(m.link)}/geom_{m.index}"
        color = tuple(int(c) for c in pal[m.part]) if m.part >= 0 else (120, 120, 120, 255)
        rec.log(path, rr.Transform3D(translation=m.origin[:3, 3], mat3x3=m.origin[:3, :3]),
                rr.Mesh3D(vertex_positions=m.vertices, triangle_indices=m.faces, vertex_normals=m.normals,
                          albedo_factor=color), static=True)
    human_names = list(maps.part_names)
    robot_names = list(aligned.get("@part_names", model.part_names))
    rec.log("maps/human_part", rr.AnnotationContext(annotation_context(human_names)), static=True)
    rec.log("maps/robot_part", rr.AnnotationContext(annotation_context(robot_names)), static=True)


def _log_history(rec, history: dict) -> None:
    import rerun as rr

    for key in ("energy_mean", "energy_min"):
        h = history.get(key)
        if not isinstance(h, np.ndarray) or h.ndim != 2:
            continue
        iters = np.arange(h.shape[0])
        for k in range(h.shape[1]):
            path = f"optimization/{key}/map_{k}"
            rec.log(path, rr.SeriesLines(names=f"map {k} {key.split('_')[1]}"), static=True)
            rec.send_columns(path, indexes=[rr.TimeColumn(ITERATION_TIMELINE, sequence=iters)],
                             columns=rr.Scalars.columns(scalars=h[:, k].astype(np.float64)))


def _log_grasps(rec, model, record, maps, f, aligned, history, G, directions, threshold, strict_disp, trajectory,
                hand, object_id, progress) -> None:
    import rerun as rr

    steps = np.arange(G)
    idx = [rr.TimeColumn(GRASP_TIMELINE, sequence=steps)]
    # the hand: one transform per link and grasp, sent as columns
    poses = link_poses(model, f.grasps.wrist_pos[:G], f.grasps.wrist_quat_wxyz[:G], f.grasps.q[:G])  # (G, L, 4, 4)
    shaped = sorted({m.link_index for m in link_meshes(model)})
    for li in shaped:
        path = f"world/hand/{rr.escape_entity_path_part(model.link_names[li])}"
        rec.send_columns(path, indexes=idx, columns=rr.Transform3D.columns(
            translation=poses[:, li, :3, 3], mat3x3=poses[:, li, :3, :3]))
    # metrics over the grasp index
    flags = engine_flags(f.success, f.success_strict, f.extras)  # both engines' flags, or None without MuJoCo's
    metrics = {
        "success": f.success[:G].astype(np.float64),
        "success_strict": f.success_strict[:G].astype(np.float64),
        **({"success_mujoco": flags["mujoco"][:G].astype(np.float64)} if flags is not None else {}),
        "energy": f.grasps.energy[:G].astype(np.float64),
        "penetration_mm": 1000.0 * f.penetration_m[:G].astype(np.float64),
    }
    disp = f.displacement_m[:G].astype(np.float64)
    with np.errstate(all="ignore"):
        simulated = np.isfinite(disp).any(axis=1)
        metrics["max_displacement_mm"] = np.where(simulated, 1000.0 * np.nanmax(np.where(np.isfinite(disp), disp, -np.inf), axis=1), np.nan)
    for k, d in enumerate(directions):
        metrics[f"displacement_mm/{phase_name(d)}"] = 1000.0 * disp[:, k]
    if "close_displacement_m" in f.extras:
        metrics["close_displacement_mm"] = 1000.0 * np.asarray(f.extras["close_displacement_m"][:G], np.float64)
    for k, v in metrics.items():
        ok = np.isfinite(v)
        if not ok.any():
            continue
        path = f"grasp/metrics/{k}"
        rec.log(path, rr.SeriesPoints(names=k, marker_sizes=3.0), static=True)
        rec.send_columns(path, indexes=[rr.TimeColumn(GRASP_TIMELINE, sequence=steps[ok])],
                         columns=rr.Scalars.columns(scalars=v[ok]))
    # per-grasp entities
    half = 0.5 * (record.mesh_vertices.max(0) - record.mesh_vertices.min(0)) + 0.01
    centre = 0.5 * (record.mesh_vertices.max(0) + record.mesh_vertices.min(0))
    com = np.asarray(record.com, np.float64)
    hc_mean = history.get("energy_mean") if isinstance(history.get("energy_mean"), np.ndarray) else None
    a_contact, a_part = aligned.get("contact"), aligned.get("part")
    last_map = None
    it = range(G)
    if progress:
        from tqdm.auto import tqdm

        it = tqdm(it, desc=f"audit {hand} x {object_id}", unit="grasp", leave=False)
    for i in it:
        rec.set_time(GRASP_TIMELINE, sequence=i)
        ok = bool(f.success[i])
        label = "success" if ok else f"failed: {f.failure_reason[i] or 'unknown'}"
        if flags is not None and flags["mujoco"][i] != flags["pybullet"][i]:
            label += f" (MuJoCo: {'held' if flags['mujoco'][i] else f.extras['mujoco/failure_reason'][i]})"
        rec.log("world/grasp/outcome", rr.Boxes3D(centers=[centre], half_sizes=[half], radii=0.0008,
                                                  colors=[SUCCESS_COLOR if ok else FAILURE_COLOR],
                                                  labels=[f"grasp {i}: {label}"]))
        vecs, cols, labels = [], [], []
        for k, d in enumerate(directions):
            x = float(f.displacement_m[i, k])
            if math.isfinite(x):
                vecs.append(_direction(d) * max(x, 1e-4))
                cols.append(SUCCESS_COLOR if x < threshold else FAILURE_COLOR)
                labels.append(f"{d}: {x * 1000:.1f} mm")
            else:
                vecs.append(_direction(d) * 1e-3)
                cols.append(SKIPPED_COLOR)
                labels.append(f"{d}: not simulated")
        rec.log("world/physics/displacement", rr.Arrows3D(vectors=vecs, origins=[com] * len(vecs), colors=cols,
                                                          labels=labels, radii=0.0006))
        rec.log("physics/displacement_mm", rr.BarChart(np.nan_to_num(1000.0 * f.displacement_m[i].astype(np.float64)),
                                                       color=SUCCESS_COLOR if ok else FAILURE_COLOR))
        if trajectory is not None:
            path = np.asarray(trajectory["object_pos"][i], np.float64)
            rec.log("world/physics/trajectory", rr.LineStrips3D([path], radii=0.0006,
                                                                colors=[SUCCESS_COLOR if ok else FAILURE_COLOR],
                                                                labels=[f"grasp {i} object path"]))
        rec.log("grasp/summary", rr.TextDocument(_summary(i, f, hand, object_id, directions, threshold, strict_disp),
                                                 media_type="text/markdown"))
        rec.log("log", rr.TextLog(f"grasp {i}: {label} (map {int(f.grasps.contact_index[i])}, energy {f.grasps.energy[i]:.4g})",
                                  level="INFO" if ok else "WARN"))
        k = int(f.grasps.contact_index[i])
        if k != last_map and 0 <= k < maps.count:
            last_map = k
            pts = record.points
            rec.log("maps/human_contact", rr.Points3D(pts, radii=0.0012, colors=contact_colors(maps.contact[k])))
            rec.log("maps/human_part", rr.Points3D(pts, radii=0.0012,
                                                   class_ids=part_class_ids(maps.part[k], maps.contact[k])))
            if isinstance(a_contact, np.ndarray) and k < a_contact.shape[0]:
                rec.log("maps/robot_contact", rr.Points3D(pts, radii=0.0012, colors=contact_colors(a_contact[k])))
                if isinstance(a_part, np.ndarray):
                    rec.log("maps/robot_part", rr.Points3D(pts, radii=0.0012,
                                                           class_ids=part_class_ids(a_part[k], a_contact[k])))
            if hc_mean is not None and k < hc_mean.shape[1]:
                rec.log("optimization/current_map", rr.BarChart(hc_mean[:, k].astype(np.float64),
                                                                color=(80, 120, 200, 255)))
