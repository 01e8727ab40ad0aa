"""`snakemake paper_tables`: the tables' jobs are the workflow's optimize and filter rules, one set
per setting under results/paper/{setting}/ (dry runs and touched files: seconds, no optimiser runs)."""

from __future__ import annotations

import re
from pathlib import Path

import yaml

from cedex.io.manifest import write_manifest
from cedex.layout import ResultsLayout
from cedex.paper.config import SETTINGS, TABLE1_SETTINGS

from .conftest import job_counts, make_workdir, snakemake

OBJECTS = ["cube_s", "sphere_s"]  # the tiny list's cube_s (test) and sphere_s (train): by id
HANDS = ["barrett", "allegro"]
ABLATION_HANDS = ["allegro"]
# a shard job's declared output, its manifest: results/[paper/{setting}/]shards/{grasps|filtered}/{hand}/{shard}.json
SHARD_JOB = re.compile(r"output: results/(?:paper/(\w+)/)?shards/(grasps|filtered)/([a-z0-9]+)/(s\d{5})\.json$", re.M)
STAGE = {"grasps": "optimize", "filtered": "filter"}


def _workdir(tmp_path: Path, **paper) -> Path:
    """The tiny config, two objects and two hands for the tables; a checkpoint file instead of training."""
    wd = make_workdir(tmp_path / "wd")
    cfg = yaml.safe_load((wd / "config" / "tiny.yaml").read_text())
    cfg["contact"]["checkpoint"] = "ck.pt"
    (wd / "ck.pt").write_bytes(b"a stand-in: no job reads it in these tests")
    cfg["paper"] = {"objects": OBJECTS, "ablation_hands": ABLATION_HANDS, "timing": {"hands": ["allegro"]}, **paper}
    (wd / "config" / "tiny.yaml").write_text(yaml.safe_dump(cfg))
    return wd


def _shard_jobs(dry_run: str) -> set[tuple[str, str, str | None]]:
    """(stage, hand, setting) of the optimize / filter jobs a dry run lists (setting None: the default run's)."""
    out = set()
    for m in SHARD_JOB.finditer(dry_run):
        assert m[4] == "s00000", m[0]  # the two objects are one shard (shard_size 2)
        out.add((STAGE[m[2]], m[3], m[1]))
    return out


def _expected(settings) -> set[tuple[str, str, str]]:
    return {(stage, h, s) for s in settings for h in (HANDS if s in TABLE1_SETTINGS else ABLATION_HANDS)
            for stage in ("optimize", "filter")}


def test_dry_run_lists_each_setting_jobs(tmp_path):
    wd = _workdir(tmp_path)
    out = snakemake(wd, "-n", "-p", "paper_tables").stdout
    counts = job_counts(out)
    assert _shard_jobs(out) == _expected(SETTINGS)  # no job of the default run's layout
    assert counts["optimize_paper"] == counts["filter_paper"] == len(_expected(SETTINGS)) // 2
    assert counts["paper_stage_config"] == len(SETTINGS) and counts["paper_timing"] == 1
    assert counts["paper_tables"] == 1 and counts["stage_config"] == 1  # sim.yaml, shared
    # objects and contact maps are the run's, shared by every setting
    assert counts["prepare_objects"] == 2
    assert "train_contact" not in counts
    assert ("--config results/paper/agnostic/config/optimize.yaml" in out
            and "--out results/paper/agnostic/grasps/allegro/cube_s.h5 results/paper/agnostic/grasps/allegro/sphere_s.h5"
            in out)
    assert "--contacts results/contacts/cube_s.h5 results/contacts/sphere_s.h5" in out
    assert "python -m cedex.paper.timing --hand allegro" in out


def _touch_finished_run(wd: Path) -> None:
    """A results folder in which every job of paper_tables is finished: the settings files written by
    their rule (so Snakemake records their params), every other output an empty file marked up to date."""
    L = ResultsLayout("results")
    manifests = set(re.findall(r"output: (results/\S*shards/\S+\.json)$", snakemake(wd, "-n", "paper_tables").stdout, re.M))
    assert len(manifests) == 2 * 2 + len(_expected(SETTINGS)), manifests  # objects, contacts (2 shards); grasps, filtered
    snakemake(wd, "--cores", "1", L.stage_config("sim"), *(L.stage_config("optimize", s) for s in SETTINGS))
    files = [f(o) for o in ("cube_s", "cylinder_s", "sphere_s") for f in (L.object_file, L.contact_file)]
    for s in SETTINGS:
        for h in HANDS if s in TABLE1_SETTINGS else ABLATION_HANDS:
            files += [f(h, o, s) for o in OBJECTS for f in (L.grasps_file, L.filtered_file)]
    # the target's benchmark file counts as one of its outputs
    files += [L.timing_file("allegro"), *L.tables_files().values(), L.benchmark_file("paper_tables", "tables")]
    for f in files:
        (wd / f).parent.mkdir(parents=True, exist_ok=True)
        (wd / f).write_bytes(b"")
    for m in manifests:  # a shard job's output is its manifest, which must hold (cedex.io.manifest)
        write_manifest(wd / m, [], stage=Path(m).parent.name, shard=Path(m).stem)
    snakemake(wd, "--cores", "1", "--touch", "paper_tables")


def test_changing_one_setting_reruns_only_its_jobs(tmp_path):
    wd = _workdir(tmp_path)
    _touch_finished_run(wd)
    cfg = yaml.safe_load((wd / "config" / "tiny.yaml").read_text())
    cfg["paper"]["overrides"] = {"agnostic": {"iterations": 7}}
    (wd / "config" / "tiny.yaml").write_text(yaml.safe_dump(cfg))
    out = snakemake(wd, "-n", "paper_tables").stdout
    counts = job_counts(out)
    assert _shard_jobs(out) == _expected(["agnostic"])
    assert counts == {"paper_stage_config": 1, "optimize_paper": 1, "filter_paper": 1, "paper_tables": 1}
