"""Small valid inputs of every kind, from which the corpus derives its bad ones.

One object (``cube_s`` at 256 points, a 16³ SDF), its contact and human contact files, a grasps
and a filtered file of the test hand ``tests/hand_specs/gripper2.yaml``: seconds to build, once
per session.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
GRIPPER2 = REPO / "tests" / "hand_specs" / "gripper2.yaml"
OBJECT_ID = "cube_s"
K = 2


@dataclass(frozen=True)
class Valid:
    """Paths of the valid files (all in one folder)."""

    root: Path
    object: Path
    contacts: Path
    human: Path
    grasps: Path
    filtered: Path
    hand: Path = GRIPPER2


def _contact_maps(points: np.ndarray):
    from cedex.human_parts import HUMAN_PARTS

    N = len(points)
    contact = np.zeros((K, N), np.float32)
    part = np.zeros((K, N, len(HUMAN_PARTS)), np.float32)
    for k in range(K):
        d = np.linalg.norm(points - points[k * 7], axis=1)
        contact[k] = np.exp(-(d / 0.02) ** 2)
        part[k, :, 0 if k == 0 else 3] = 1.0
    return contact, part


def build(root: Path) -> Valid:
    """Write the valid files under ``root``."""
    from cedex.hands.model import HandModel
    from cedex.io.contacts import ContactMaps, write_contacts
    from cedex.io.filtered import write_filtered
    from cedex.io.human_contacts import HumanContacts, write_human_contacts
    from cedex.objects.prepare import IngestConfig, prepare_object

    from ..sim.grasp_files import write_constructed_grasps

    root.mkdir(parents=True, exist_ok=True)
    obj = root / f"{OBJECT_ID}.h5"
    rec = prepare_object(f"builtin:{OBJECT_ID}", obj, config=IngestConfig(n_points=256, sdf_resolution=16))
    contact, part = _contact_maps(rec.points)
    contacts = write_contacts(root / "contacts.h5", ContactMaps(contact, part), {"object_id": OBJECT_ID})
    human = write_human_contacts(root / "human.h5", HumanContacts(
        object_id=OBJECT_ID, points=rec.points, normals=rec.normals, contact=contact,
        part=part.argmax(-1).astype(np.int64), source="tests/bad_inputs", licence="MIT",
        contact_definition="constructed", split="train",
        attrs={"attempts": json.dumps({"pinch": 2}), "passed": json.dumps({"pinch": 2})}))
    model = HandModel.load(str(GRIPPER2))
    lo, hi = model.limits_np
    q = np.stack([lo + 0.3 * (hi - lo), lo + 0.5 * (hi - lo)])
    grasps = write_constructed_grasps(
        root / "grasps.h5", model.name, model.joint_names, [[0, 0, 0.08], [0, 0.08, 0]],
        [[0, 1, 0, 0], [0.7071068, 0.7071068, 0, 0]], q, OBJECT_ID, part_names=model.part_names,
        n_points=len(rec.points))
    G = 2
    filtered = write_filtered(
        root / "filtered.h5", grasps, success=np.array([True, False]), success_strict=np.array([True, False]),
        displacement_m=np.full((G, 6), 0.001), q_after_close=q, penetration_m=np.zeros(G),
        failure_reason=["", "displaced +x"],
        attrs={"filter_hand": model.name, "filter_object_id": OBJECT_ID,
               "directions": ["+x", "-x", "+y", "-y", "+z", "-z"], "displacement_threshold": 0.02})
    return Valid(root, obj, contacts, human, grasps, filtered)
