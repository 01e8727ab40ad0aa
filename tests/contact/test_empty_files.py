"""A human contact file of 0 maps (no grasp held) is carried through training, and counted."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
import torch

from cedex.contact.checkpoint import load_checkpoint
from cedex.contact.data import expand_data_args, load_objects
from cedex.errors import InputError
from cedex.io.human_contacts import read_human_contacts, write_human_contacts

from .conftest import N_POINTS


def _empty_copy(src, out, object_id):
    from dataclasses import replace

    hc = read_human_contacts(src)
    empty = replace(hc, object_id=object_id, contact=np.zeros((0, hc.n_points), np.float32),
                    part=np.zeros((0, hc.n_points), np.int64), grasp_type=None, path=None)
    return write_human_contacts(out, empty)


def test_empty_file_round_trips_and_is_skipped(dataset_dir, tmp_path, tiny_config):
    files = sorted(dataset_dir.glob("*.h5"))
    _empty_copy(files[0], tmp_path / "nothing_held.h5", "nothing_held")
    hc = read_human_contacts(tmp_path / "nothing_held.h5", n_points=N_POINTS)
    assert hc.n_maps == 0 and hc.contact.shape == (0, N_POINTS)
    for f in files:
        shutil.copy(f, tmp_path / f.name)
    objs, empty = load_objects(expand_data_args([tmp_path]), tiny_config.model)
    assert empty == ["nothing_held"]
    assert sorted(o.object_id for o in objs) == sorted(read_human_contacts(f).object_id for f in files)
    assert all(o.n_maps > 0 for o in objs)
    # the workflow passes the human-synthesis shards' manifests: their .h5 files, not their reports
    from cedex.io.manifest import write_manifest

    report = tmp_path / "report.json"
    report.write_text("{}")
    m = tmp_path / "shards" / "human_contacts" / "s00000.json"
    write_manifest(m, [*(str(tmp_path / f.name) for f in files), str(report)], stage="human_contacts", shard="s00000")
    assert expand_data_args([m]) == sorted(tmp_path / f.name for f in files)


def test_training_counts_objects_without_maps(dataset_dir, tmp_path, tiny_config_file):
    from cedex.cli import main

    data = tmp_path / "data"
    data.mkdir()
    for f in sorted(dataset_dir.glob("*.h5")):
        shutil.copy(f, data / f.name)
    _empty_copy(next(iter(sorted(dataset_dir.glob("*.h5")))), data / "nothing_held.h5", "nothing_held")
    out = tmp_path / "m.pt"
    threads = torch.get_num_threads()
    try:
        rc = main(["contact", "train", "--data", str(data), "--out", str(out), "--config", str(tiny_config_file),
                   "--steps", "3", "--threads", "1", "--no-progress"])
    finally:
        torch.set_num_threads(threads)
    assert rc == 0
    ck = load_checkpoint(out)
    assert ck.stats["objects_without_maps"] == ["nothing_held"]
    assert "nothing_held" not in {d["object_id"] for d in ck.data_files}


def test_training_on_only_empty_files_is_refused(dataset_dir, tmp_path, tiny_config):
    from cedex.contact.train import train

    src = next(iter(sorted(dataset_dir.glob("*.h5"))))
    _empty_copy(src, tmp_path / "a.h5", "a")
    with pytest.raises(InputError, match="all without maps"):
        train([tmp_path], tmp_path / "m.pt", tiny_config, steps=1, progress=False)
