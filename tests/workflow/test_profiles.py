"""Every execution profile under workflow/profiles parses and plans the same DAG as the plain command."""

from __future__ import annotations

import importlib.util

import pytest

from .conftest import REPO, job_counts, make_workdir, snakemake

PROFILES = sorted(p.name for p in (REPO / "workflow" / "profiles").iterdir() if (p / "config.yaml").is_file())
#: executor plugins a profile needs (in the test extra of pyproject.toml)
PLUGINS = {"slurm": "snakemake_executor_plugin_slurm"}


def test_every_profile_is_tested():
    assert {"default", "slurm"} <= set(PROFILES)


@pytest.mark.parametrize("profile", PROFILES)
def test_profile_dry_run(profile, tmp_path):
    plugin = PLUGINS.get(profile)
    if plugin and importlib.util.find_spec(plugin) is None:
        pytest.fail(f"profile {profile} needs {plugin}: install the test extra (pip install -e '.[test]')")
    wd = make_workdir(tmp_path)
    plain = job_counts(snakemake(wd, "-n", "all").stdout)
    p = snakemake(wd, "--profile", str(REPO / "workflow" / "profiles" / profile), "-n", "all")
    assert job_counts(p.stdout) == plain and plain["all"] == 1
