"""Shared fixtures: the real test assets beside the project, skipped where absent."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
SHARED_ASSETS = Path(os.environ.get("CEDEX_SHARED_ASSETS", REPO.parent / "shared" / "assets"))

os.environ.setdefault("XDG_CACHE_HOME", str(REPO / ".cache"))
os.environ.setdefault("HF_HOME", str(REPO / ".cache" / "huggingface"))


def pytest_configure(config):
    """Rounding-perturbation mode (``CEDEX_PERTURB``, see cedex.perturb): the suite's own
    torch threads follow it too; commands run by the tests read it from the environment."""
    from cedex.perturb import current, set_threads

    set_threads(None)
    config.stash[_PERTURB] = current().describe()


def pytest_report_header(config):
    return f"CEDEX_PERTURB: {config.stash[_PERTURB]}"


_PERTURB = pytest.StashKey[str]()


def _asset(rel: str) -> Path:
    p = SHARED_ASSETS / rel
    if not p.exists():
        pytest.skip(f"test asset {p} is absent (the shared assets folder is not beside the project)")
    return p


@pytest.fixture(scope="session")
def shared_assets() -> Path:
    """``../shared/assets``; tests that need it are skipped where it is absent."""
    return _asset("")


@pytest.fixture(scope="session")
def dev_objects_dir() -> Path:
    return _asset("objects/dev")


@pytest.fixture(scope="session")
def hand_urdf_dir() -> Path:
    return _asset("hands/urdf")
