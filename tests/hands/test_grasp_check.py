"""The onboarding report's grasp check: the whole method on a sphere and a cube, counted from the
files it wrote (a small, fast setting here)."""

from __future__ import annotations

import h5py

from cedex.hands.grasp_check import GraspCheckSettings, check_section, grasp_check

from ..bad_inputs.valid import GRIPPER2

TINY = GraspCheckSettings(maps=2, poses=3, top_k=2, iterations=5)


def test_counts_are_the_physics_test_files(tmp_path):
    checks = grasp_check(GRIPPER2, tmp_path, settings=TINY)
    assert [c.object_id for c in checks] == ["sphere_m", "cube_m"]
    for c in checks:
        with h5py.File(tmp_path / f"{c.object_id}.filtered.h5", "r") as f:
            ok, strict = f["success"][()], f["success_strict"][()]
        with h5py.File(tmp_path / f"{c.object_id}.grasps.h5", "r") as f:
            kept = len(f["q"])
        assert c.grasps == kept == TINY.maps * TINY.top_k  # K maps x T kept, every kept grasp tested
        assert (c.held, c.held_strict) == (int(ok.sum()), int(strict.sum()))
    text = "\n".join(check_section(checks, TINY))
    held = sum(c.held for c in checks)
    assert f"{held} of {2 * TINY.maps * TINY.top_k} grasps hold" in text
    assert "| sphere_m | 4 |" in text and "seconds" not in text  # no wall times in a result file
