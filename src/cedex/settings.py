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
    raise schema_error(config_source(files, keys), err)


def config_source(files: Iterable[str | Path], keys: list) -> str | Path:
    """The config file (of ``files``, highest precedence first) that sets the key path ``keys``;
    else the first that sets its section; else the first file (``--config`` without files)."""
    files = [Path(f) for f in files]
    for depth in (len(keys), 1):
        for f in files:
            if keys[:depth] and f.is_file() and _defines(read_yaml(f), keys[:depth]):
                return f
    return files[0] if files else "--config"


# the stage settings' dataclasses: their checks across fields (e.g. top_k <= n_init) beyond the schema
STAGE_DATACLASSES = {
    "optimize": ("cedex.optimize.config", "OptimizeConfig"),
    "sim": ("cedex.sim.protocol", "SimConfig"),
    "human": ("cedex.human.synthesize", "SynthesisConfig"),
    "contact": ("cedex.contact.config", "ContactConfig"),
}


def run_stage_settings(config: dict, stage: str) -> dict:
    """``{stage: mapping}``: what the workflow writes to ``results/config/{stage}.yaml`` for a stage's
    CLI: the run config's section, with the run's seed and device where the section sets none."""
    seed, device = int(config.get("seed", 0)), str(config.get("device", "cpu"))
    if stage in ("optimize", "human"):
        s = dict(config.get(stage) or {})
        if stage == "optimize":
            s.setdefault("seed", seed)
        s.setdefault("device", device)
        return {stage: s}
    if stage == "sim":
        return {"sim": dict(config.get("sim") or {})}
    if stage == "contact":
        c = config.get("contact") or {}
        s = {k: dict(c.get(k) or {}) for k in ("model", "train", "eval", "sample")}
        s["train"].setdefault("seed", seed)
        s["train"].setdefault("device", device)
        s["eval"].setdefault("seed", seed)
        return {"contact": s}
    raise InputError(None, "stage", f"one of {', '.join(STAGE_DATACLASSES)}", stage)


def check_stage_sections(config: dict, files: Iterable[str | Path]) -> None:
    """Build each stage's settings (as the workflow writes them for the CLIs) into its dataclass,
    so that a run's config fails when the DAG is built and not in a job; the error names the
    config file that sets the faulty field."""
    import importlib

    files = list(files)
    for stage in STAGE_DATACLASSES:
        data = run_stage_settings(config, stage)[stage]
        module, name = STAGE_DATACLASSES[stage]
        cls = getattr(importlib.import_module(module), name)
        try:
            cls.from_dict(data, None)
        except InputError as e:
            if e.file is not None:
                raise
            keys = (e.field or stage).split(".")
            keys = keys if keys[0] == stage else [stage, *keys]
            raise type(e)(config_source(files, keys), e.field, e.expected, e.got) from None


def merged_run_config(files: Iterable[str | Path]) -> dict:
    """The run config of ``files`` (lowest precedence first), merged key by key as Snakemake does."""
    def merge(a: dict, b: dict) -> dict:
        out = dict(a)
        for k, v in b.items():
            out[k] = merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
        return out

    config: dict = {}
    for f in files:
        data = read_yaml(f)
        if data is None:
            continue
        if not isinstance(data, dict):
            raise InputError(f, None, "a mapping of config keys at the top level", type(data).__name__)
        config = merge(config, data)
    return config


def check_run_files(files: Iterable[str | Path]) -> dict:
    """What the workflow checks of its config when it builds the DAG, for the files a run would be
    given (lowest precedence first: ``config/config.yaml``, then each ``--configfile``): YAML
    syntax (file, line, column), the schema, and each stage's checks across fields."""
    files = list(files)
    config = merged_run_config(files)
    check_run_config(config, list(reversed(files)))
    check_stage_sections(config, list(reversed(files)))
    return config
