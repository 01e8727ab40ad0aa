"""Posed human hands around an object -> a human contact file (the converter real datasets plug into).

GRAB, OakInk or ContactPose give MANO hands per frame; this turns them into the contact maps and
part maps of ``cedex.io.human_contacts`` with the project's contact definition, so the CVAE
trains on them as on the project's own synthesis. ``docs/human_contact_format.md`` walks
through it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from ..errors import InputError
from ..human_parts import HUMAN_PARTS
from ..io.human_contacts import HumanContacts, write_human_contacts
from ..objects.record import ObjectRecord
from .definition import ContactDefinition, contact_from_hand_points


def convert_hand_grasps(
    object_file: str | Path,
    hand_vertices: np.ndarray,
    vertex_part: Sequence[int] | Sequence[str] | np.ndarray,
    out: str | Path,
    *,
    source: str,
    licence: str,
    hand_faces: np.ndarray | None = None,
    source_to_object: str = "object_file",
    surface_samples: int = 4000,
    definition=None,
    grasp_type: Sequence[str] | None = None,
    split: str | None = None,
    seed: int = 0,
) -> Path:
    """Convert posed hands around one object into a human contact file (a sketch to adapt).

    This is how a real dataset plugs in: for GRAB / OakInk / ContactPose, pose MANO (778
    vertices, faces and the per-vertex part labels of MANO's 16 joints, e.g. from the
    argmax of MANO's skinning weights) for each frame or grasp, express the vertices in the
    object's mesh frame and units, and call this once per object. ContactDB has no hands:
    write its thermal contact as ``contact`` and a part map from a fitted hand instead.

    object_file: ``results/objects/{object}.h5`` from ``cedex objects prepare`` on the same
    mesh: its points and normals become the file's, so maps line up with what the sampler sees.
    hand_vertices: (M, V, 3) posed hand vertices, one hand per grasp. ``source_to_object``:
    ``"object_file"`` (the default) when they are in the *source mesh* frame and units (they
    are scaled by the object file's ``unit_scale`` and shifted by its ``center``, as the mesh
    was), ``"identity"`` when already in the object frame in metres.
    vertex_part: (V,) human part (index into HUMAN_PARTS, or name) of each vertex.
    hand_faces: (F, 3) optional; with faces the hand surface is resampled to
    ``surface_samples`` points per grasp (each sample gets its face's first vertex's part),
    which keeps the contact smooth where the mesh is coarser than the capsule.
    definition: a :class:`cedex.contact.definition.ContactDefinition` (default ContactOpt's).
    """
    definition = definition or ContactDefinition()
    rec = ObjectRecord.load(object_file)
    verts = np.asarray(hand_vertices, dtype=np.float64)
    if verts.ndim == 2:
        verts = verts[None]
    if verts.ndim != 3 or verts.shape[2] != 3:
        raise InputError(None, "hand_vertices", "shape (M, V, 3)", verts.shape)
    if source_to_object == "object_file":
        verts = verts * rec.unit_scale - np.asarray(rec.center)[None, None]
    elif source_to_object != "identity":
        raise InputError(None, "source_to_object", "'object_file' or 'identity'", source_to_object)
    parts = np.asarray(vertex_part)
    if parts.dtype.kind in "US" or parts.dtype == object:
        parts = np.array([HUMAN_PARTS.index(str(p)) if str(p) in HUMAN_PARTS else -1 for p in parts.tolist()])
    if parts.shape != (verts.shape[1],) or parts.min() < 0 or parts.max() >= len(HUMAN_PARTS):
        raise InputError(None, "vertex_part", f"({verts.shape[1]},) indices into the 16 human parts (or their names)", parts.shape)
    rng = np.random.default_rng(seed)
    contacts, part_maps = [], []
    for v in verts:
        pts, lab = v, parts
        if hand_faces is not None:
            import trimesh

            mesh = trimesh.Trimesh(v, np.asarray(hand_faces), process=False)
            pts, face_idx = trimesh.sample.sample_surface(mesh, surface_samples, seed=int(rng.integers(1 << 31)))
            lab = parts[np.asarray(hand_faces)[face_idx, 0]]
            pts = np.concatenate([pts, v])
            lab = np.concatenate([lab, parts])
        c, p = contact_from_hand_points(rec.points, rec.normals, pts, lab, definition)
        contacts.append(c)
        part_maps.append(p)
    hc = HumanContacts(
        object_id=rec.object_id,
        points=np.asarray(rec.points, np.float32),
        normals=np.asarray(rec.normals, np.float32),
        contact=np.stack(contacts),
        part=np.stack(part_maps),
        source=source,
        licence=licence,
        contact_definition=definition.describe(),
        split=split,
        grasp_type=tuple(grasp_type) if grasp_type is not None else None,
        attrs={"object_file": str(object_file)},
    )
    return write_human_contacts(out, hc)
