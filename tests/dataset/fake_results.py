"""A tiny results tree for the dataset, audit and notebook tests.

Two hands (the test hand ``tests/hand_specs/gripper2.yaml`` and the built-in
``leap``) x two objects (``cube_s`` in train, ``cylinder_s`` in test). Object files
come from the real ingest; contact maps are smooth synthetic maps; grasps and
filtered files are written by the real writers (:mod:`cedex.io.grasps`,
:mod:`cedex.io.filtered`) with synthetic poses and outcomes and the real aligned
maps; ``gripper2``'s filtered files carry a ``trajectory/`` group, ``leap``'s not. ``results/stats/`` is written by the stats stage (:mod:`cedex.stats`).

Built once per test session (:func:`fake_results`), in a session temp folder.
"""

from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace

import h5py
import numpy as np

REPO = Path(__file__).resolve().parents[2]
GRIPPER2 = REPO / "tests" / "hand_specs" / "gripper2.yaml"
HANDS = {"gripper2": str(GRIPPER2), "leap": "leap"}
OBJECTS = {"cube_s": "train", "cylinder_s": "test"}
K, TOP_K, M, ITERS, T = 2, 3, 4, 12, 9
N_POINTS = 256

_CACHE: dict[str, Path] = {}


def hand_spec(hand: str) -> str:
    return HANDS[hand]


def write_object_list(path: Path) -> Path:
    lines = ["object_id\tpath\tunit\tsplit"]
    lines += [f"{o}\tbuiltin:{o}\tm\t{s}" for o, s in OBJECTS.items()]
    path.write_text("\n".join(lines) + "\n")
    return path


def _contacts(points: np.ndarray, rng: np.random.Generator):
    from cedex.human_parts import HUMAN_PARTS

    N = len(points)
    contact = np.zeros((K, N), np.float32)
    part = np.zeros((K, N, len(HUMAN_PARTS)), np.float32)
    for k in range(K):
        centres = points[rng.choice(N, 3, replace=False)]
        d = np.linalg.norm(points[:, None] - centres[None], axis=-1)  # (N, 3)
        contact[k] = np.exp(-(d.min(1) / 0.01) ** 2)
        labels = np.array([0, 1 + 3 * k, 5 + k])[d.argmin(1)]  # palm, a thumb and an index segment
        part[k, np.arange(N), labels] = 1.0
    return contact, part


def _grasps(model, points: np.ndarray, rng: np.random.Generator):
    from cedex.rotations import matrix_to_quat_wxyz_np

    G = K * TOP_K
    lo, hi = np.asarray(model.limits_np[0]), np.asarray(model.limits_np[1])

    def poses(n):
        pos, quat = [], []
        for _ in range(n):
            d = rng.normal(size=3)
            d /= np.linalg.norm(d)
            z = -d  # the palm approaches the object along its local +z
            x = np.cross(z, [0.0, 0.0, 1.0] if abs(z[2]) < 0.9 else [1.0, 0.0, 0.0])
            x /= np.linalg.norm(x)
            rot = np.stack([x, np.cross(z, x), z], axis=1)
            pos.append(d * 0.06)
            quat.append(matrix_to_quat_wxyz_np(rot))
        return np.array(pos), np.array(quat)

    wp, wq = poses(G)
    ip, iq = poses(M)
    q = lo + (hi - lo) * rng.uniform(0.2, 0.6, size=(G, model.dof))
    hist = np.linspace(1.0, 0.1, ITERS)[:, None] * (1 + rng.random((1, K)))
    return SimpleNamespace(
        wrist_pos=wp, wrist_quat_wxyz=wq, q=q, energy=rng.random(G),
        energy_terms={t: rng.random(G) for t in ("contact", "spf", "erf", "srf", "joint_limit")},
        contact_index=np.repeat(np.arange(K), TOP_K), init_index=np.tile(np.arange(TOP_K), K),
        init_wrist_pos=ip, init_wrist_quat_wxyz=iq, init_q=lo + (hi - lo) * rng.random((M, model.dof)) * 0.1,
        energy_history=hist, energy_history_min=hist * 0.5, all_energy=rng.random((K, M)),
    )


def write_filtered(grasps_path: Path, out: Path, rng: np.random.Generator, trajectory: bool) -> Path:
    """A filtered file through the physics test's writer (:func:`cedex.io.filtered.write_filtered`):
    every third grasp fails in its first phase (later phases NaN, as with ``stop_on_failure``). With
    ``trajectory`` (gripper2) also MuJoCo's flags (``mujoco/``, disagreeing on some grasps of each
    profile), ``robustness`` (NaN on the grasps that fail) and DexGraspBench's flag (``dexgraspbench/success``)."""
    from cedex.io.filtered import write_filtered as write
    from cedex.sim.robustness import RobustnessConfig

    with h5py.File(grasps_path, "r") as src:
        G, D = src["q"].shape
        q = np.asarray(src["q"])
    success = np.arange(G) % 3 != 1
    disp = rng.uniform(0.0, 0.015, (G, 6))
    disp[~success, 0] = 0.15
    disp[~success, 1:] = np.nan
    extras = {"close_displacement_m": rng.uniform(0, 0.003, G).astype(np.float32),
              "strict/displacement_m": (disp * 1.5).astype(np.float32)}
    strict = success & (np.arange(G) % 2 == 0)
    if trajectory:
        extras["trajectory/time_s"] = np.linspace(0.0, 7.0, T)
        extras["trajectory/object_pos"] = np.cumsum(rng.normal(scale=0.002, size=(G, T, 3)), axis=1)
        own = np.random.default_rng(len(out.stem))  # its own draws: the other files' numbers stay as they were
        extras["mujoco/success"] = success ^ (own.random(G) < 0.4)
        extras["mujoco/success_strict"] = strict ^ (own.random(G) < 0.4)
        extras["strict/failure_reason"] = np.where(strict, "ok", "force_-x")
        extras["mujoco/failure_reason"] = np.where(extras["mujoco/success"], "ok", np.where(own.random(G) < 0.5,
                                                                                           "no_contact", "force_+x"))
        extras["mujoco/strict_failure_reason"] = np.where(extras["mujoco/success_strict"], "ok", "force_+z")
        extras["robustness"] = np.where(success, own.integers(0, 5, G) / 4, np.nan).astype(np.float32)
        extras["dexgraspbench/success"] = success & (own.random(G) < 0.7)
    return write(
        out, grasps_path, success=success, success_strict=strict,
        displacement_m=disp, q_after_close=q + 0.05, penetration_m=rng.uniform(0, 0.002, G),
        failure_reason=["" if s else "displaced +x" for s in success], extras=extras,
        attrs={"filter_hand": grasps_path.parent.name, "filter_object_id": grasps_path.stem,
               "directions": ["+x", "-x", "+y", "-y", "+z", "-z"], "displacement_threshold": 0.02,
               "contact_distance": 0.005, "failure_reasons": ["", "displaced +x", "penetration"],
               "sim_config": '{"friction": 3.0, "force_fraction": 0.5, "time_step": 0.01}', "sim_engine": "fake",
               **({"robustness_config": json.dumps(RobustnessConfig(perturbations=4).to_dict())} if trajectory else {})},
    )


def write_stats(results: Path) -> None:
    """``results/stats/``: the stats stage's hand files, summary and plots (:mod:`cedex.stats`)."""
    from cedex.stats.hand import write_hand_stats
    from cedex.stats.summary import write_summary

    stats = results / "stats"
    paths = []
    for hand in HANDS:
        files = sorted((results / "filtered" / hand).glob("*.h5"))
        paths.append(stats / f"{hand}.json")
        write_hand_stats(hand, files, paths[-1])
    write_summary(paths, stats / "summary.json", plots_dir=stats)


def build(root: Path) -> Path:
    """Write the whole tree under ``root`` (``root/results``, ``root/objects.tsv``)."""
    import torch

    from cedex.hands.model import HandModel
    from cedex.io.contacts import ContactMaps, write_contacts
    from cedex.io.grasps import write_grasps
    from cedex.objects.prepare import IngestConfig, prepare_object
    from cedex.objects.record import ObjectRecord
    from cedex.optimize.run import aligned_maps

    results = root / "results"
    write_object_list(root / "objects.tsv")
    rng = np.random.default_rng(0)
    for oid in OBJECTS:
        path = results / "objects" / f"{oid}.h5"
        prepare_object(f"builtin:{oid}", path, object_id=oid,
                       config=IngestConfig(sdf_resolution=24, n_points=N_POINTS, oversample=4))
        rec = ObjectRecord.load(path)
        contact, part = _contacts(rec.points, rng)
        write_contacts(results / "contacts" / f"{oid}.h5", ContactMaps(contact, part))
        for hand, spec in HANDS.items():
            model = HandModel.load(spec)
            aligned = aligned_maps(model, torch.as_tensor(rec.points, dtype=torch.float64), contact, part, "aligned")
            gpath = results / "grasps" / hand / f"{oid}.h5"
            write_grasps(gpath, _grasps(model, rec.points, rng), hand=hand, object_id=oid,
                         joint_names=model.joint_names, part_names=model.part_names,
                         aligned_contact=np.stack([m.contact.numpy() for m in aligned]),
                         aligned_part=np.stack([m.part.numpy() for m in aligned]),
                         config={"n_init": M, "top_k": TOP_K, "iterations": ITERS}, seed=0)
            write_filtered(gpath, results / "filtered" / hand / f"{oid}.h5", rng, trajectory=hand == "gripper2")
    write_stats(results)
    return root


def fake_results(tmp_path_factory) -> Path:
    """The session's tree (built on first use): returns the folder holding ``results/`` and ``objects.tsv``."""
    if "root" not in _CACHE:
        _CACHE["root"] = build(tmp_path_factory.mktemp("fake_tree"))
    return _CACHE["root"]


def built_dataset(tmp_path_factory) -> Path:
    """``results/dataset`` of the session's tree, built once through ``cedex dataset build``."""
    if "dataset" not in _CACHE:
        root = fake_results(tmp_path_factory)
        rc = run_cli(["dataset", "build", "--results", str(root / "results"), "--object-list", str(root / "objects.tsv"),
                      "--no-progress"])
        assert rc == 0
        _CACHE["dataset"] = root / "results" / "dataset"
    return _CACHE["dataset"]


def run_cli(argv: list[str]) -> int:
    """Run a ``cedex`` sub-command of the dataset, card or audit groups the way ``cedex.cli.main`` does
    (their ``register`` on a parser, ``CedexError`` -> exit 1), without importing the other groups."""
    import argparse
    import importlib

    from cedex.errors import CedexError

    parser = argparse.ArgumentParser(prog="cedex")
    sub = parser.add_subparsers(dest="group", required=True)
    for mod in ("cedex.dataset.cli", "cedex.audit.cli"):
        importlib.import_module(mod).register(sub)
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except CedexError as e:
        import sys

        print(f"error: {e}", file=sys.stderr)
        return 1
