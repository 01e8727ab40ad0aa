"""The object list (TSV, header row): ``object_id``, ``path``, ``unit``, ``split`` (+ optional ``scale``, any extras).

Every error names the file, the row (its line number in the file, the header
being line 1) and the column. Relative paths resolve against the TSV's folder;
``builtin:NAME`` and ``pybullet_data:REL`` name the embedded default meshes.
"""

from __future__ import annotations

import csv
import re
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import InputError
from .mesh_io import BUILTIN_PREFIX, PYBULLET_PREFIX, UNIT_FACTORS, resolve_source

REQUIRED_COLUMNS = ("object_id", "path", "unit", "split")
SPLITS = ("train", "test")
OBJECT_ID_RE = re.compile(r"^[A-Za-z0-9_.-]+$")


@dataclass(frozen=True)
class ObjectEntry:
    object_id: str
    path: str  # as written in the list
    resolved: str  # absolute file path, or builtin:NAME
    unit: str
    split: str
    scale: float = 1.0
    row: int = 0
    extra: dict = field(default_factory=dict)


class ObjectListErrors(InputError):
    """Every problem of an object list at once (one line each); fields are those of the first."""

    def __init__(self, errors: list[InputError]):
        first = errors[0]
        super().__init__(first.file, first.field, first.expected, first.got)
        self.errors = errors
        self.args = ("\n".join(str(e) for e in errors),)


def read_object_list(path: str | Path, check_files: bool = True) -> list[ObjectEntry]:
    """Parse and validate the list; raises an :class:`InputError` naming every bad row."""
    entries, errors = _parse(Path(path), check_files)
    if len(errors) == 1:
        raise errors[0]
    if errors:
        raise ObjectListErrors(errors)
    return entries


def check_object_list(path: str | Path) -> list[InputError]:
    """Every problem of the list (empty when it is valid)."""
    return _parse(Path(path), True)[1]


def _parse(path: Path, check_files: bool) -> tuple[list[ObjectEntry], list[InputError]]:
    if not path.is_file():
        return [], [InputError(path, None, "an existing object list (TSV)", "no such file")]
    text = path.read_text(encoding="utf-8")
    lines = [(i + 1, ln) for i, ln in enumerate(text.splitlines()) if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        return [], [InputError(path, "header", f"a header row with columns {', '.join(REQUIRED_COLUMNS)}", "an empty file")]
    header_line, header = lines[0]
    cols = [c.strip() for c in next(csv.reader([header], delimiter="\t"))]
    missing = [c for c in REQUIRED_COLUMNS if c not in cols]
    if missing:
        return [], [InputError(path, f"row {header_line} (header)",
                               f"a tab-separated header row with columns {', '.join(REQUIRED_COLUMNS)}",
                               f"columns {cols} (missing {', '.join(missing)})")]
    errors: list[InputError] = []
    entries: list[ObjectEntry] = []
    seen: dict[str, int] = {}
    for lineno, ln in lines[1:]:
        vals = [v.strip() for v in next(csv.reader([ln], delimiter="\t"))]
        row_errors: list[InputError] = []

        def err(col: str, expected: str, got) -> None:
            row_errors.append(InputError(path, f"row {lineno}, {col}", expected, got))

        if len(vals) > len(cols):
            err("columns", f"at most {len(cols)} tab-separated values", len(vals))
        vals += [""] * (len(cols) - len(vals))
        rec = dict(zip(cols, vals))
        oid = rec["object_id"]
        if not OBJECT_ID_RE.match(oid):
            err("object_id", "an id of letters, digits, '_', '.', '-'", oid or "an empty value")
        elif oid in seen:
            err("object_id", f"a unique id (already used on row {seen[oid]})", oid)
        else:
            seen[oid] = lineno
        unit = rec["unit"]
        if unit not in UNIT_FACTORS:
            err("unit", f"one of {', '.join(UNIT_FACTORS)}", unit or "an empty value")
        split = rec["split"]
        if split not in SPLITS:
            err("split", f"one of {', '.join(SPLITS)}", split or "an empty value")
        scale = 1.0
        if rec.get("scale", ""):
            try:
                scale = float(rec["scale"])
                if not (scale > 0 and scale < float("inf")):
                    raise ValueError
            except ValueError:
                err("scale", "a positive number", rec["scale"])
        p = rec["path"]
        resolved = ""
        if not p:
            err("path", "a mesh file", "an empty value")
        else:
            r = resolve_source(p, path.parent)
            if isinstance(r, str):  # builtin
                from .defaults import PRIMITIVE_FORMS, parse_primitive

                if parse_primitive(r[len(BUILTIN_PREFIX):]) is None:
                    err("path", PRIMITIVE_FORMS, p)
                resolved = r
            else:
                resolved = str(r.resolve()) if r.exists() else str(r)
                if check_files and not r.is_file():
                    what = "a mesh file inside pybullet_data" if p.startswith(PYBULLET_PREFIX) else "an existing mesh file"
                    err("path", what, p)
        extra = {k: v for k, v in rec.items() if k not in REQUIRED_COLUMNS and k != "scale"}
        if row_errors:
            errors.extend(row_errors)
            continue
        entries.append(ObjectEntry(oid, p, resolved, unit, split, scale, lineno, extra))
    if not entries and not errors:
        errors.append(InputError(path, "rows", "at least one object row after the header", "none"))
    return entries, errors
