"""Closed configuration mappings: every stage config rejects keys its dataclass lacks.

A typo in a config (``iteratons: 100``) must fail with the file, the dotted field and
the keys that exist, not be ignored; one helper keeps that message the same everywhere.
"""

from __future__ import annotations

from dataclasses import fields, is_dataclass
from pathlib import Path
from typing import Any, Iterable

from .errors import InputError


def reject_unknown_keys(data: dict, allowed: Iterable[str], prefix: str, file: str | Path | None = None) -> None:
    """Raise ``InputError(file, 'prefix.key', 'one of ...', 'an unknown key')`` for the first key of
    ``data`` not in ``allowed``."""
    allowed = set(allowed)
    for k in data:
        if k not in allowed:
            raise InputError(file, f"{prefix}.{k}", f"one of {', '.join(sorted(allowed))}", "an unknown key")


def field_names(cls) -> set[str]:
    """The field names of dataclass ``cls``."""
    if not is_dataclass(cls):
        raise TypeError(f"{cls!r} is not a dataclass")
    return {f.name for f in fields(cls)}


def closed_dataclass(cls, data: Any, prefix: str, file: str | Path | None = None,
                     sections: dict[str, type] | None = None):
    """``cls(**data)`` after checking ``data`` is a mapping of known fields; the fields named in
    ``sections`` are dataclasses themselves, built the same way (``prefix.section.key`` in errors)."""
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise InputError(file, prefix, "a mapping", type(data).__name__)
    data = dict(data)
    reject_unknown_keys(data, field_names(cls), prefix, file)
    for name, sub in (sections or {}).items():
        if name in data and not is_dataclass(data[name]):
            data[name] = closed_dataclass(sub, data[name], f"{prefix}.{name}", file)
    try:
        return cls(**data)
    except InputError as e:  # a check across fields (__post_init__) knows the field, not the file
        if e.file is not None or file is None:
            raise
        raise type(e)(file, e.field, e.expected, e.got) from None
