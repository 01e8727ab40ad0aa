"""The parquet export: layout, row counts, features, values, determinism, sharding, errors."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import h5py
import numpy as np
import pyarrow.parquet as pq
import pytest

from cedex.dataset.columns import contact_columns, features_for, grasp_columns, object_columns
from cedex.errors import InputError

from .fake_results import HANDS, K, N_POINTS, OBJECTS, run_cli

TERMS = ["contact", "erf", "joint_limit", "spf", "srf"]
DOF = {"gripper2": 3, "leap": 16}
PARTS = {"gripper2": 4, "leap": 13}
FEATURES = {"gripper2": ["mujoco", "robustness", "dexgraspbench"], "leap": []}  # what the fake filtered files carry


def _files(root: Path) -> list[str]:
    return sorted(p.relative_to(root).as_posix() for p in root.rglob("*") if p.is_file())


def test_layout_only_parquet_and_card(dataset_dir):
    files = _files(dataset_dir)
    assert "README.md" in files
    assert all(f == "README.md" or f.endswith(".parquet") for f in files)
    for config in [*HANDS, "objects", "contacts"]:
        for split in ("train", "test"):
            assert f"data/{config}/{split}-00000-of-00001.parquet" in files


def test_row_counts_equal_the_hdf5_files(dataset_dir, fake_tree, offline):
    import datasets

    results = fake_tree / "results"
    for hand in HANDS:
        dd = datasets.load_dataset(str(dataset_dir), hand)
        for split in ("train", "test"):
            want = 0
            for oid, s in OBJECTS.items():
                if s == split:
                    with h5py.File(results / "filtered" / hand / f"{oid}.h5", "r") as f:
                        want += f["success"].shape[0]
            assert dd[split].num_rows == want > 0
    objs = datasets.load_dataset(str(dataset_dir), "objects")
    assert {s: objs[s].num_rows for s in objs} == {"train": 1, "test": 1}
    contacts = datasets.load_dataset(str(dataset_dir), "contacts")
    assert {s: contacts[s].num_rows for s in contacts} == {"train": K, "test": K}


def test_features_and_torch_shapes(dataset_dir, offline):
    import datasets
    import torch

    for hand in HANDS:
        ds = datasets.load_dataset(str(dataset_dir), hand, split="train")
        assert ds.features == features_for(grasp_columns(TERMS, FEATURES[hand]), {"D": DOF[hand], "K": 6})
        t = ds.with_format("torch")
        row = t[0]
        assert row["wrist_pos"].shape == (3,) and row["wrist_pos"].dtype == torch.float32
        assert row["wrist_quat_wxyz"].shape == (4,)
        assert row["q"].shape == row["q_after_close"].shape == (DOF[hand],)
        assert row["displacement_m"].shape == (6,)
        assert row["success"].dtype == torch.bool and row["energy"].shape == ()
        assert t[:]["q"].shape == (ds.num_rows, DOF[hand])
    objs = datasets.load_dataset(str(dataset_dir), "objects", split="test")
    assert objs.features == features_for(object_columns(), {"N": N_POINTS})
    o = objs.with_format("torch")[0]
    assert o["points"].shape == o["normals"].shape == (N_POINTS, 3) and o["center"].shape == (3,)
    c = datasets.load_dataset(str(dataset_dir), "contacts", split="train")
    assert c.features == features_for(contact_columns(list(HANDS)),
                                      {"N": N_POINTS, **{f"B_{h}": PARTS[h] for h in HANDS}})
    r = c.with_format("torch")[0]
    assert r["contact"].shape == (N_POINTS,) and r["part"].shape == (N_POINTS, 16)
    for h in HANDS:
        assert r[f"aligned_part_{h}"].shape == (N_POINTS, PARTS[h])


def test_default_config_loads(dataset_dir, offline):
    import datasets

    ds = datasets.load_dataset(str(dataset_dir), split="train")
    assert ds[0]["hand"] == next(iter(HANDS))


def test_values_match_the_hdf5_files(dataset_dir, fake_tree):
    from cedex.io.filtered import read_filtered

    t = pq.read_table(dataset_dir / "data" / "leap" / "test-00000-of-00001.parquet").to_pylist()
    ff = read_filtered(fake_tree / "results" / "filtered" / "leap" / "cylinder_s.h5")
    assert [r["grasp_index"] for r in t] == list(range(ff.count))
    np.testing.assert_array_equal(np.array([r["wrist_pos"] for r in t], np.float32), ff.grasps.wrist_pos)
    np.testing.assert_array_equal(np.array([r["q"] for r in t], np.float32), ff.grasps.q)
    assert [r["success"] for r in t] == ff.success.tolist()
    assert [r["failure_reason"] for r in t] == ff.failure_reason
    disp = np.array([r["displacement_m"] for r in t], np.float64)
    np.testing.assert_array_equal(np.isnan(disp), np.isnan(ff.displacement_m))  # phases not simulated stay NaN
    assert all(r["joint_names"] == ff.grasps.joint_names for r in t)
    assert {r["split"] for r in t} == {"test"} and {r["object_id"] for r in t} == {"cylinder_s"}


def test_same_inputs_same_bytes(dataset_dir, fake_tree, tmp_path):
    out = tmp_path / "again"
    assert run_cli(["dataset", "build", "--results", str(fake_tree / "results"), "--object-list",
                    str(fake_tree / "objects.tsv"), "--out", str(out), "--no-progress"]) == 0
    assert _files(out) == _files(dataset_dir)
    for f in _files(out):
        assert (out / f).read_bytes() == (dataset_dir / f).read_bytes(), f


def test_shards(fake_tree, tmp_path, monkeypatch, offline):
    import datasets

    from cedex.dataset import export

    # leap rows are about 300 bytes: 700-byte shards hold 2 rows, 300-byte row groups 1 row
    monkeypatch.setattr(export, "TARGET_SHARD_BYTES", 700)
    monkeypatch.setattr(export, "TARGET_ROW_GROUP_BYTES", 300)
    out = tmp_path / "sharded"
    export.build_dataset(fake_tree / "results", fake_tree / "objects.tsv", out, hands=["leap"], progress=False)
    shards = sorted(p.name for p in (out / "data" / "leap").iterdir())
    n = len(shards) // 2
    assert n > 1 and shards[0] == f"test-00000-of-{n:05d}.parquet"
    assert sum(pq.ParquetFile(out / "data" / "leap" / s).metadata.num_rows for s in shards) == 12
    assert pq.ParquetFile(out / "data" / "leap" / shards[0]).metadata.num_row_groups >= 1
    ds = datasets.load_dataset(str(out), "leap", split="train")
    assert ds.num_rows == 6 and ds["grasp_index"][:] == list(range(6))
    from cedex.dataset.card import check_card

    assert check_card(out) == []


def test_missing_input_is_named(fake_tree, tmp_path):
    from cedex.dataset.export import build_dataset

    results = tmp_path / "results"
    shutil.copytree(fake_tree / "results", results)
    (results / "filtered" / "leap" / "cube_s.h5").unlink()
    with pytest.raises(InputError, match=r"filtered/leap/cube_s\.h5"):
        build_dataset(results, fake_tree / "objects.tsv", tmp_path / "dataset", progress=False)
    assert not (tmp_path / "dataset").exists()


def test_inconsistent_joints_are_named(fake_tree, tmp_path):
    from cedex.dataset.export import build_dataset
    from cedex.io.h5 import write_attrs

    results = tmp_path / "results"
    shutil.copytree(fake_tree / "results", results)
    path = results / "filtered" / "gripper2" / "cylinder_s.h5"
    with h5py.File(path, "a") as f:
        write_attrs(f, {"joint_names": ["a", "b", "c"]})
    with pytest.raises(InputError, match=r"cylinder_s\.h5.*joint_names"):
        build_dataset(results, fake_tree / "objects.tsv", tmp_path / "dataset", progress=False)


def test_object_without_grasps_is_carried_through(fake_tree, tmp_path, offline):
    """An object where no robot grasp was kept: its empty files give stats that count it and no rows."""
    import datasets

    from cedex.dataset.card import check_card
    from cedex.dataset.export import build_dataset
    from cedex.hands.model import HandModel
    from cedex.io.filtered import read_filtered, write_filtered

    from .fake_results import write_stats

    results = tmp_path / "results"
    shutil.copytree(fake_tree / "results", results)
    model = HandModel.load("leap")
    g = results / "grasps" / "leap" / "cube_s.h5"
    full = read_filtered(results / "filtered" / "leap" / "cube_s.h5").count
    with h5py.File(g, "a") as f:  # what the optimiser writes when it keeps none: every per-grasp dataset 0 rows
        per_grasp = ["wrist_pos", "wrist_quat_wxyz", "q", "energy", "contact_index", "init_index"]
        per_grasp += [f"energy_terms/{t}" for t in f["energy_terms"]]
        for n in per_grasp:
            empty = np.asarray(f[n])[:0]
            del f[n]
            f[n] = empty
    write_filtered(results / "filtered" / "leap" / "cube_s.h5", g, success=np.zeros(0, bool),
                   success_strict=np.zeros(0, bool), displacement_m=np.zeros((0, 6)),
                   q_after_close=np.zeros((0, model.dof)), penetration_m=np.zeros(0), failure_reason=[])
    write_stats(results)
    stats = json.loads((results / "stats" / "leap.json").read_text())
    other = read_filtered(results / "filtered" / "leap" / "cylinder_s.h5")
    assert stats["n_objects"] == 2 and stats["n_grasps"] == other.count
    assert stats["success_rate"] == pytest.approx(other.success.mean())
    out = tmp_path / "dataset"
    build_dataset(results, fake_tree / "objects.tsv", out, progress=False)
    assert check_card(out) == []
    ds = datasets.load_dataset(str(out), "leap")
    assert "train" not in ds or ds["train"].num_rows == 0  # cube_s is the only train object
    assert ds["test"].num_rows == other.count and full > 0


def test_optional_columns_equal_the_filtered_files(dataset_dir, fake_tree):
    """gripper2's files carry MuJoCo's flags and robustness: the columns are those arrays, ``engines_agree*`` the
    equality of the two engines' flags; leap's files do not: the columns are left out."""
    from cedex.io.filtered import read_filtered

    for oid, split in OBJECTS.items():
        t = pq.read_table(dataset_dir / "data" / "gripper2" / f"{split}-00000-of-00001.parquet").to_pydict()
        ff = read_filtered(fake_tree / "results" / "filtered" / "gripper2" / f"{oid}.h5")
        mj, mj_strict = ff.extras["mujoco/success"], ff.extras["mujoco/success_strict"]
        assert t["success_mujoco"] == mj.tolist() and t["success_strict_mujoco"] == mj_strict.tolist()
        assert t["engines_agree"] == (ff.success == mj).tolist()
        assert t["engines_agree_strict"] == (ff.success_strict == mj_strict).tolist()
        assert 0 < sum(t["engines_agree"]) < len(mj)  # both cases occur: the test can tell equality from a constant
        r = np.array(t["robustness"], np.float64)
        np.testing.assert_array_equal(r, ff.extras["robustness"].astype(np.float64))  # NaN where it failed
        assert np.all(np.isnan(r) == ~ff.success) and np.all((r[ff.success] >= 0) & (r[ff.success] <= 1))
        assert t["success_dexgraspbench"] == ff.extras["dexgraspbench/success"].tolist()
    leap = pq.read_schema(dataset_dir / "data" / "leap" / "train-00000-of-00001.parquet").names
    assert not {"success_mujoco", "engines_agree", "robustness", "success_dexgraspbench"} & set(leap)


def test_agreement_uses_pybullets_flag_under_another_success_rule(fake_tree, tmp_path):
    """With ``success_rule: mujoco`` the contract's ``success`` is MuJoCo's; ``engines_agree`` still compares
    pybullet's (``pybullet/success``) with MuJoCo's."""
    from cedex.dataset.columns import optional_grasp_values
    from cedex.io.filtered import read_filtered

    path = tmp_path / "f.h5"
    shutil.copy(fake_tree / "results" / "filtered" / "gripper2" / "cube_s.h5", path)
    with h5py.File(path, "a") as f:
        pb, mj = np.asarray(f["success"]), np.asarray(f["mujoco/success"])
        del f["success"]
        f["success"] = mj
        f["pybullet/success"] = pb
    cols = optional_grasp_values(read_filtered(path))
    assert cols["engines_agree"].tolist() == (pb == mj).tolist() and cols["success_mujoco"].tolist() == mj.tolist()


def test_mixed_optional_results_are_named(fake_tree, tmp_path):
    """A hand whose files differ in the optional groups cannot have one schema: the odd file is named."""
    from cedex.dataset.export import build_dataset

    results = tmp_path / "results"
    shutil.copytree(fake_tree / "results", results)
    with h5py.File(results / "filtered" / "gripper2" / "cylinder_s.h5", "a") as f:
        del f["robustness"]
    with pytest.raises(InputError, match=r"cylinder_s\.h5.*features.*robustness"):
        build_dataset(results, fake_tree / "objects.tsv", tmp_path / "dataset", progress=False)


def test_stats_stage_reports_the_engines_and_robustness(fake_tree):
    """``results/stats/{hand}.json``: MuJoCo's rates, the agreement and the robustness label, pooled over the
    files that have them (gripper2's), recounted here; absent for leap."""
    from cedex.io.filtered import read_filtered

    files = [read_filtered(fake_tree / "results" / "filtered" / "gripper2" / f"{o}.h5") for o in OBJECTS]
    stats = json.loads((fake_tree / "results" / "stats" / "gripper2.json").read_text())
    pb = np.concatenate([f.success for f in files])
    mj = np.concatenate([f.extras["mujoco/success"] for f in files])
    pb_s = np.concatenate([f.success_strict for f in files])
    mj_s = np.concatenate([f.extras["mujoco/success_strict"] for f in files])
    e = stats["engines"]
    assert e["files"] == 2 and e["n_grasps"] == len(pb)
    assert e["mujoco_success_rate"] == pytest.approx(mj.mean()) and e["agreement"] == pytest.approx((pb == mj).mean())
    assert e["pybullet_success_rate_strict"] == pytest.approx(pb_s.mean())
    assert e["agreement_strict"] == pytest.approx((pb_s == mj_s).mean())
    # disagreements by the failing engine's reason: the counts add up to the grasps held in one engine only
    mj_why = np.concatenate([f.extras["mujoco/failure_reason"] for f in files]).astype(str)
    pb_why = np.concatenate([f.failure_reason for f in files]).astype(str)
    d = e["disagreements"]
    assert sum(d["held_in_pybullet_only"].values()) == int((pb & ~mj).sum()) > 0
    assert sum(d["held_in_mujoco_only"].values()) == int((mj & ~pb).sum()) > 0
    assert d["held_in_pybullet_only"].get("no_contact", 0) == int((pb & ~mj & (mj_why == "no_contact")).sum())
    assert set(d["held_in_mujoco_only"]) == set(pb_why[mj & ~pb])
    assert sum(e["disagreements_strict"]["held_in_mujoco_only"].values()) == int((mj_s & ~pb_s).sum())
    dgb = np.concatenate([f.extras["dexgraspbench/success"] for f in files])
    assert stats["dexgraspbench"]["n_grasps"] == len(dgb) and stats["dexgraspbench"]["success_rate"] == pytest.approx(dgb.mean())
    assert stats["dexgraspbench"]["agreement_with_six_direction"] == pytest.approx((dgb == pb).mean())
    r = np.concatenate([f.extras["robustness"] for f in files]).astype(np.float64)
    assert stats["robustness"]["measured"] == int(pb.sum()) == np.isfinite(r).sum()
    assert stats["robustness"]["mean"] == pytest.approx(np.nanmean(r))
    leap = json.loads((fake_tree / "results" / "stats" / "leap.json").read_text())
    assert "engines" not in leap and "robustness" not in leap and "dexgraspbench" not in leap
