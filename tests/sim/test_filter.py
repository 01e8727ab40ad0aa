"""``cedex filter``: the filtered file's contract, determinism across reruns and worker counts,
and input errors that name the file and the field."""

from __future__ import annotations

import hashlib

import h5py
import numpy as np
import pytest

from cedex.cli import main
from cedex.hands.registry import builtin_names
from cedex.errors import InputError
from cedex.io.filtered import FILTERED_DATASETS, read_filtered
from cedex.io.grasps import GRASP_DATASETS
from cedex.sim.protocol import SimConfig
from cedex.sim.run import run_filter

from .conftest import PINCH_HANDS
from .grasp_files import write_constructed_grasps

HAND = PINCH_HANDS[0]


def digest(p) -> str:
    return hashlib.sha256(open(p, "rb").read()).hexdigest()


@pytest.fixture(scope="module")
def pinch_grasps(pinch_cases, tmp_path_factory):
    """Three grasps of one box: the pinch, the pinch 10 cm away, the pinch moved 1.5 cm along the
    pad-to-pad axis (the box's x), so that one pad starts 1.5 cm deep in the box."""
    case = pinch_cases(HAND)
    pin = case.pinch
    out = tmp_path_factory.mktemp("filter") / "grasps.h5"
    u = pin.wrist_pos / np.linalg.norm(pin.wrist_pos)
    pos = np.stack([pin.wrist_pos, pin.wrist_pos + 0.1 * u, pin.wrist_pos + np.array([0.015, 0.0, 0.0])])
    write_constructed_grasps(out, case.model.name, case.model.joint_names, pos, np.stack([pin.wrist_quat_wxyz] * 3),
                             np.stack([pin.q] * 3), case.record.object_id)
    return case, out


def test_filtered_file_contract(pinch_grasps, tmp_path):
    case, grasps = pinch_grasps
    out = tmp_path / "f.h5"
    # the box is 2 cm thick, so no point is deeper than 1 cm in it: reject grasps deeper than 5 mm
    run_filter(HAND, grasps, case.object_path, out, SimConfig(max_penetration=0.005), workers=1, urdf=case.urdfs,
               progress=False)
    f = read_filtered(out)
    assert f.count == 3
    assert f.success.tolist() == [True, False, False]
    assert f.failure_reason == ["ok", "no_contact", "penetration"]
    assert f.penetration_m[0] < 1e-3 and f.penetration_m[1] == 0.0 and f.penetration_m[2] > 0.008
    assert f.displacement_m.shape == (3, 6) and f.q_after_close.shape == (3, case.model.dof)
    assert np.isnan(f.displacement_m[2]).all() and np.isnan(f.q_after_close[2]).all()  # not simulated
    assert f.displacement_m[1, 0] > 0.02 and np.nanmax(f.displacement_m[0]) < 0.02
    assert f.success_strict.dtype == bool and f.extras["strict/failure_reason"].shape == (3,)
    assert f.extras["touched"].shape == (3, case.record.points.shape[0]) and f.extras["touched"][0].any()
    assert not f.extras["touched"][1].any()
    assert f.directions == ["+x", "-x", "+y", "-y", "+z", "-z"]
    spec = case.model.spec  # the deltas the test drove the hand with: the spec's, or sim's where set
    assert (f.attrs["open_delta"], f.attrs["close_delta"]) == (spec.controller_open, spec.controller_close)
    assert SimConfig(close_delta=0.7).controller_deltas(spec) == (spec.controller_open, 0.7)
    assert SimConfig(open_delta=0.0).controller_deltas(spec) == (0.0, spec.controller_close)
    with h5py.File(grasps, "r") as g, h5py.File(out, "r") as h:
        names = []
        g.visit(names.append)
        for n in names:  # every dataset and group of the grasps file, unchanged
            assert n in h, n
            if isinstance(g[n], h5py.Dataset):
                np.testing.assert_array_equal(np.asarray(g[n]), np.asarray(h[n]))
        for n in GRASP_DATASETS + FILTERED_DATASETS:
            assert n in h
        assert list(h.attrs["joint_names"]) == list(g.attrs["joint_names"])
    # the header the export reads agrees with the full read
    from cedex.io.filtered import filtered_header

    h = filtered_header(out)
    assert (h["G"], h["K"], h["directions"], h["joint_names"]) == (3, 6, f.directions, f.grasps.joint_names)


def test_same_bytes_twice_and_with_two_workers(pinch_grasps, tmp_path):
    case, grasps = pinch_grasps
    paths = []
    for name, workers in (("a", 1), ("b", 1), ("c", 2)):
        p = tmp_path / f"{name}.h5"
        run_filter(HAND, grasps, case.object_path, p, SimConfig(), workers=workers, urdf=case.urdfs, progress=False)
        paths.append(p)
    assert digest(paths[0]) == digest(paths[1]) == digest(paths[2])


BOTH = dict(engines=["pybullet", "mujoco"])


def test_mujoco_results_in_the_filtered_file(pinch_grasps, tmp_path):
    """engines [pybullet, mujoco]: MuJoCo's flags, displacements and reasons under mujoco/; success stays pybullet's."""
    case, grasps = pinch_grasps
    out = tmp_path / "m.h5"
    cfg = SimConfig.from_dict(dict(BOTH, max_penetration=0.005))
    run_filter(HAND, grasps, case.object_path, out, cfg, workers=1, urdf=case.urdfs, progress=False)
    f = read_filtered(out)
    x = f.extras
    assert x["mujoco/success"].tolist() == [True, False, False]
    assert x["mujoco/failure_reason"].tolist() == ["ok", "no_contact", "penetration"]
    assert x["mujoco/strict_failure_reason"].shape == (3,) and x["mujoco/success_strict"].dtype == bool
    assert x["mujoco/displacement_m"].shape == (3, 6) and x["mujoco/strict_displacement_m"].shape == (3, 6)
    assert np.nanmax(x["mujoco/displacement_m"][0]) < 0.02 < x["mujoco/displacement_m"][1, 0]
    assert x["mujoco/q_after_close"].shape == (3, case.model.dof) and x["mujoco/contacts_after_close"][0] >= 2
    assert f.success.tolist() == [True, False, False] and "pybullet/success" not in x
    assert list(f.attrs["sim_engines"]) == ["pybullet", "mujoco"] and f.attrs["success_rule"] == "pybullet"
    assert f.attrs["sim_engine_mujoco"].startswith("mujoco 4.")
    # both engines are the default; engines [pybullet] runs pybullet alone
    assert SimConfig().engines == ("pybullet", "mujoco")
    plain = tmp_path / "p.h5"
    run_filter(HAND, grasps, case.object_path, plain, SimConfig(max_penetration=0.005, engines=("pybullet",)),
               urdf=case.urdfs, progress=False)
    assert not any(k.startswith("mujoco/") for k in read_filtered(plain).extras)


def test_success_rule_both_is_held_in_both(pinch_grasps, tmp_path):
    """success_rule both: success = pybullet and MuJoCo, pybullet's own flags kept under pybullet/."""
    from cedex.sim.run import FilterResult
    from cedex.sim.parallel import ProfileResults

    def res(flags):
        return ProfileResults(np.array(flags), [], np.zeros((3, 6)), np.zeros(3), np.zeros((3, 1)), np.zeros(3, int),
                              np.zeros(3, int))

    pb, mj = {"reference": res([True, True, False]), "strict": res([True, False, False])}, \
        {"reference": res([True, False, True]), "strict": res([False, False, False])}
    r = FilterResult(np.zeros(3), np.zeros((3, 1), bool), pb, 0.0, {"mujoco": mj}, "both")
    assert r.success.tolist() == [True, False, False] and r.success_strict.tolist() == [False, False, False]
    r.success_rule = "mujoco"
    assert r.success.tolist() == [True, False, True]
    case, grasps = pinch_grasps
    out = tmp_path / "b.h5"
    run_filter(HAND, grasps, case.object_path, out, SimConfig.from_dict(dict(BOTH, success_rule="both")),
               urdf=case.urdfs, progress=False)
    f = read_filtered(out)
    assert np.array_equal(f.success, f.extras["pybullet/success"] & f.extras["mujoco/success"])
    assert f.attrs["success_rule"] == "both"


def test_mujoco_same_bytes_twice_and_with_two_workers(pinch_grasps, tmp_path):
    case, grasps = pinch_grasps
    paths = []
    for name, workers in (("a", 1), ("b", 1), ("c", 2)):
        paths.append(tmp_path / f"{name}.h5")
        run_filter(HAND, grasps, case.object_path, paths[-1], SimConfig.from_dict(BOTH), workers=workers,
                   urdf=case.urdfs, progress=False)
    assert digest(paths[0]) == digest(paths[1]) == digest(paths[2])


@pytest.mark.parametrize("bad, field", [({"engines": ["mujoco"]}, "sim.engines"),
                                        ({"engines": ["pybullet", "physx"]}, "sim.engines"),
                                        ({"engines": ["pybullet"], "success_rule": "mujoco"}, "sim.success_rule"),
                                        ({"success_rule": "either"}, "sim.success_rule"),
                                        ({"engines": "mujoco"}, "sim.engines")])
def test_engine_settings_are_checked(bad, field, tmp_path):
    f = tmp_path / "sim.yaml"
    import yaml

    f.write_text(yaml.safe_dump({"sim": bad}))
    with pytest.raises(InputError) as e:
        SimConfig.from_yaml(f)
    assert e.value.field == field and str(f) in str(e.value)


@pytest.mark.skipif("allegro" not in builtin_names(), reason="no built-in allegro hand")
def test_optimised_grasps_same_bytes_with_two_workers(cube_record, tmp_path):
    """Optimised grasps whose contacts differ from grasp to grasp: the file does not depend on the workers."""
    from cedex.hands.model import HandModel

    from .test_world import ALLEGRO_CUBE_GRASPS

    model = HandModel.load("allegro")
    if model.dof != len(ALLEGRO_CUBE_GRASPS[0][2]):
        pytest.skip("the allegro spec changed its joints")
    g = tmp_path / "grasps.h5"
    pos, quat, q = (np.array([c[k] for c in ALLEGRO_CUBE_GRASPS]) for k in range(3))
    write_constructed_grasps(g, "allegro", model.joint_names, pos, quat, q, cube_record.object_id)
    outs = []
    for workers in (1, 2):
        outs.append(tmp_path / f"w{workers}.h5")
        run_filter("allegro", g, cube_record.path, outs[-1], workers=workers, progress=False)
    assert digest(outs[0]) == digest(outs[1])


def test_cli(pinch_grasps, tmp_path, capsys):
    case, grasps = pinch_grasps
    out = tmp_path / "cli.h5"
    cfg = tmp_path / "sim.yaml"
    cfg.write_text("sim:\n  stop_on_failure: false\n")
    rc = main(["filter", "--hand", HAND, "--grasps", str(grasps), "--object", str(case.object_path), "--out", str(out),
               "--config", str(cfg), "--set", "max_penetration=0.005", "--trajectory", "--no-progress"])
    assert rc == 0 and out.exists()
    f = read_filtered(out)
    assert np.isfinite(f.displacement_m[:2]).all()  # all six phases simulated, failed or not
    assert f.failure_reason == ["ok", "no_contact", "penetration"]
    T = 1 + 100 + 6 * 100  # t = 0, then every control step of the seven 1 s phases
    pos, t = f.extras["trajectory/object_pos"], f.extras["trajectory/time_s"]
    assert pos.shape == (3, T, 3) and t.shape == (T,) and t[-1] == pytest.approx(7.0)
    assert f.extras["trajectory/q"].shape == (3, T, case.model.dof)
    np.testing.assert_allclose(pos[:2, 0], 0.0, atol=1e-9)  # the object starts at the origin of its frame
    assert np.isnan(pos[2]).all()  # not simulated
    # the last position is the last phase's displacement away from the end of closing
    assert np.linalg.norm(pos[0, -1] - pos[0, 100]) == pytest.approx(f.displacement_m[0, -1], abs=1e-6)
    assert f.group("trajectory")["object_pos"].shape == (3, T, 3)  # the audit's view of the group
    rc = main(["filter", "--hand", HAND, "--grasps", str(grasps), "--object", str(case.object_path),
               "--out", str(tmp_path / "x.h5"), "--set", "frictoin=2", "--no-progress"])
    assert rc == 1 and "sim.frictoin" in capsys.readouterr().err


def _rewrite(src, dst, **changes):
    """A copy of grasps file ``src`` with attributes or datasets replaced."""
    import shutil

    shutil.copy(src, dst)
    with h5py.File(dst, "r+") as f:
        for k, v in changes.items():
            if k in f:
                del f[k]
                f[k] = v
            else:
                f.attrs[k] = v
    return dst


def test_input_errors_name_file_and_field(pinch_grasps, tmp_path):
    case, grasps = pinch_grasps
    obj = case.object_path
    out = tmp_path / "out.h5"
    names = list(case.model.joint_names)
    bad = _rewrite(grasps, tmp_path / "names.h5", joint_names=np.array(names[::-1], dtype=h5py.string_dtype()))
    with pytest.raises(InputError) as e:
        run_filter(HAND, bad, obj, out, progress=False)
    assert e.value.field == "joint_names" and str(bad) in str(e.value)
    bad = _rewrite(grasps, tmp_path / "oid.h5", object_id="some_other_object")
    with pytest.raises(InputError) as e:
        run_filter(HAND, bad, obj, out, progress=False)
    assert e.value.field == "object_id" and str(bad) in str(e.value)
    with h5py.File(grasps, "r") as f:
        pos = np.asarray(f["wrist_pos"]).copy()
    pos[1, 0] = np.nan
    bad = _rewrite(grasps, tmp_path / "nan.h5", wrist_pos=pos)
    with pytest.raises(InputError) as e:
        run_filter(HAND, bad, obj, out, progress=False)
    assert e.value.field == "wrist_pos" and "grasp 1" in str(e.value)
    with pytest.raises(InputError) as e:
        run_filter(HAND, tmp_path / "missing.h5", obj, out, progress=False)
    assert "no such file" in str(e.value)
    with pytest.raises(InputError) as e:  # a grasps file is not a filtered file
        read_filtered(grasps)
    assert e.value.field == "success" and str(grasps) in str(e.value)
    assert not out.exists()


def test_no_grasps(pinch_cases, tmp_path):
    """An object without kept grasps still gets its (empty) filtered file."""
    case = pinch_cases(HAND)
    g = tmp_path / "empty.h5"
    D = case.model.dof
    write_constructed_grasps(g, case.model.name, case.model.joint_names, np.zeros((0, 3)), np.zeros((0, 4)),
                             np.zeros((0, D)), case.record.object_id)
    out = tmp_path / "empty_f.h5"
    run_filter(HAND, g, case.object_path, out, workers=2, urdf=case.urdfs, progress=False)
    f = read_filtered(out)
    assert f.count == 0 and f.displacement_m.shape == (0, 6) and f.q_after_close.shape == (0, D)
    assert f.failure_reason == []
