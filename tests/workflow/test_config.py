"""The workflow's configuration: schema errors, object-list errors, the schema against the
stage dataclasses, the default DAG and the linter (dry runs: seconds each)."""

from __future__ import annotations

import dataclasses
import re
import shutil

import pytest
import yaml

from .conftest import REPO, job_counts, make_workdir, snakemake

SCHEMA = yaml.safe_load((REPO / "workflow" / "schemas" / "config.schema.yaml").read_text())


def _tiny(tmp_path, **changes):
    wd = make_workdir(tmp_path / "wd")
    cfg = yaml.safe_load((wd / "config" / "tiny.yaml").read_text())
    for key, value in changes.items():
        node = cfg
        *parents, last = key.split(".")
        for k in parents:
            node = node.setdefault(k, {})
        node[last] = value
    (wd / "config" / "tiny.yaml").write_text(yaml.safe_dump(cfg))
    return wd


def _failing_dry_run(wd):
    p = snakemake(wd, "-n", "all", check=False, timeout=300)
    assert p.returncode != 0, p.stdout[-2000:]
    return p.stdout + p.stderr


def test_tiny_config_dry_run(tmp_path):
    wd = _tiny(tmp_path)
    jobs = job_counts(snakemake(wd, "-n", "all").stdout)
    assert jobs["sample_contacts"] == 2  # 2 shards
    assert jobs["train_contact"] == 1 and jobs["audit"] == 2
    assert jobs["optimize"] == 2 * 2  # 2 hands x 2 shards


def test_max_shards_grows_the_shards_instead_of_the_jobs(tmp_path):
    """3 objects (tiny list), shard_size 2: 2 shards; max_shards 1: one shard of all 3 objects."""
    jobs = job_counts(snakemake(_tiny(tmp_path / "a"), "-n", "all").stdout)
    assert jobs["prepare_objects"] == jobs["sample_contacts"] == 2 and jobs["optimize"] == 4
    out = snakemake(_tiny(tmp_path / "b", max_shards=1), "-n", "-p", "all").stdout
    jobs = job_counts(out)
    assert jobs["prepare_objects"] == jobs["sample_contacts"] == 1 and jobs["optimize"] == jobs["filter"] == 2
    assert re.search(r"--only \S+ \S+ \S+ --force", out)  # the one shard ingests all 3 objects


@pytest.mark.parametrize("key, value, message", [
    ("colour", "blue", "field 'colour': expected one of the keys audit, contact,"),
    ("optimize.n_inits", 4, "field 'optimize.n_inits': expected one of the keys alignment,"),
    ("sim.drive.stifness", 10.0, "field 'sim.drive.stifness': expected one of the keys"),
    ("optimize.n_init", "eight", "field 'optimize.n_init': expected a value of type integer, got eight"),
    ("seed", 1.5, "field 'seed': expected a value of type integer, got 1.5"),
    ("contact.maps", 0, "field 'contact.maps': expected a value >= 1, got 0"),
    ("optimize.alignment", "sideways", "field 'optimize.alignment': expected one of ['aligned', 'agnostic'], got sideways"),
])
def test_schema_errors(tmp_path, key, value, message):
    """The message names the config file that sets the key, the key and what was expected."""
    wd = _tiny(tmp_path, **{key: value})
    out = _failing_dry_run(wd)
    assert "Error validating config file" in out, out[-3000:]
    assert f"{wd / 'config' / 'tiny.yaml'}: {message}" in out, out[-3000:]


def test_yaml_syntax_error_names_the_file_and_line(tmp_path):
    wd = _tiny(tmp_path)
    (wd / "config" / "config.yaml").write_text("seed: 0\nhands: [barrett\n")  # the Snakefile's configfile
    out = _failing_dry_run(wd)
    assert "config/config.yaml: field 'line 3, column 1': expected valid YAML" in out, out[-3000:]


def test_a_failed_job_shows_its_error_on_the_console(tmp_path):
    """The workflow profile's show-failed-logs: a hand whose URDF lacks a collision mesh fails in
    export_hand, and the console shows the stage's message (file, field), not only the exit status."""
    wd = _tiny(tmp_path, hands=["mine"], hand_specs={"mine": "hand/mine.yaml"})
    (wd / "hand").mkdir()
    (wd / "hand" / "mine.urdf").write_text(
        '<robot name="mine"><link name="base"><collision><geometry><mesh filename="meshes/gone.stl"/></geometry>'
        '</collision></link><link name="f1"><collision><geometry><box size="0.01 0.01 0.04"/></geometry></collision>'
        '</link><joint name="j1" type="revolute"><parent link="base"/><child link="f1"/><axis xyz="0 1 0"/>'
        '<limit lower="0" upper="1" effort="1" velocity="1"/></joint></robot>')
    (wd / "hand" / "mine.yaml").write_text(yaml.safe_dump({
        "name": "mine", "model": {"urdf": "mine.urdf"}, "wrist_link": "base",
        "palm": {"center": [0, 0, 0.01], "approach": [0, 0, 1]},
        "parts": [{"name": "palm", "links": ["base"], "human": ["palm"]},
                  {"name": "finger", "links": ["f1"], "human": ["index_distal"]}]}))
    p = snakemake(wd, "--cores", "1", "results/hands/mine/mine.urdf", check=False, timeout=300)
    out = p.stdout + p.stderr
    assert p.returncode != 0
    assert "link 'base' collision[0] mesh" in out and "an existing mesh file" in out, out[-3000:]


def test_object_list_row_with_missing_mesh_names_the_row(tmp_path):
    wd = _tiny(tmp_path)
    with open(wd / "config" / "tiny_objects.tsv", "a") as f:
        f.write("ghost_mug\tmeshes/ghost_mug.obj\tm\ttest\n")
    out = _failing_dry_run(wd)
    assert "ghost_mug" in out and "row 6" in out and "meshes/ghost_mug.obj" in out, out[-3000:]


def test_unknown_hand_is_an_error(tmp_path):
    out = _failing_dry_run(_tiny(tmp_path, hands=["barrett", "octopus"]))
    assert "octopus" in out, out[-3000:]


def test_audit_pair_must_be_configured(tmp_path):
    out = _failing_dry_run(_tiny(tmp_path, **{"audit.pairs": ["shadow/cube_s"]}))
    assert "audit.pairs" in out and "shadow/cube_s" in out, out[-3000:]


def _schema_keys(node):
    return set(node.get("properties", {}))


def _fields(cls):
    return {f.name for f in dataclasses.fields(cls)}


def test_schema_matches_the_stage_settings():
    """Every setting of the stage dataclasses is in the schema and nothing else (so a key
    the CLI would reject is rejected by the schema first, and no setting is unreachable)."""
    from cedex.contact.config import EvalConfig, ModelConfig, TrainConfig
    from cedex.optimize.config import EnergyWeights, OptimizeConfig
    from cedex.sim.protocol import DriveConfig, SimConfig, SimProfile

    props = SCHEMA["properties"]
    assert _schema_keys(props["optimize"]) == _fields(OptimizeConfig)
    assert _schema_keys(props["optimize"]["properties"]["weights"]) == _fields(EnergyWeights)
    from cedex.sim.robustness import SECTION, RobustnessConfig

    assert _schema_keys(props["sim"]) == _fields(SimConfig) | {SECTION}  # split off by sim.robustness.sim_settings
    assert _schema_keys(props["sim"]["properties"][SECTION]) == _fields(RobustnessConfig)
    assert _schema_keys(props["sim"]["properties"]["drive"]) == _fields(DriveConfig)
    assert _schema_keys(SCHEMA["$defs"]["sim_profile"]) == _fields(SimProfile) - {"name"}
    contact = props["contact"]["properties"]
    assert _schema_keys(contact["model"]) == _fields(ModelConfig)
    assert _schema_keys(contact["train"]) == _fields(TrainConfig)
    assert _schema_keys(contact["eval"]) == _fields(EvalConfig)


def test_schema_matches_the_human_settings():
    synth = pytest.importorskip("cedex.human.synthesize")
    # the run's seed and threads.human set these two
    assert _schema_keys(SCHEMA["properties"]["human"]) == _fields(synth.SynthesisConfig) - {"seed", "workers"}


def test_default_config_dag(tmp_path):
    """config/config.yaml: 4 hands x 28 objects in shards; the checkpoint is the shipped one
    (or, where it is not there yet, any file given as contact.checkpoint)."""
    from cedex.contact.checkpoint import DEFAULT_CHECKPOINT

    wd = tmp_path / "default"
    shutil.copytree(REPO / "config", wd / "config")
    args = []
    if not DEFAULT_CHECKPOINT.is_file():
        (wd / "ck.pt").write_bytes(b"")
        cfg = yaml.safe_load((wd / "config" / "config.yaml").read_text())
        cfg["contact"]["checkpoint"] = "ck.pt"
        (wd / "config" / "config.yaml").write_text(yaml.safe_dump(cfg))
    p = snakemake(wd, "-n", "all", *args, configfile=wd / "config" / "config.yaml")
    jobs = job_counts(p.stdout)
    cfg = yaml.safe_load((wd / "config" / "config.yaml").read_text())
    hands, size = cfg["hands"], cfg["shard_size"]
    assert hands == ["barrett", "allegro", "shadow", "robotiq3f"]
    shards = -(-28 // size)
    assert jobs["sample_contacts"] == jobs["prepare_objects"] == shards
    assert jobs["optimize"] == jobs["filter"] == len(hands) * shards
    assert jobs["package"] == 1 and jobs["audit"] == len(hands) * cfg["audit"]["per_hand"]


def test_lint_is_clean(tmp_path):
    wd = _tiny(tmp_path)
    p = snakemake(wd, "--lint")
    assert "Congratulations, your workflow is in a good condition!" in p.stdout + p.stderr, p.stdout + p.stderr


def test_a_hand_given_as_a_urdf_is_onboarded_by_a_rule(tmp_path):
    """`hands: {name: model.urdf}`: one onboard_hand job, whose spec every job of the hand reads."""
    model = REPO / "tests" / "hands" / "onboard_models" / "five_finger_mimic.urdf"
    wd = _tiny(tmp_path, hands={"barrett": None, "fivefinger": str(model)})
    out = snakemake(wd, "-n", "-p", "all").stdout
    jobs = job_counts(out)
    assert jobs["onboard_hand"] == 1
    assert jobs["optimize"] == 2 * 2  # 2 hands x 2 shards
    assert len(re.findall(r"output: results/shards/grasps/fivefinger/s\d{5}\.json$", out, re.M)) == 2
    assert "cedex hands onboard" in out and "results/hands/fivefinger/fivefinger.yaml" in out
    assert "--hand results/hands/fivefinger/fivefinger.yaml" in out


def test_a_missing_hand_model_is_an_error(tmp_path):
    out = _failing_dry_run(_tiny(tmp_path, hands={"barrett": None, "ghost": "models/ghost.urdf"}))
    assert "ghost" in out and "models/ghost.urdf" in out, out[-3000:]
