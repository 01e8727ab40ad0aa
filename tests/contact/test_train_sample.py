"""``cedex contact train`` / ``sample`` / ``evaluate`` end to end on the constructed data set."""

from __future__ import annotations

import hashlib
import json

import h5py
import numpy as np
import pytest
import torch

from cedex.cli import main
from cedex.contact import checkpoint as ckpt_mod
from cedex.contact.checkpoint import load_checkpoint
from cedex.contact.config import ContactConfig
from cedex.contact.data import data_hash, expand_data_args
from cedex.contact.evaluate import mean_pairwise_l1, part_coherence
from cedex.contact.sample import sample_to_file
from cedex.errors import InputError
from cedex.io.contacts import read_contacts
from cedex.digest import file_sha256

from .conftest import N_POINTS, PRIMITIVES, TRAIN_STEPS


def test_train_writes_checkpoint_log_curves_and_beats_baseline(trained, dataset_dir):
    out, rc = trained
    assert rc == 0
    for suffix in (".log", ".losses.png", ".eval.json"):
        assert out.with_suffix("").with_name(out.stem + suffix).is_file()
    assert out.with_name("tiny.losses.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "held-out step" in out.with_name("tiny.log").read_text()
    ck = load_checkpoint(out)
    files = expand_data_args([dataset_dir])
    assert ck.data_hash == data_hash(file_sha256(f) for f in files)
    assert {d["object_id"] for d in ck.data_files if d["role"] == "heldout"} == {"syn_sphere_s", "syn_cylinder_s"}
    assert ck.config.model.n_points == N_POINTS and ck.stats["steps"] == TRAIN_STEPS
    train_rows = [h for h in ck.history if h["kind"] == "train"]
    first, last = np.mean([h["loss"] for h in train_rows[:3]]), np.mean([h["loss"] for h in train_rows[-3:]])
    assert last < 0.8 * first, (first, last)
    ev = ck.evaluation
    assert ev["held_out"] and set(ev["objects"]) == {"syn_sphere_s", "syn_cylinder_s"}
    # reconstruction of held-out maps at least 30 % below the constant-mean baseline
    assert ev["improvement"] >= 0.30, (ev["recon_l1"], ev["baseline_l1"])
    assert ev["improvement_rotated"] >= 0.25  # the maps are invariant; so is the model, nearly
    report = json.loads(out.with_name("tiny.eval.json").read_text())
    assert report["data_hash"] == ck.data_hash


def test_samples_differ_and_parts_are_coherent(trained, object_file, tmp_path):
    out, _ = trained
    res = sample_to_file(object_file, tmp_path / "contacts" / "{object}.h5", out, k=16, seed=3)
    assert res.name == f"{PRIMITIVES[-1].object_id}.h5"
    maps = read_contacts(res, n_points=N_POINTS)
    assert maps.contact.shape == (16, N_POINTS) and maps.part.shape == (16, N_POINTS, 16)
    np.testing.assert_allclose(maps.part.sum(-1), 1.0, atol=1e-5)
    assert mean_pairwise_l1(maps.contact) > 0.05
    with h5py.File(object_file) as f:
        pts = np.asarray(f["points"])
    coh = part_coherence(pts, maps.contact, maps.part)
    assert coh["pairs"] > 0 and coh["mean_fraction"] >= 0.8, coh
    ck = load_checkpoint(out)
    assert ck.evaluation["diversity"] > 0.05
    assert ck.evaluation["sample_coherence"] >= 0.8


def test_sampling_is_deterministic(trained, object_file, tmp_path):
    out, _ = trained
    args = ["contact", "sample", "--checkpoint", str(out), "--object", str(object_file), "-k", "8"]
    assert main(args + ["--out", str(tmp_path / "a.h5"), "--seed", "7"]) == 0
    assert main(args + ["--out", str(tmp_path / "b.h5"), "--seed", "7"]) == 0
    assert main(args + ["--out", str(tmp_path / "c.h5"), "--seed", "8"]) == 0
    digest = lambda p: hashlib.sha256(p.read_bytes()).hexdigest()  # noqa: E731
    assert digest(tmp_path / "a.h5") == digest(tmp_path / "b.h5")
    assert digest(tmp_path / "a.h5") != digest(tmp_path / "c.h5")
    with h5py.File(tmp_path / "a.h5") as f:
        assert f.attrs["model_hash"] == load_checkpoint(out).model_hash
        assert int(f.attrs["seed"]) == 7


def test_object_file_without_normals(trained, object_file, tmp_path, capsys):
    out, _ = trained
    with h5py.File(object_file, "a") as f:
        del f["normals"]
    with pytest.raises(InputError, match=rf"{object_file.name}: field 'normals': expected a dataset of shape \({N_POINTS}, 3\).*got missing"):
        sample_to_file(object_file, tmp_path / "x.h5", out)
    assert main(["contact", "sample", "--checkpoint", str(out), "--object", str(object_file), "--out", str(tmp_path / "x.h5")]) == 1
    assert "field 'normals'" in capsys.readouterr().err
    assert not (tmp_path / "x.h5").exists()


def test_checkpoint_built_for_another_configuration(trained, object_file, tmp_path):
    out, _ = trained
    # an object with another N than the checkpoint's
    with h5py.File(object_file) as f:
        pts, nrm = np.asarray(f["points"]), np.asarray(f["normals"])
    other = tmp_path / "other_n.h5"
    with h5py.File(other, "w") as f:
        f["points"] = pts[:256]
        f["normals"] = nrm[:256]
    with pytest.raises(InputError, match=rf"other_n.h5: field 'points': expected N = {N_POINTS} points \(checkpoint .* was built for N = {N_POINTS}\), got 256"):
        sample_to_file(other, tmp_path / "x.h5", out)
    # a configuration asking for another model
    with pytest.raises(InputError, match=r"field 'model.n_points': expected a checkpoint built for model.n_points = 2048 .*another configuration, got 512"):
        load_checkpoint(out, expect=ContactConfig())
    # a checkpoint whose model hash is not this code's for its settings
    ck = torch.load(out, weights_only=True)
    ck["config"]["model"]["latent_contact"] = 4
    bad = tmp_path / "edited.pt"
    torch.save(ck, bad)
    with pytest.raises(InputError, match=r"edited.pt: field 'model_hash': expected [0-9a-f]{64} .*another model version or configuration"):
        load_checkpoint(bad)
    # a checkpoint built for another part set
    ck = torch.load(out, weights_only=True)
    ck["config"]["model"]["part_names"] = ck["config"]["model"]["part_names"][:6]
    torch.save(ck, bad)
    with pytest.raises(InputError, match=r"field 'model.part_names': expected the 16 human parts .*another part set, got 6 parts"):
        load_checkpoint(bad)
    # not a checkpoint at all
    junk = tmp_path / "junk.pt"
    torch.save({"weights": torch.zeros(2)}, junk)
    with pytest.raises(InputError, match=r"junk.pt: field 'format': expected 'cedex.contact.cvae'"):
        load_checkpoint(junk)
    junk.write_bytes(b"not a zip")
    with pytest.raises(InputError, match=r"junk.pt: expected a contact CVAE checkpoint .*unreadable"):
        load_checkpoint(junk)


def test_no_shipped_checkpoint_is_said_clearly(monkeypatch, tmp_path, object_file):
    monkeypatch.setattr(ckpt_mod, "DEFAULT_CHECKPOINT", tmp_path / "default.pt")
    with pytest.raises(InputError, match=r"default.pt: expected the shipped contact CVAE checkpoint, but none ships yet: "
                                         r"train one with `cedex contact train --data results/human_contacts"):
        sample_to_file(object_file, tmp_path / "x.h5")


def test_training_data_of_another_n(dataset_dir, tmp_path, capsys):
    from cedex.contact.train import train

    with pytest.raises(InputError, match=r"syn_\w+.h5: field 'points': expected N = 2048 points, got 512"):
        train([dataset_dir], tmp_path / "x.pt", steps=1, progress=False)
    assert main(["contact", "train", "--data", str(dataset_dir), "--out", str(tmp_path / "x.pt"), "--steps", "1", "--no-progress"]) == 1
    assert "expected N = 2048 points, got 512" in capsys.readouterr().err
    assert not (tmp_path / "x.pt").exists()


def test_evaluate_and_info_commands(trained, dataset_dir, tmp_path, capsys):
    out, _ = trained
    rep = tmp_path / "rep.json"
    assert main(["contact", "evaluate", "--checkpoint", str(out), "--data", str(dataset_dir / "syn_sphere_s.h5"),
                 "-k", "4", "--json", str(rep), "--threads", "1"]) == 0
    r = json.loads(rep.read_text())
    assert r["objects"] == ["syn_sphere_s"] and r["samples_per_object"] == 4 and "acceptance" in r
    capsys.readouterr()
    assert main(["contact", "info", "--checkpoint", str(out), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["model_hash"] == load_checkpoint(out).model_hash and info["config"]["model"]["n_points"] == N_POINTS


def test_metrics_on_known_maps():
    a = np.zeros((3, 10))
    a[1, :5] = 1.0
    a[2, :] = 0.5
    # pairs: (0,1) 0.5, (0,2) 0.5, (1,2) 0.5
    assert mean_pairwise_l1(a) == pytest.approx(0.5)
    pts = np.zeros((10, 3))
    pts[:, 0] = np.r_[np.zeros(8), 0.1, 0.1]  # 8 points together, 2 far away
    contact = np.ones((1, 10))
    part = np.zeros((1, 10), dtype=int)
    coh = part_coherence(pts, contact, part, radius=0.03)
    assert coh["mean_fraction"] == pytest.approx(0.8) and coh["per_part"] == {"palm": pytest.approx(0.8)}
    part[0, 8:] = 1
    assert part_coherence(pts, contact, part, min_points=2)["mean_fraction"] == pytest.approx(1.0)


def test_checkpoint_with_retired_training_settings_still_loads(trained, tmp_path):
    out, _ = trained
    ck = torch.load(out, weights_only=True)
    ck["config"]["train"]["dtype"] = "float32"  # a setting an older CEDex had
    old = tmp_path / "old.pt"
    torch.save(ck, old)
    assert load_checkpoint(old).model_hash == load_checkpoint(out).model_hash
    ck["config"]["model"]["dtype"] = "float32"  # but the model section is strict
    torch.save(ck, old)
    with pytest.raises(InputError, match="field 'contact.model.dtype'"):
        load_checkpoint(old)


def test_same_data_and_seed_give_the_same_checkpoint_bytes(trained, dataset_dir, tiny_config_file, tmp_path):
    """No wall time, thread count, host or temporary name in the checkpoint or its report: a second
    training under another name and thread count writes the same bytes (timings go to the log)."""
    import json

    from cedex.cli import main

    first, rc = trained
    assert rc == 0
    out = tmp_path / "again" / "other_name.pt"
    threads = torch.get_num_threads()
    try:
        assert main(["contact", "train", "--data", str(dataset_dir), "--out", str(out), "--config",
                     str(tiny_config_file), "--steps", str(TRAIN_STEPS), "--threads", "1", "--no-progress"]) == 0
    finally:
        torch.set_num_threads(threads)
    assert out.read_bytes() == first.read_bytes()
    assert out.with_suffix(".eval.json").read_bytes() == first.with_suffix(".eval.json").read_bytes()
    stats = json.loads(out.with_suffix(".eval.json").read_text())["stats"]
    assert not {"seconds", "steps_per_s", "threads", "machine", "torch"} & set(stats)
    assert "steps/s" in out.with_suffix(".log").read_text()  # the timing is in the log


def test_the_opposed_rule_puts_opposed_maps_first_and_is_deterministic(trained, object_file):
    """SampleConfig.opposed: the kept maps are the opposed ones of the draws, in draw order, then
    the first unopposed ones; the same generator seed gives the same maps."""
    from cedex.contact.config import SampleConfig
    from cedex.contact.evaluate import opposed_maps, sample_object
    from cedex.contact.sample import read_object_points
    from cedex.seeding import torch_generator

    out, _ = trained
    model = load_checkpoint(out).model
    _, pts, nrm = read_object_points(object_file)
    pts, nrm = torch.as_tensor(pts), torch.as_tensor(nrm)
    rule = SampleConfig(opposed=True, max_rounds=3, min_points=1)
    a = sample_object(model, pts, nrm, 6, torch_generator(1, "r"), rule=rule)
    b = sample_object(model, pts, nrm, 6, torch_generator(1, "r"), rule=rule)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
    # the same three rounds of plain draws, selected by hand
    g = torch_generator(1, "r")
    rounds = [sample_object(model, pts, nrm, 6, g) for _ in range(3)]
    cs = np.concatenate([r[0] for r in rounds])
    ps = np.concatenate([r[1] for r in rounds])
    ok = opposed_maps(pts.numpy(), cs, ps, 0.5, 1, 90.0)
    assert 0 < ok.sum() < len(ok)  # the tiny model's draws are a mix: the rule has something to do
    n_first = 6 if ok[:6].sum() == 6 else (12 if ok[:12].sum() >= 6 else 18)  # rounds drawn before k opposed
    ok_n = opposed_maps(pts.numpy(), cs[:n_first], ps[:n_first], 0.5, 1, 90.0)
    want = np.concatenate([np.flatnonzero(ok_n), np.flatnonzero(~ok_n)])[:6]
    np.testing.assert_array_equal(a[0], cs[want])
    assert opposed_maps(pts.numpy(), a[0], a[1], 0.5, 1, 90.0).sum() == min(6, int(ok_n.sum()))
