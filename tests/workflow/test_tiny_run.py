"""The tiny config (config/tiny.yaml) end to end: outputs, the dataset, the audit recordings,
reruns (nothing to do; one deleted file; an interrupted run) and determinism."""

from __future__ import annotations

import csv
import os
import signal
import subprocess
import time
from pathlib import Path

import h5py
import pytest
import yaml

from .conftest import (README_COMMAND, REPO, RUN_TIMEOUT, copy_tree, differing_results, job_counts, readme_workdir,
                       snakemake, snakemake_env)

pytestmark = pytest.mark.slow

CONFIG = yaml.safe_load((REPO / "config" / "tiny.yaml").read_text())
HANDS = CONFIG["hands"]
with open(REPO / "config" / "tiny_objects.tsv") as f:
    ROWS = [r for r in csv.DictReader((ln for ln in f if not ln.startswith("#")), delimiter="\t")]
OBJECTS = sorted(r["object_id"] for r in ROWS)
SPLIT = {r["object_id"]: r["split"] for r in ROWS}
STAGE_RULES = ("prepare_objects", "stage_config", "contact_synthetic", "train_contact", "sample_contacts",
               "export_hand", "optimize", "filter", "stats_hand", "stats_summary", "package", "audit")


def test_every_output_exists(tiny_run):
    r = tiny_run / "results"
    expected = [r / "contact_model" / "cvae.pt", r / "stats" / "summary.json", r / "dataset" / "README.md"]
    expected += [r / "stats" / p for p in ("success_per_hand.png", "diversity_per_hand.png", "penetration_hist.png")]
    expected += [r / "config" / f"{s}.yaml" for s in ("optimize", "sim", "contact")]
    for o in OBJECTS:
        expected += [r / "objects" / f"{o}.h5", r / "contacts" / f"{o}.h5"]
        for h in HANDS:
            expected += [r / "grasps" / h / f"{o}.h5", r / "filtered" / h / f"{o}.h5"]
    for h in HANDS:
        expected += [r / "hands" / h / f"{h}.urdf", r / "stats" / f"{h}.json"]
        for split in sorted(set(SPLIT.values())):
            expected += [r / "dataset" / "data" / h / f"{split}-00000-of-00001.parquet"]
    missing = [str(p.relative_to(tiny_run)) for p in expected if not p.is_file()]
    assert not missing, missing
    for h in HANDS:  # audit.per_hand recordings per hand
        assert len(list((r / "audit" / h).glob("*.rrd"))) == CONFIG["audit"]["per_hand"]
    # only parquet and the card in the dataset folder
    extra = [p for p in (r / "dataset").rglob("*") if p.is_file() and p.suffix != ".parquet" and p.name != "README.md"]
    assert not extra
    # every stage left a log and a benchmark
    for rule in STAGE_RULES:
        assert list((tiny_run / "results" / "logs").glob(f"{rule}*/**/*.log")) or list((tiny_run / "results" / "logs").glob(f"{rule}*/*.log")), rule
        assert list((tiny_run / "results" / "benchmarks").glob(f"{rule}*/**/*.tsv")) or list((tiny_run / "results" / "benchmarks").glob(f"{rule}*/*.tsv")), rule


def test_grasp_counts(tiny_run):
    """K maps x top_k grasps per hand x object, in the grasps and the filtered files."""
    k, top = CONFIG["contact"]["maps"], CONFIG["optimize"]["top_k"]
    for o in OBJECTS:
        with h5py.File(tiny_run / "results" / "contacts" / f"{o}.h5") as f:
            assert f["contact"].shape == (k, CONFIG["ingest"]["n_points"])
        for h in HANDS:
            with h5py.File(tiny_run / "results" / "grasps" / h / f"{o}.h5") as g, \
                    h5py.File(tiny_run / "results" / "filtered" / h / f"{o}.h5") as fl:
                assert g["wrist_pos"].shape == (k * top, 3)
                assert fl["success"].shape == (k * top,)


def test_dataset_loads_with_the_files_row_counts(tiny_run, tmp_path, monkeypatch):
    import datasets
    import datasets.config

    monkeypatch.setattr(datasets.config, "HF_DATASETS_CACHE", tmp_path / "hf_cache")
    monkeypatch.setattr(datasets.config, "HF_HUB_OFFLINE", True)
    monkeypatch.setattr(datasets.config, "HF_DATASETS_OFFLINE", True)
    ds_dir = str(tiny_run / "results" / "dataset")
    assert set(datasets.get_dataset_config_names(ds_dir)) >= {*HANDS, "objects", "contacts"}
    for h in HANDS:
        dd = datasets.load_dataset(ds_dir, h)
        for split in ("train", "test"):
            n = 0
            for o in OBJECTS:
                if SPLIT[o] == split:
                    with h5py.File(tiny_run / "results" / "filtered" / h / f"{o}.h5") as f:
                        n += f["success"].shape[0]
            assert dd[split].num_rows == n, (h, split)
        t = dd["train"].with_format("torch")[0]
        assert t["wrist_pos"].shape == (3,) and t["wrist_quat_wxyz"].shape == (4,)
        assert t["displacement_m"].shape == (6,)
        assert t["q"].shape == t["q_after_close"].shape
    objs = datasets.load_dataset(ds_dir, "objects")
    assert sum(d.num_rows for d in objs.values()) == len(OBJECTS)
    assert objs["train"].with_format("torch")[0]["points"].shape == (CONFIG["ingest"]["n_points"], 3)


def test_card_check_passes(tiny_run):
    p = subprocess.run(["cedex", "card", "check", "--dataset", str(tiny_run / "results" / "dataset")],
                       env=snakemake_env(), capture_output=True, text=True)
    assert p.returncode == 0, p.stdout + p.stderr


def test_every_recording_verifies(tiny_run):
    rrds = sorted((tiny_run / "results" / "audit").rglob("*.rrd"))
    assert rrds
    p = subprocess.run(["rerun", "rrd", "verify", *map(str, rrds)], env=snakemake_env(), capture_output=True, text=True)
    assert p.returncode == 0, p.stdout + p.stderr


def test_second_run_has_nothing_to_do(tiny_run):
    p = snakemake(tiny_run, "-n", "all")
    assert "Nothing to be done" in p.stdout + p.stderr, p.stdout[-3000:]


def test_deleting_one_filtered_file_reruns_only_its_job_and_dependents(tiny_run, tmp_path):
    wd = copy_tree(tiny_run, tmp_path / "tree")
    audit = sorted((wd / "results" / "audit").rglob("*.rrd"))[0]
    hand, obj = audit.parent.name, audit.stem  # an audited pair: its recording depends on the file too
    (wd / "results" / "filtered" / hand / f"{obj}.h5").unlink()
    p = snakemake(wd, "-n", "all")
    jobs = job_counts(p.stdout)
    assert jobs == {"filter": 1, "stats_hand": 1, "stats_summary": 1, "package": 1, "audit": 1, "all": 1}, jobs
    shard = OBJECTS.index(obj) // CONFIG["shard_size"]
    assert f"output: results/shards/filtered/{hand}/s{shard:05d}.json" in p.stdout  # the object's shard
    assert "that shard's job runs again" in p.stderr  # its manifest no longer held
    assert f"output: results/stats/{hand}.json" in p.stdout
    assert f"output: results/audit/{hand}/{obj}.rrd" in p.stdout


def test_notebook_on_the_tiny_dataset(tiny_run, tmp_path, monkeypatch):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    pytest.importorskip("ipykernel")
    monkeypatch.setenv("CEDEX_DATASET", str(tiny_run / "results" / "dataset"))
    monkeypatch.setenv("HF_DATASETS_OFFLINE", "1")
    monkeypatch.setenv("HF_HUB_OFFLINE", "1")
    monkeypatch.setenv("HF_DATASETS_CACHE", str(tmp_path / "hf_datasets_cache"))
    monkeypatch.delenv("MPLBACKEND", raising=False)
    nb = nbformat.read(REPO / "notebooks" / "explore_dataset.ipynb", as_version=4)
    nbclient.NotebookClient(nb, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}).execute()
    text = "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.outputs)
    assert all(h in text for h in HANDS) and "success %" in text


def _descendants(pid: int) -> list[int]:
    """Every process below ``pid`` (from /proc: Snakemake starts each job in a session of its own)."""
    children: dict[int, list[int]] = {}
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                ppid = int((d / "stat").read_text().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            children.setdefault(ppid, []).append(int(d.name))
    out, todo = [], [pid]
    while todo:
        for c in children.get(todo.pop(), []):
            out.append(c)
            todo.append(c)
    return out


def _kill_hard(pid: int) -> None:
    """SIGKILL the run and every job it started, mid-work: no clean-up by anyone (a power cut)."""
    for p in [pid, *_descendants(pid)]:
        try:
            os.kill(p, signal.SIGKILL)
        except ProcessLookupError:
            pass


def test_interrupted_run_resumes_to_the_same_dataset(tiny_run, tmp_path):
    """SIGKILL to the run and its running jobs once the first optimize job has finished; the
    README's command, run again as it is (no --unlock, no --rerun-incomplete: the workflow profile
    and the stale-lock check do that), keeps the finished jobs' files and ends with the clean run's
    bytes in every file under results/ (logs/ and benchmarks/ hold timings)."""
    wd = readme_workdir(tmp_path / "killed")
    log = open(wd / "killed.log", "w")
    proc = subprocess.Popen(README_COMMAND, cwd=wd, env=snakemake_env(),
                            stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    bench = wd / "results" / "benchmarks" / "optimize"
    deadline = time.monotonic() + RUN_TIMEOUT
    try:
        while proc.poll() is None and time.monotonic() < deadline:
            if bench.is_dir() and any(bench.rglob("*.tsv")):
                break
            time.sleep(0.2)
        assert proc.poll() is None, "the run ended before its first optimize job finished"
        _kill_hard(proc.pid)
        proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
        log.close()
    assert not (wd / "results" / "dataset").exists()
    first = sorted(bench.rglob("*.tsv"))[0]
    hand, shard = first.parent.name, int(first.stem.lstrip("s"))
    size = CONFIG["shard_size"]
    done = [wd / "results" / "grasps" / hand / f"{o}.h5" for o in OBJECTS[shard * size:][:size]]
    assert all(p.is_file() for p in done)
    mtimes = {p: p.stat().st_mtime_ns for p in done}

    assert (wd / ".snakemake" / "locks").is_dir()  # the killed run's lock is still there
    p = subprocess.run(README_COMMAND, cwd=wd, env=snakemake_env(), capture_output=True, text=True, timeout=RUN_TIMEOUT)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-6000:]
    assert "Using workflow specific profile" in p.stderr
    assert {p: p.stat().st_mtime_ns for p in done} == mtimes, "the finished optimize job ran again"
    differ = differing_results(tiny_run / "results", wd / "results")
    assert not differ, f"files differ from the clean run's: {differ}"
