"""The lock file (constraints-cpu.txt) pins every distribution installed in the test environment."""

from __future__ import annotations

import re
from importlib.metadata import distributions
from pathlib import Path

from packaging.version import Version

LOCK = Path(__file__).resolve().parent.parent / "constraints-cpu.txt"
#: installer tools of the venv itself and the project (editable): not pinned by `pip freeze`
UNPINNED = {"pip", "setuptools", "wheel", "cedex"}


def _norm(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def _pins() -> dict[str, str]:
    pins = {}
    for line in LOCK.read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            name, sep, version = line.partition("==")
            assert sep and version, f"{LOCK.name}: '{line}' is not NAME==VERSION"
            assert _norm(name) not in pins, f"{LOCK.name}: {name} pinned twice"
            pins[_norm(name)] = version.strip()
    return pins


def test_lock_covers_every_installed_distribution():
    pins = _pins()
    installed = {_norm(d.metadata["Name"]): d.version for d in distributions()}
    missing = sorted(n for n in installed if n not in pins and n not in UNPINNED)
    assert not missing, f"installed but not in {LOCK.name}: {missing} (regenerate it: see its header)"
    # the installed version is the pinned one (a local label such as torch's +cpu aside)
    wrong = {n: (installed[n], v) for n, v in pins.items() if n in installed and Version(installed[n]).public != Version(v).public}
    assert not wrong, f"installed != pinned (installed, pinned): {wrong}"


def test_lock_pins_the_cpu_torch_and_the_known_good_versions():
    pins = _pins()
    assert pins["torch"] == "2.13.0" and pins["mujoco"] == "4.0.1" and pins["pytorch-kinematics"] == "0.10.0"
