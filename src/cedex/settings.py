"""A stage's settings from ``--config FILE`` and ``--set KEY=VALUE``, checked against the workflow's schema.

The bounds of every setting live in one place, ``workflow/schemas/config.schema.yaml``: Snakemake
validates a run's config with it, and the CLIs validate their section (``optimize``, ``sim``, ...)
with the same file, so ``--set iterations=-5`` is refused exactly as ``optimize: {iterations: -5}``
in a config is. A problem in the file names the file (and the line of a YAML syntax error); one
brought by an override names the ``--set`` item.
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any, Iterable

import jsonschema
import yaml

from .errors import InputError
from .overrides import apply_overrides
from .resources import schemas_dir
from .schema_errors import schema_error


def read_yaml(path: str | Path) -> Any:
    """A YAML file's content; a syntax error names the file and its line and column."""
    path = Path(path)
    if not path.is_file():
        raise InputError(path, None, "an existing YAML file", "no such file")
    try:
        return yaml.safe_load(path.read_text())
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark is not None else None
        problem = getattr(e, "problem", None) or str(e).splitlines()[0]
        raise InputError(path, where, "valid YAML", problem) from None


@functools.lru_cache(maxsize=None)
def config_schema() -> dict:
    """``config.schema.yaml``: the bounds of every setting."""
    return yaml.safe_load((schemas_dir() / "config.schema.yaml").read_text())


def validate_section(section: str, data: dict, source: str | Path | None, ignore: Iterable[str] = ()) -> None:
    """Check ``data`` against the schema of config section ``section``; errors name ``source``."""
    root = config_schema()
    schema = {**root["properties"][section], "$defs": root.get("$defs", {})}
    data = {k: v for k, v in data.items() if k not in set(ignore)}
    errors = sorted(jsonschema.Draft202012Validator(schema).iter_errors(data), key=lambda e: list(e.absolute_path))
    if errors:
        raise schema_error(source, jsonschema.exceptions.best_match(errors), prefix=section)


def section_of(path: str | Path | None, section: str) -> dict:
    """The ``section:`` mapping of a YAML file (or the file's mapping itself); ``{}`` without a file."""
    if path is None:
        return {}
    data = read_yaml(path) or {}
    if isinstance(data, dict) and section in data:
        data = data[section] or {}
    if not isinstance(data, dict):
        raise InputError(path, section, f"a mapping of {section} settings (or a '{section}:' section)",
                         type(data).__name__)
    return dict(data)


def stage_settings(section: str, path: str | Path | None, overrides: Iterable[str] = (),
                   ignore: Iterable[str] = ()) -> dict:
    """The settings of ``--config path`` then ``--set`` items, each step validated against the schema."""
    data = section_of(path, section)
    validate_section(section, data, path, ignore)
    overrides = list(overrides)
    if overrides:
        apply_overrides(data, overrides)
        validate_section(section, data, "--set " + " --set ".join(overrides), ignore)
    return data


def _defines(data: Any, keys: list) -> bool:
    for k in keys:
        if isinstance(data, dict) and k in data:
            data = data[k]
        elif isinstance(data, list) and isinstance(k, int) and k < len(data):
            data = data[k]
        else:
            return False
    return True


def check_run_config(config: dict, files: Iterable[str | Path]) -> None:
    """A workflow config against the schema; the error names the file (of ``files``, highest precedence
    first) that sets the faulty key, the key and what was expected."""
    files = [Path(f) for f in files]
    errors = sorted(jsonschema.Draft202012Validator(config_schema()).iter_errors(config),
                    key=lambda e: list(map(str, e.absolute_path)))
    if not errors:
        return
    err = jsonschema.exceptions.best_match(errors)
    keys = list(err.absolute_path)
    if err.validator == "additionalProperties" and isinstance(err.instance, dict):
        extra = sorted(set(err.instance) - set(err.schema.get("properties", {})))
        keys += extra[:1]
    source: str | Path = "--config"
    for f in files:
        if f.is_file() and _defines(read_yaml(f), keys):
            source = f
            break
    else:
        if files and not keys:
            source = files[0]
    raise schema_error(source, err)
