"""The robustness label: settings and their bounds, the seeded perturbations, 1.0 for the robust constructed
pinch, lower for a pinch at the edge of its friction, NaN where the grasp fails, same bytes with 1 or 2 workers."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from cedex.errors import InputError
from cedex.io.filtered import read_filtered
from cedex.sim.protocol import SimConfig
from cedex.sim.robustness import RobustnessConfig, grasp_robustness, perturbations, sim_settings, with_mass_factor
from cedex.sim.run import run_filter
from cedex.sim.six_direction import run_six_direction
from cedex.sim.world import HandAsset, SimWorld

from .conftest import PINCH_HANDS
from .test_filter import HAND, digest, pinch_grasps  # noqa: F401 - the module fixture

ROBUST = RobustnessConfig(perturbations=4)


def test_settings_split_off_the_sim_mapping_with_bounds():
    cfg, rob = sim_settings({"friction_anchor": True, "robustness": {"perturbations": 6, "mass_change": 0.1}}, "c.yaml")
    assert cfg == SimConfig() and rob == RobustnessConfig(perturbations=6, mass_change=0.1)
    assert sim_settings({})[1] == RobustnessConfig() and not RobustnessConfig().enabled
    for bad, field in (({"perturbations": -1}, "perturbations"), ({"perturbations": 65}, "perturbations"),
                       ({"wrist_shift": 0.01}, "wrist_shift"), ({"mass_change": 1.0}, "mass_change"),
                       ({"seed": -2}, "seed"), ({"shift": 1}, "shift")):
        with pytest.raises(InputError, match=rf"c\.yaml.*sim\.robustness\.{field}"):
            sim_settings({"robustness": bad}, "c.yaml")


def test_schema_bounds():
    from cedex.settings import validate_section

    validate_section("sim", {"robustness": {"perturbations": 4, "wrist_shift": 5e-4, "mass_change": 0.2, "seed": 1}},
                     "c.yaml")
    for bad in ({"perturbations": 100}, {"wrist_shift": -1e-3}, {"mass_change": 2.0}, {"size": 1}):
        with pytest.raises(InputError):
            validate_section("sim", {"robustness": bad}, "c.yaml")
    from cedex.settings import stage_settings

    assert sim_settings(stage_settings("sim", None, ["robustness.perturbations=3"]))[1].perturbations == 3
    with pytest.raises(InputError, match=r"sim\.robustness\.perturbations.*<= 64"):
        stage_settings("sim", None, ["robustness.perturbations=300"])


def test_perturbations_are_seeded_per_grasp():
    cfg = RobustnessConfig(perturbations=5, wrist_shift=5e-4, mass_change=0.2, seed=3)
    shifts, factors = perturbations(cfg, "leap", "cube_m", 7)
    np.testing.assert_allclose(np.linalg.norm(shifts, axis=1), 5e-4, rtol=1e-12)
    np.testing.assert_array_equal(factors, [1.2, 0.8, 1.2, 0.8, 1.2])
    again, _ = perturbations(cfg, "leap", "cube_m", 7)
    np.testing.assert_array_equal(shifts, again)
    for other in (perturbations(cfg, "leap", "cube_m", 8)[0], perturbations(cfg, "allegro", "cube_m", 7)[0],
                  perturbations(replace(cfg, seed=4), "leap", "cube_m", 7)[0]):
        assert not np.allclose(other, shifts)
    assert perturbations(replace(cfg, perturbations=3), "leap", "cube_m", 7)[0].tolist() == shifts[:3].tolist()


def test_mass_factor_scales_mass_and_inertia(pinch_cases):
    rec = pinch_cases(PINCH_HANDS[0]).record
    heavy = with_mass_factor(rec, 1.2)
    assert heavy.mass == pytest.approx(1.2 * rec.mass) and heavy.density == rec.density
    np.testing.assert_allclose(heavy.inertia, 1.2 * np.asarray(rec.inertia))
    assert with_mass_factor(rec, 1.0) is rec


def _label(case, config, rob=ROBUST, held=(True,)):
    pin = case.pinch
    hand = HandAsset.from_model(case.model, case.urdfs, config)
    return grasp_robustness(hand, case.record, pin.wrist_pos[None], pin.wrist_quat_wxyz[None], pin.q[None],
                            np.array(held), config, rob, progress=False)


@pytest.mark.parametrize("hand", PINCH_HANDS)
def test_robust_pinch_is_one(hand, pinch_cases):
    """The constructed pinch holds with a margin: under every 0.5 mm shift and +-20 % mass."""
    r = _label(pinch_cases(hand), SimConfig())
    assert r.dtype == np.float32 and r.tolist() == [1.0]


def _holds(case, config, force_per_mass: float) -> bool:
    cfg = config.with_(reference=replace(config.reference, force_per_mass=force_per_mass))
    with SimWorld(HandAsset.from_model(case.model, case.urdfs, cfg), case.record, cfg) as w:
        return run_six_direction(w, case.pinch.wrist_pos, case.quat_xyzw, case.pinch.q, cfg.reference).success


def test_pinch_at_its_friction_limit_is_less_robust(pinch_cases):
    """A marginal grasp: the reference force raised to just below a force the pinch does not hold (found by
    bisection, 3 % apart) and 20 % below one it does not hold either. Heavier by 20 %, the force (a fraction of the
    mass) exceeds it: perturbations fail and the label drops below the robust pinch's 1.0. Holding is not monotone
    in the force near the friction limit (LEAP's pinch, its capsules one shape each, holds at 1.2 x a force it does not hold at 1.03 x
    a held one), so where 20 % more still holds the search goes on above that."""
    case = pinch_cases(PINCH_HANDS[0])
    cfg = SimConfig()
    lo, hi = cfg.reference.force_per_mass, 1e5
    assert _holds(case, cfg, lo) and not _holds(case, cfg, hi)
    while True:
        while hi / lo > 1.03:
            mid = float(np.sqrt(lo * hi))
            lo, hi = (mid, hi) if _holds(case, cfg, mid) else (lo, mid)
        if not _holds(case, cfg, 1.2 * lo):
            break
        lo, hi = 1.2 * lo, 1e5  # held 20 % above the boundary found: the next one lies above it
    marginal = cfg.with_(reference=replace(cfg.reference, force_per_mass=lo))
    assert _holds(case, cfg, 0.8 * lo)  # lighter holds (20 % heavier fails: the search's end)
    r = _label(case, marginal)
    assert 0.0 <= r[0] < 1.0, r
    assert _label(case, marginal, replace(ROBUST, mass_change=0.0, wrist_shift=0.0))[0] == 1.0  # unperturbed: holds


def test_not_held_is_nan_and_disabled_is_nan(pinch_cases):
    case = pinch_cases(PINCH_HANDS[0])
    assert np.isnan(_label(case, SimConfig(), held=(False,))).all()
    assert np.isnan(_label(case, SimConfig(), rob=RobustnessConfig())).all()


def test_filtered_file_and_same_bytes_with_two_workers(pinch_grasps, tmp_path):  # noqa: F811
    """``robustness`` in the filtered file: 1 for the pinch, NaN for the grasps that fail; the same bytes with 1
    and 2 workers; without the setting, no ``robustness`` dataset."""
    case, grasps = pinch_grasps
    cfg = SimConfig(max_penetration=0.005)
    paths = []
    for name, workers in (("a", 1), ("c", 2)):
        paths.append(tmp_path / f"{name}.h5")
        run_filter(HAND, grasps, case.object_path, paths[-1], cfg, workers=workers, urdf=case.urdfs, progress=False,
                   robustness=ROBUST)
    assert digest(paths[0]) == digest(paths[1])
    f = read_filtered(paths[0])
    r = f.extras["robustness"]
    assert f.success.tolist() == [True, False, False] and r[0] == 1.0 and np.isnan(r[1:]).all()
    assert '"perturbations": 4' in f.attrs["robustness_config"]
    plain = tmp_path / "plain.h5"
    run_filter(HAND, grasps, case.object_path, plain, cfg, workers=1, urdf=case.urdfs, progress=False)
    assert "robustness" not in read_filtered(plain).extras
