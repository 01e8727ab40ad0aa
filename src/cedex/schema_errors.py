"""jsonschema errors as :class:`~cedex.errors.InputError`: the file, the dotted field, what was expected.

Hand specs and stage settings are checked against the JSON schemas of ``workflow/schemas``; one
translation keeps their messages alike (``field 'optimize.iterations': expected a value >= 1, got -5``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Iterable

import jsonschema

from .errors import InputError

_BOUNDS = {"minimum": ">=", "maximum": "<=", "exclusiveMinimum": ">", "exclusiveMaximum": "<"}


def json_path(path: Iterable, prefix: str = "") -> str:
    """``parts[1].links[0]`` from jsonschema's path; ``prefix`` names the section it sits in."""
    out = prefix
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out or "(top level)"


def schema_error(file: str | Path | None, err: jsonschema.ValidationError, cls: type[InputError] = InputError,
                 prefix: str = "") -> InputError:
    """The error ``cls(file, field, expected, got)`` for one jsonschema error."""
    where = json_path(err.absolute_path, prefix)
    v = err.validator
    if v == "required":
        missing = err.message.split("'")[1] if "'" in err.message else err.message
        return cls(file, where, f"a '{missing}' entry", "none")
    if v == "additionalProperties":
        props = sorted(err.schema.get("properties", {}))
        extra = sorted(set(err.instance) - set(props)) if isinstance(err.instance, dict) else []
        field_name = f"{where}.{extra[0]}" if extra and where not in ("(top level)", prefix) else \
            (f"{prefix}.{extra[0]}" if extra and prefix else (extra[0] if extra else where))
        if props:
            return cls(file, field_name, f"one of the keys {', '.join(props)}", "an unknown key")
        return cls(file, field_name, "no other keys", "an unknown key")
    if v == "type":
        return cls(file, where, f"a value of type {err.validator_value}", err.instance)
    if v == "enum":
        return cls(file, where, f"one of {err.validator_value}", err.instance)
    if v in _BOUNDS:
        return cls(file, where, f"a value {_BOUNDS[v]} {err.validator_value}", err.instance)
    if v in ("minItems", "maxItems"):
        return cls(file, where, f"{v} {err.validator_value}", err.instance)
    return cls(file, where, err.message, None)
