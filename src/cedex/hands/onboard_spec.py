"""Write an :class:`~cedex.hands.onboard.Onboarding` as a commented hand spec a person can edit.

Every value the spec would otherwise inherit is written out (closing directions, the
initial joint range, surface spacing, controller deltas, keypoint spacing), each with
the reason it was chosen, so the file is the whole description of the hand.
"""

from __future__ import annotations

import math
import os
import re
from pathlib import Path

import numpy as np
import yaml

from .geometry import geometry_area
from .onboard import Onboarding, actuated_joints, rigid_bodies

TARGET_SURFACE_POINTS = 2500  # the built-in hands have 2000-3000
INIT_CLOSING_FRACTION = 0.25  # closing joints start within this fraction of their range from neutral
INIT_HELD_FRACTION = 0.1  # held joints start within +- this fraction of their range about neutral
DEFAULTS = {  # what a spec inherits when it leaves a field out (HandSpec.from_dict)
    "min_points_per_link": 8, "mesh_sdf_resolution": 32, "keypoint_spacing": 0.012,
    "controller_open": 0.1, "controller_close": 0.2, "init_distance": 0.02,
}


def _flow(x) -> str:
    """One YAML flow value: numbers, strings and lists of them on one line."""
    return yaml.safe_dump(x, default_flow_style=True, width=10**6, sort_keys=False).strip().removesuffix("...").strip()


def _num(x: float, nd: int = 6) -> float:
    return round(float(x), nd) + 0.0


def surface_spacing(ob: Onboarding, calibrate: float = 1.0) -> float:
    """The spacing (m, a multiple of 0.5 mm, 3-15 mm) for about TARGET_SURFACE_POINTS points:
    from the shapes' area, times ``calibrate`` (sqrt of points kept / points sampled, measured
    on the model: faces hidden inside a link's other shapes are dropped)."""
    area = sum(geometry_area(g) for link in ob.tree.links.values() for g in link.collision)
    s = math.sqrt(area / TARGET_SURFACE_POINTS) * calibrate
    return min(0.015, max(0.003, round(s * 2000) / 2000))


def init_range(lo: float, hi: float, neutral: float, closing: int) -> tuple[float, float]:
    """Initial q range of one joint: from neutral toward closing by INIT_CLOSING_FRACTION of the
    range (toward opening where neutral is the closing limit); held joints about neutral."""
    span = hi - lo
    if closing == 0:
        w = INIT_HELD_FRACTION * span
        return max(lo, neutral - w), min(hi, neutral + w)
    w = INIT_CLOSING_FRACTION * span
    room = (hi - neutral) if closing > 0 else (neutral - lo)
    if room < 0.05 * span:  # neutral is the closing limit: start slightly open
        return (neutral - w, neutral) if closing > 0 else (neutral, neutral + w)
    return (neutral, min(hi, neutral + w)) if closing > 0 else (max(lo, neutral - w), neutral)


def spec_name(path: Path) -> str:
    return re.sub(r"[^a-z0-9_]+", "_", path.stem.lower()).strip("_") or "hand"


def spec_text(ob: Onboarding, out: Path, name: str | None = None, ignore_pairs=(), spacing: float | None = None,
              points: int | None = None) -> str:
    """The spec file's text; ``out`` is where it will be written (the model path is relative to it);
    ``points``: the surface point count ``spacing`` gives (measured)."""
    name = name or spec_name(ob.model)
    tree = ob.tree
    by = {j.name: j for j in tree.joints}
    rel = os.path.relpath(ob.model, out.resolve().parent)
    kind = "urdf" if ob.model.suffix.lower() == ".urdf" else "mjcf"
    spacing = spacing or surface_spacing(ob)
    mesh = sum(g.kind == "mesh" for l in tree.links.values() for g in l.collision)
    prim = sum(g.kind != "mesh" for l in tree.links.values() for g in l.collision)
    actuated = actuated_joints(tree)
    L = []
    add = L.append
    add(f"# {name}: onboarded by `cedex hands onboard {ob.model.name}` from the model alone. Check it, then edit.")
    add("#")
    add(f"# Wrist / palm link: {ob.wrist_link} ({ob.notes['palm']}).")
    add(f"# Thumb: {chain_text(ob, ob.thumb)} -- {ob.notes['thumb']}.")
    add(f"# Finger order (index first): {'; '.join(chain_text(ob, i) for i in ob.order)} -- {ob.notes['order']}.")
    add(f"# Base phalanges kept in the palm (their end or centre lies in the palm's box): {ob.notes['to_palm']}.")
    add(f"# Collision geometry: the model's own ({mesh} mesh shapes, as convex hulls, and {prim} primitives);")
    add("#   `cedex hands primitivize SPEC OUT` replaces the meshes by fitted primitives when they are too slow.")
    add("# Not decided here: the thumb's start pose beyond its base joint, finger coupling the model does not declare,")
    add("#   self-collision pairs beyond those that overlap at every pose tried (see the report beside this file).")
    add(f"name: {name}")
    add(f"description: {_flow(f'{tree.name}, onboarded from {ob.model.name}')}")
    add(f"reference: {_flow(str(ob.model))}")
    add("model:")
    add(f"  {kind}: {_flow(rel)}")
    add(f"wrist_link: {_flow(ob.wrist_link)}")
    add("# neutral pose (each joint at 0, or the limit nearer 0): "
        + ", ".join(f"{n}={ob.rest[n]:.4g}" for n in actuated))
    add("joint_limits:   # the model's, written out to edit")
    for n in actuated:
        add(f"  {_flow(n)}: {_flow([_num(by[n].lower), _num(by[n].upper)])}")
    mimics = [j for j in tree.joints if j.mimic is not None]
    if mimics:
        add("coupling:   # the model's <mimic> / joint equalities")
        for j in mimics:
            add(f"  - {_flow({'joint': j.name, 'leader': j.mimic.leader, 'multiplier': _num(j.mimic.multiplier, 12), 'offset': _num(j.mimic.offset, 12)})}")
    add("palm:")
    add(f"  center: {_flow([_num(x) for x in ob.centre])}   # centre of the palm box's face the approach leaves")
    add(f"  approach: {_flow([_num(x) for x in ob.approach])}   # {ob.notes['approach']}")
    tops = rigid_bodies(tree)
    add("parts:   # each link named takes the links fixed to it (its rigid body)")
    for p in ob.parts:
        links = [n for n in p.links if tops[n] == n]
        add(f"  - {_flow({'name': p.name, 'links': links, 'human': list(p.human)})}")
    add("surface:")
    add(f"  spacing: {spacing:g}   # {f'about {points} surface points' if points else 'surface points'} "
        f"(aimed at ~{TARGET_SURFACE_POINTS}; the default 0.006 is not scaled to the hand)")
    add(f"  min_points_per_link: {DEFAULTS['min_points_per_link']}")
    add(f"  mesh_sdf_resolution: {DEFAULTS['mesh_sdf_resolution']}")
    add("self_collision:")
    add(f"  keypoint_spacing: {DEFAULTS['keypoint_spacing']}")
    if ignore_pairs:
        add("  # pairs whose spheres overlap at every pose tried (neutral, limits, mid, 64 random): by construction")
        add("  ignore_pairs:")
        for a, b in ignore_pairs:
            add(f"    - {_flow([a, b])}")
    else:
        add("  ignore_pairs: []")
    add("controller:")
    add(f"  open: {DEFAULTS['controller_open']}")
    add(f"  close: {DEFAULTS['controller_close']}")
    add("  closing_direction:   # +1: toward the upper limit closes, -1: toward the lower, 0: held")
    for n in actuated:
        s, why = ob.closing[n]
        add(f"    {_flow(n)}: {s}   # {why}")
    add("init:")
    add(f"  distance: {DEFAULTS['init_distance']}")
    add("  joint_fraction: [0.0, 0.3]   # unused: every joint has a joint_range below")
    add(f"  joint_range:   # closing joints: neutral to {INIT_CLOSING_FRACTION:.0%} of the range toward closing; "
        f"held: neutral +- {INIT_HELD_FRACTION:.0%}")
    for n in actuated:
        lo, hi = init_range(by[n].lower, by[n].upper, ob.rest[n], ob.closing[n][0])
        note = ""
        if ob.opposition is not None and ob.opposition[0] == n:
            best = ob.opposition[1]
            lo, hi = sorted((ob.rest[n] + 0.5 * (best - ob.rest[n]), best))
            note = f"   # the thumb half to fully opposed: {best:.4g} brings its tip nearest the grasp point"
        add(f"    {_flow(n)}: {_flow([_num(lo, 4), _num(hi, 4)])}{note}")
    return "\n".join(L) + "\n"


def chain_text(ob: Onboarding, i: int) -> str:
    c = ob.chains[i]
    return f"{c.joints[0]}..{c.links[-1]}"


def always_overlapping_pairs(model, n_random: int = 64) -> list[tuple[str, str]]:
    """Link pairs whose self-collision spheres overlap at the neutral pose, both limits, the
    mid-range and ``n_random`` seeded random poses: a construction overlap (a phalanx's base in
    the palm's pocket), not a collision."""
    import torch

    lo, hi = model.lower.double(), model.upper.double()
    g = torch.Generator().manual_seed(0)
    u = torch.cat([torch.zeros(1, model.dof), torch.ones(1, model.dof), torch.full((1, model.dof), 0.5),
                   torch.rand(n_random, model.dof, generator=g)]).double()
    q = lo + (hi - lo) * u
    rest = torch.clamp(torch.zeros(1, model.dof, dtype=torch.float64), lo, hi)
    q = torch.cat([rest, q]).to(model.lower.dtype)
    common = None
    for pairs in overlapping_link_pairs(model, q):
        common = pairs if common is None else common & pairs
    return sorted(common or ())


def overlapping_link_pairs(model, q) -> list[set[tuple[str, str]]]:
    """For each configuration q (B, D): the link pairs whose self-collision spheres overlap."""
    import torch

    from .model import HandPose

    with torch.no_grad():
        kp = model.keypoints(HandPose(model.link_poses_local(q)))  # (B, K, 3)
        pr = model.keypoint_pairs
        if pr.numel() == 0:
            return [set() for _ in range(q.shape[0])]
        i, j = pr[:, 0], pr[:, 1]
        d = (kp[:, i] - kp[:, j]).norm(dim=-1) - model.keypoint_radius[i] - model.keypoint_radius[j]  # (B, Q)
    li, lj = model.keypoint_link[i].tolist(), model.keypoint_link[j].tolist()
    out = []
    for row in (d < 0).cpu().numpy():
        out.append({tuple(sorted((model.link_names[li[k]], model.link_names[lj[k]]))) for k in np.flatnonzero(row)})
    return out


def write_spec(ob: Onboarding, out: str | Path, name: str | None = None) -> Path:
    """Write the spec, load it, then write it again with the surface spacing calibrated to the
    points the model keeps and the pairs that overlap at every pose ignored."""
    from .model import HandModel
    from .spec import HandSpec

    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    first = surface_spacing(ob)
    out.write_text(spec_text(ob, out, name, spacing=first))
    model = HandModel(HandSpec.from_yaml(out))
    pairs = always_overlapping_pairs(model)
    kept = model.surface.count
    spacing = surface_spacing(ob, math.sqrt(kept / max(1, round(sum(
        geometry_area(g) for link in ob.tree.links.values() for g in link.collision) / first**2))))
    points = round(kept * (first / spacing) ** 2)
    out.write_text(spec_text(ob, out, name, pairs, spacing, points))
    return out


def write_primitive_spec(mesh_spec: str | Path, out: str | Path, name: str | None = None) -> dict[str, float]:
    """Replace the model's mesh shapes by fitted primitives (:mod:`.primitivize`): the spec at ``out``
    describes the hand inline (kinematics copied exactly, each mesh the box or capsule overlapping
    its hull best), with every other field of the onboarded ``mesh_spec``. Returns the fits' IoU."""
    from .primitivize import dump_spec, primitivize_spec
    from .spec import HandSpec

    mesh_spec, out = Path(mesh_spec), Path(out)
    data, fits = primitivize_spec(HandSpec.from_yaml(mesh_spec), name)
    iou = sorted(fits.values())
    header = (f"# Onboarded by `cedex hands onboard --primitives` from {data.get('reference', mesh_spec.name)}.\n"
              f"# The onboarded spec with the model's meshes, with the reasons for every value: {mesh_spec.name}.\n"
              "# Here the kinematics are copied exactly and each collision mesh is replaced by the box or capsule\n"
              f"# that overlaps its convex hull best: {len(iou)} meshes"
              + (f", IoU min {iou[0]:.2f}, median {iou[len(iou) // 2]:.2f}" if iou else "") + ".\n")
    dump_spec(data, out, header)
    return fits
