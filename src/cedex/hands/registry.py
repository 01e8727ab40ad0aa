"""Built-in hands are the spec files in ``hand_specs/``; any other spec is a path."""

from __future__ import annotations

from pathlib import Path

from ..errors import SpecError
from ..resources import hand_specs_dir


def builtin_names() -> list[str]:
    """Names of the built-in hands, sorted."""
    return sorted(p.stem for p in hand_specs_dir().glob("*.yaml"))


def resolve_spec_path(name_or_path: str | Path) -> Path:
    """``allegro`` -> the built-in spec file; a path to a YAML file -> itself."""
    s = str(name_or_path)
    p = Path(s).expanduser()
    if p.suffix in (".yaml", ".yml") or p.exists() or "/" in s:
        if not p.exists():
            raise SpecError(p, None, "an existing hand spec file", "no such file")
        return p.resolve()
    cand = hand_specs_dir() / f"{s}.yaml"
    if not cand.exists():
        raise SpecError(None, "hand", f"a built-in hand ({', '.join(builtin_names())}) or a spec file path", s)
    return cand.resolve()


def load_spec(name_or_path: str | Path):
    from .spec import HandSpec

    return HandSpec.from_yaml(resolve_spec_path(name_or_path))


MODEL_SUFFIXES = (".urdf", ".xml", ".mjcf")


def check_hand_source(source: str | Path) -> None:
    """Refuse a bad hand before any job runs: a spec (built-in name or file) with its model, or a
    URDF/MJCF model that the workflow onboards. The checks that need no meshes loaded (names, mesh
    files, joint limits); raises a SpecError naming the file and the field."""
    if Path(str(source)).suffix.lower() in MODEL_SUFFIXES:
        from .onboard import load_model

        load_model(source)
    else:
        load_spec(source).check_model()
