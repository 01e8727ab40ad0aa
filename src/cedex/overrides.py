"""``--set KEY=VALUE`` overrides, shared by every command that reads a stage config.

A key is a dotted path into the config mapping (``weights.spf``, ``train.lr``); a value
is parsed as YAML, so ``3``, ``1e-4``, ``true`` and ``[1, 2]`` keep their types. The
stage's own ``from_dict`` then rejects unknown keys and wrong values.
"""

from __future__ import annotations

import re
from typing import Iterable

import yaml

from .errors import InputError

# YAML 1.1 reads 5e-4 (no dot) as a string; on the command line it is meant as a number
_EXPONENT = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)[eE][+-]?\d+$")


def apply_overrides(data: dict, items: Iterable[str], option: str = "--set") -> dict:
    """Apply ``KEY=VALUE`` items to the nested mapping ``data`` in place and return it."""
    for item in items:
        key, sep, value = item.partition("=")
        parts = key.strip().split(".")
        if not sep or not all(parts):
            raise InputError(None, option, "KEY=VALUE with a dotted KEY such as weights.spf=0.05", item)
        try:
            parsed = yaml.safe_load(value)
        except yaml.YAMLError as e:
            raise InputError(None, f"{option} {key}", "a YAML value", f"{value} ({e.__class__.__name__})") from None
        node = data
        for depth, k in enumerate(parts[:-1]):
            child = node.get(k)
            if child is None:  # absent, or an empty YAML section (``sim:``)
                child = node[k] = {}
            if not isinstance(child, dict):
                where = ".".join(parts[: depth + 1])
                raise InputError(None, f"{option} {key}", f"'{where}' to be a section", f"the value {child!r}")
            node = child
        node[parts[-1]] = float(parsed) if isinstance(parsed, str) and _EXPONENT.match(parsed) else parsed
    return data
