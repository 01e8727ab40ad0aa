"""The simulators' hand URDFs write a capsule as one ``<capsule>``: both engines then collide with the
model's capsule itself (distances equal the model's analytic ones), not with a 64-vertex hull of a
cylinder and two spheres; the published URDF stays standard URDF (no ``<capsule>`` element)."""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest
import torch

from cedex.hands.export import export_urdf
from cedex.hands.model import HandModel
from cedex.sim.hand_urdf import export_sim_urdfs
from cedex.tensor_args import TensorArgs

F64 = TensorArgs(dtype=torch.float64)
PROBE = 0.001  # m: the radius of the probe sphere whose distance pybullet reports


def _capsules(model: HandModel) -> dict[str, list]:
    return {n: [g for g in link.collision if g.kind == "capsule"] for n, link in model.tree.links.items()
            if any(g.kind == "capsule" for g in link.collision)}


def _capsule_distance(points: np.ndarray, frame: np.ndarray, radius: float, length: float) -> np.ndarray:
    """Distance (N,) from world points (N, 3) to a capsule along the z axis of ``frame`` (4, 4)."""
    local = (points - frame[:3, 3]) @ frame[:3, :3]
    axis = np.clip(local[:, 2], -length / 2, length / 2)
    return np.linalg.norm(local - np.stack([0 * axis, 0 * axis, axis], 1), axis=1) - radius


def test_pybullet_collides_with_the_models_capsules(tmp_path):
    model = HandModel.load("shadow", F64)
    caps = _capsules(model)
    assert len(caps) >= 10  # Shadow's finger segments
    urdfs = export_sim_urdfs(model.tree, tmp_path, model.name)
    text = "".join(u.read_text() for u in urdfs)
    assert text.count("<capsule ") == sum(len(v) for v in caps.values())
    cid = p.connect(p.DIRECT)
    try:
        where = {}
        for u in urdfs:
            body = p.loadURDF(str(u), useFixedBase=True, physicsClientId=cid)
            where[p.getBodyInfo(body, physicsClientId=cid)[0].decode()] = (body, -1)
            for j in range(p.getNumJoints(body, physicsClientId=cid)):
                where[p.getJointInfo(body, j, physicsClientId=cid)[12].decode()] = (body, j)
        links = model.forward(torch.zeros(1, 3, dtype=torch.float64), torch.eye(3, dtype=torch.float64)[None],
                              torch.zeros(1, model.dof, dtype=torch.float64)).links[0].numpy()
        probe_shape = p.createCollisionShape(p.GEOM_SPHERE, radius=PROBE, physicsClientId=cid)
        probe = p.createMultiBody(0.0, probe_shape, basePosition=[1, 1, 1], physicsClientId=cid)
        g = np.random.default_rng(0)
        checked = 0
        for name, shapes in caps.items():
            if len(model.tree.links[name].collision) > 1:  # the distance would be to the nearest of its shapes
                continue
            body, j = where[name]
            cap = shapes[0]
            shapes_pb = p.getCollisionShapeData(body, j, physicsClientId=cid)
            assert p.GEOM_CAPSULE in [s[2] for s in shapes_pb], name
            frame = links[model.link_names.index(name)] @ cap.origin
            r, length = cap.size
            # points 2-8 mm outside the capsule, all around it
            d = g.normal(size=(6, 3))
            d[:, 2] *= 0.0
            d /= np.linalg.norm(d, axis=1, keepdims=True)
            along = g.uniform(-length / 2 - r, length / 2 + r, 6)
            local = d * (r + g.uniform(0.002, 0.008, (6, 1))) + np.stack([0 * along, 0 * along, along], 1)
            pts = local @ frame[:3, :3].T + frame[:3, 3]
            want = _capsule_distance(pts, frame, r, length)
            for x, w in zip(pts, want):
                if w > 0.0095:  # beyond the query distance below
                    continue
                p.resetBasePositionAndOrientation(probe, x.tolist(), [0, 0, 0, 1], physicsClientId=cid)
                hits = p.getClosestPoints(body, probe, 0.01, linkIndexA=j, physicsClientId=cid)
                got = min(h[8] for h in hits) + PROBE
                assert got == pytest.approx(w, abs=2e-5), name  # exact, not within a hull's 0.05 mm
                checked += 1
        assert checked >= 30
    finally:
        p.disconnect(cid)


def test_mujoco_reads_the_same_capsules(tmp_path):
    import mujoco

    model = HandModel.load("shadow")
    caps = _capsules(model)
    sizes = sorted((round(g.size[0], 6), round(g.size[1] / 2, 6)) for v in caps.values() for g in v)
    got = []
    for u in export_sim_urdfs(model.tree, tmp_path, model.name):
        m = mujoco.MjSpec.from_file(str(u)).compile()
        got += [(round(float(m.geom_size[i, 0]), 6), round(float(m.geom_size[i, 1]), 6)) for i in range(m.ngeom)
                if m.geom_type[i] == mujoco.mjtGeom.mjGEOM_CAPSULE]
    assert sorted(got) == sizes  # radius and half the length between the sphere centres


def test_the_published_urdf_stays_standard(tmp_path):
    text = export_urdf("shadow", tmp_path).read_text()
    assert "<capsule" not in text and text.count("<cylinder") >= len(_capsules(HandModel.load("shadow")))
