"""The validation report beside an onboarded spec: ``SPEC.report.md`` and ``SPEC.parts.png``.

It loads the spec as the pipeline does (``HandModel``) and records what a person must
check before trusting it: FK against pybullet at random configurations, the
self-collision pairs that overlap at the neutral pose, the part mapping, and a picture
of the hand with its parts coloured.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import torch

from .fk_check import fk_against_pybullet
from .onboard_spec import overlapping_link_pairs


def neutral_q(model) -> torch.Tensor:
    """Each actuated joint at 0 or the limit nearer 0: (1, D)."""
    return torch.clamp(torch.zeros(1, model.dof, dtype=model.lower.dtype), model.lower, model.upper)


def parts_png(model, path: Path) -> Path:
    """Surface points at the neutral pose, coloured by robot part, seen from two sides."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .model import HandPose

    with torch.no_grad():
        pts = model.surface_positions(HandPose(model.link_poses_local(neutral_q(model))))[0].cpu().numpy()
    part = model.surface_part.cpu().numpy()
    approach = model.palm_approach.cpu().double().numpy()
    cmap = plt.get_cmap("tab20")
    fig = plt.figure(figsize=(11, 5.5))
    for k, (elev, azim) in enumerate(((20, -60), (20, 120))):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        for bi, name in enumerate(model.part_names):
            sel = part == bi
            if sel.any():
                ax.scatter(*pts[sel].T, s=2, color=cmap(bi % 20), label=name if k == 0 else None)
        c = model.palm_center.cpu().double().numpy()
        ax.quiver(*c, *(0.05 * approach), color="k", linewidth=2)
        span = (pts.max(0) - pts.min(0)).max() / 2
        mid = (pts.max(0) + pts.min(0)) / 2
        ax.set_xlim(mid[0] - span, mid[0] + span)
        ax.set_ylim(mid[1] - span, mid[1] + span)
        ax.set_zlim(mid[2] - span, mid[2] + span)
        ax.view_init(elev=elev, azim=azim)
        ax.set_xlabel("x")
        ax.set_ylabel("y")
        ax.set_zlabel("z")
    fig.legend(loc="lower center", ncol=6, fontsize=7, markerscale=4)
    fig.suptitle(f"{model.name}: parts at the neutral pose (arrow: palm centre and approach, 5 cm)")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def report_text(model, spec_path: Path, png: Path, fk, pairs_rest: list[tuple[str, str]],
                grasps: list[str] = ()) -> str:
    lines = [
        f"# {model.name}: onboarding report",
        "",
        f"Spec: `{spec_path.name}`; model: `{model.spec.model_path}`; {model.dof} DOF, {len(model.link_names)} links, "
        f"{len(model.part_names)} parts, {model.surface.count} surface points, {model.keypoints_local.shape[0]} "
        "self-collision spheres.",
        "",
        "## Forward kinematics against pybullet",
        "",
        f"{fk.configs} random configurations and wrist poses (seeded), {fk.links} links: largest link position "
        f"difference {fk.max_position:.3g} m, largest rotation-entry difference {fk.max_rotation:.3g}, base "
        f"{fk.base_position:.3g} m. " + ("Agrees." if fk.max_position < 1e-5 and fk.max_rotation < 1e-5 else
                                          "DISAGREES: the simulator would test grasps in other poses."),
        "",
        "## Self-collision at the neutral pose",
        "",
    ]
    if pairs_rest:
        lines.append(f"{len(pairs_rest)} link pairs overlap at the neutral pose (a real collision in the model's "
                     "neutral pose, or a construction overlap to add to `self_collision.ignore_pairs`):")
        lines.append("")
        lines += [f"- {a} / {b}" for a, b in pairs_rest]
    else:
        lines.append("No two links that may collide overlap at the neutral pose "
                     f"(ignored: {len(model.spec.ignore_pairs)} pairs that overlap at every pose tried).")
    lines += ["", "## Parts (robot links <- human parts)", "", "| part | links | human parts |", "| --- | --- | --- |"]
    for p in model.spec.parts:
        lines.append(f"| {p.name} | {', '.join(p.links)} | {', '.join(p.human)} |")
    dropped = [h for h, r in model.spec.human_to_robot().items() if r is None]
    lines += ["", f"Human parts with no robot part: {', '.join(dropped) or 'none'}.", "",
              "## Closing directions", "", "| joint | closing |", "| --- | --- |"]
    for n, c in zip(model.joint_names, model.closing_direction.tolist()):
        lines.append(f"| {n} | {int(c):+d} |")
    lines += ["", f"![parts]({png.name})", "", *grasps]
    return "\n".join(lines)


def write_report(spec_path: str | Path, fk_configs: int = 20, grasp_check=None) -> Path:
    """Write ``SPEC.report.md`` and ``SPEC.parts.png`` beside the spec; returns the report's path.
    ``grasp_check``: :class:`~.grasp_check.GraspCheckSettings` to also run the method on a sphere
    and a cube (its files in a temporary folder), or None."""
    from .model import HandModel
    from .spec import HandSpec
    from ..tensor_args import TensorArgs

    spec_path = Path(spec_path)
    model = HandModel(HandSpec.from_yaml(spec_path), TensorArgs(dtype=torch.float64))
    stem = spec_path.with_suffix("")
    png = parts_png(model, stem.with_name(stem.name + ".parts.png"))
    fk = fk_against_pybullet(model, n=fk_configs)
    pairs = sorted(overlapping_link_pairs(model, neutral_q(model))[0])
    grasps: list[str] = []
    if grasp_check is not None:
        from .grasp_check import check_section
        from .grasp_check import grasp_check as run_check

        with tempfile.TemporaryDirectory(prefix="cedex-grasp-check-") as tmp:
            checks = run_check(spec_path, tmp, settings=grasp_check)
        grasps = check_section(checks, grasp_check)
    out = stem.with_name(stem.name + ".report.md")
    out.write_text(report_text(model, spec_path, png, fk, pairs, grasps))
    return out


__all__ = ["write_report", "neutral_q", "parts_png"]
