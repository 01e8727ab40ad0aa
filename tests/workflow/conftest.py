"""The tiny workflow run (config/tiny.yaml) in a temporary folder, and helpers to drive Snakemake.

The run happens once per session (``tiny_run``); tests that change a tree work on a copy
(``copy_tree``). ``CEDEX_TEST_CORES`` sets ``--cores`` (default 2).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SNAKEFILE = REPO / "Snakefile"
TINY_CONFIG = REPO / "config" / "tiny.yaml"
TINY_OBJECTS = REPO / "config" / "tiny_objects.tsv"
CORES = os.environ.get("CEDEX_TEST_CORES", "2")
RUN_TIMEOUT = 900  # s; the tiny run takes 2-4 minutes on 2 cores


def snakemake_env() -> dict:
    env = dict(os.environ)
    # the rules call `cedex` and `python`: those of the interpreter running the tests
    env["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), env.get("PATH", "")])
    env.setdefault("XDG_CACHE_HOME", str(REPO / ".cache"))
    env.setdefault("HF_HOME", str(REPO / ".cache" / "huggingface"))
    env["HF_DATASETS_OFFLINE"] = "1"
    env["HF_HUB_OFFLINE"] = "1"
    env.pop("SNAKEMAKE_PROFILE", None)
    return env


def snakemake_cmd(workdir: Path, *args: str, configfile: Path | None = None) -> list[str]:
    cfg = configfile or (workdir / "config" / "tiny.yaml")
    return [sys.executable, "-m", "snakemake", "-s", str(SNAKEFILE), "--directory", str(workdir),
            "--configfile", str(cfg), *args]


def snakemake(workdir: Path, *args: str, configfile: Path | None = None, check: bool = True,
              timeout: float = RUN_TIMEOUT) -> subprocess.CompletedProcess:
    """Run Snakemake on ``workdir``; on failure (with ``check``) fail the test with its output and job logs."""
    p = subprocess.run(snakemake_cmd(workdir, *args, configfile=configfile), cwd=workdir, env=snakemake_env(),
                       capture_output=True, text=True, timeout=timeout)
    if check and p.returncode != 0:
        pytest.fail(f"snakemake {' '.join(args)} failed ({p.returncode}):\n{p.stdout[-4000:]}\n{p.stderr[-8000:]}"
                    f"{job_logs(workdir)}")
    return p


def job_logs(workdir: Path, tail: int = 1500) -> str:
    out = []
    for f in sorted((workdir / "results" / "logs").rglob("*.log")) if (workdir / "results" / "logs").is_dir() else []:
        text = f.read_text(errors="replace")
        if "Error" in text or "error" in text:
            out.append(f"\n--- {f.relative_to(workdir)}\n{text[-tail:]}")
    return "".join(out)


def make_workdir(path: Path) -> Path:
    """A fresh folder holding the tiny config and its object list (nothing else of the repository)."""
    (path / "config").mkdir(parents=True, exist_ok=True)
    shutil.copy2(TINY_CONFIG, path / "config" / "tiny.yaml")
    shutil.copy2(TINY_OBJECTS, path / "config" / "tiny_objects.tsv")
    return path


# the README's command, with the tiny config (run in a folder laid out as the repository)
README_COMMAND = ["snakemake", "--cores", CORES, "all", "--configfile", "config/tiny.yaml"]


def readme_workdir(path: Path) -> Path:
    """A workdir in which the README's plain command runs: the tiny config plus links to the
    Snakefile, the workflow and the workflow profile (profiles/default, found beside the Snakefile)."""
    make_workdir(path)
    for name in ("Snakefile", "workflow", "profiles"):
        (path / name).symlink_to(REPO / name)
    return path


def _result_files(results: Path) -> list[str]:
    """Every file under ``results`` but the jobs' logs and benchmarks (they hold wall times)."""
    return [p.relative_to(results).as_posix() for p in sorted(results.rglob("*"))
            if p.is_file() and p.relative_to(results).parts[0] not in ("logs", "benchmarks")]


_RERUN_IDS = re.compile(r"(chunk|row|rec)_[0-9A-Fa-f]{32}|[0-9a-f]{8}(-[0-9a-f]{4}){3}-[0-9a-f]{12}"
                        r"|\d{4}-\d\d-\d\dT[\d:.]+")
_BLUEPRINT = re.compile(r" - /(viewport|view/|container/)")


def rrd_data(path: Path) -> list[str]:
    """The data rows of a rerun recording as printed by `rerun rrd print -vvv`, each with its entity
    path, sorted: the ids and times the rerun SDK draws itself (chunk, row and store ids, view ids,
    blueprint log time) masked, the viewer's blueprint left out, and how the SDK happened to batch
    rows into chunks (and so the tables' padding) ignored. (`rerun rrd compare` would do, but calls
    NaN != NaN.) The printer elides long lists: the filtered files those come from are compared
    byte for byte."""
    p = subprocess.run(["rerun", "rrd", "print", "-vvv", str(path)], env=snakemake_env(), capture_output=True,
                       text=True, check=True)
    rows = []
    for chunk in re.split(r"\n(?=Chunk\()", _RERUN_IDS.sub("ID", p.stdout)):
        head = chunk.splitlines()[0] if chunk else ""
        if not head.startswith("Chunk(") or _BLUEPRINT.search(head):
            continue
        entity = head.split(" - ")[1] if " - " in head else head
        rows += [f"{entity} {re.sub(r'[ │]+', ' ', ln).strip()}" for ln in chunk.splitlines() if ln.startswith("│ │ ID")]
    assert rows, f"no data rows in {path}"
    return sorted(rows)


def differing_results(a: Path, b: Path) -> list[str]:
    """Files of two results folders that differ (or exist in one only): by bytes, except rerun
    recordings (their bytes carry ids the rerun SDK draws from time and chance): by their data."""
    fa, fb = _result_files(a), _result_files(b)
    differ = sorted(set(fa) ^ set(fb))
    for rel in sorted(set(fa) & set(fb)):
        same = rrd_data(a / rel) == rrd_data(b / rel) if rel.endswith(".rrd") else \
            (a / rel).read_bytes() == (b / rel).read_bytes()
        if not same:
            differ.append(rel)
    return differ


def copy_tree(src: Path, dst: Path) -> Path:
    """A copy of a finished run (files, modification times and Snakemake's metadata)."""
    shutil.copytree(src, dst, symlinks=True)
    return dst


def job_counts(output: str) -> dict[str, int]:
    """The 'Job stats' table of a Snakemake (dry) run: rule -> jobs (without 'total')."""
    counts: dict[str, int] = {}
    lines = output.splitlines()
    for i, line in enumerate(lines):
        if line.strip() == "Job stats:":
            for row in lines[i + 3:]:
                m = re.match(r"^(\S+)\s+(\d+)$", row.strip())
                if not m:
                    break
                if m[1] != "total":
                    counts[m[1]] = int(m[2])
            break
    return counts


@pytest.fixture(scope="session")
def tiny_run(tmp_path_factory) -> Path:
    """The tiny config run end to end (`snakemake --cores N all`) in a fresh folder."""
    wd = make_workdir(tmp_path_factory.mktemp("tiny_clean"))
    t0 = time.monotonic()
    p = snakemake(wd, "--cores", CORES, "all")
    (wd / "run.log").write_text(p.stdout + p.stderr)
    (wd / "elapsed_s").write_text(f"{time.monotonic() - t0:.1f}\n")
    return wd
