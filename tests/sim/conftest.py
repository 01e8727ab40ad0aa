"""Fixtures of the physics-test tests: objects ingested once per session, constructed pinches."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cedex.hands.registry import builtin_names

from .pinch import find_pinch

#: built-in robot hands with fingertip pads to pinch with (every one that exists)
PINCH_HANDS = [h for h in ("leap", "allegro", "shadow") if h in builtin_names()]


def _cube(tmp_path_factory, name: str):
    from cedex.objects.prepare import prepare_object

    out = tmp_path_factory.mktemp("sim-objects") / f"{name}.h5"
    return prepare_object(f"builtin:{name}", out, object_id=name)


@pytest.fixture(scope="session")
def cube_record(tmp_path_factory):
    """The 6 cm cube of the default object set (0.108 kg at 500 kg/m^3)."""
    return _cube(tmp_path_factory, "cube_m")


class PinchCase:
    """A hand, its constructed pinch, the box that fits it (object file), exported URDFs.

    The pinch is the best geometric one (:func:`.pinch.find_pinch`) that also holds with a
    margin: in the reference test at its pose and under 4 seeded 0.5 mm wrist shifts
    (``MARGIN_SEED``), in pybullet and in MuJoCo. The tests then check it on other shifts, so which pinch the hand's
    sampled surface happens to give (it moves with float rounding and seeds) does not decide
    whether they pass.
    """

    MARGIN_SEED = 12345

    def __init__(self, hand: str, root: Path):
        from cedex.hands.model import HandModel
        from cedex.sim.hand_urdf import export_sim_urdfs

        self.hand = hand
        self.root = root
        self.model = HandModel.load(hand)
        self.urdfs = export_sim_urdfs(self.model.tree, root / "urdf", self.model.name)
        self.pinch = find_pinch(hand, accept=self._holds_with_margin)
        self.object_path = root / f"pinch_box_{hand}.h5"
        self.record = self._box(self.pinch, self.object_path)

    def _box(self, pinch, out: Path):
        import trimesh

        from cedex.objects.prepare import prepare_object

        mesh = out.with_suffix(".obj")
        trimesh.creation.box(extents=pinch.extents).export(mesh)
        return prepare_object(mesh, out, object_id=f"pinch_box_{self.hand}")

    def _holds_with_margin(self, pinch) -> bool:
        from cedex.rotations import wxyz_to_xyzw
        from cedex.sim.protocol import SimConfig
        from cedex.sim.six_direction import run_six_direction
        from cedex.sim.world import HandAsset, SimWorld

        from cedex.sim.mujoco_world import MujocoWorld

        record = self._box(pinch, self.root / "candidate.h5")
        cfg = SimConfig()
        rng = np.random.default_rng(self.MARGIN_SEED)
        quat = wxyz_to_xyzw(pinch.wrist_quat_wxyz)
        shifts = [np.zeros(3)] + [rng.normal(0, 5e-4, 3) for _ in range(4)]
        for engine in (SimWorld, MujocoWorld):  # the tests of both engines use this pinch
            with engine(HandAsset.from_model(self.model, self.urdfs, cfg), record, cfg) as w:
                if not all(run_six_direction(w, pinch.wrist_pos + d, quat, pinch.q, cfg.reference).success
                           for d in shifts):
                    return False
        return True

    @property
    def quat_xyzw(self) -> np.ndarray:
        from cedex.rotations import wxyz_to_xyzw

        return wxyz_to_xyzw(self.pinch.wrist_quat_wxyz)


@pytest.fixture(scope="session")
def pinch_cases(tmp_path_factory):
    cache: dict[str, PinchCase] = {}

    def get(hand: str) -> PinchCase:
        if hand not in cache:
            cache[hand] = PinchCase(hand, tmp_path_factory.mktemp(f"pinch-{hand}"))
        return cache[hand]

    return get
