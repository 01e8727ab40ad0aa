"""The inputs of a dataset build: the object list and the results tree's files.

``results/objects/{object}.h5``, ``results/contacts/{object}.h5``,
``results/grasps/{hand}/{object}.h5`` and ``results/filtered/{hand}/{object}.h5``
for every object of the list and every hand. Missing files are reported all at
once (the first one in the error, the count beside it).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

from ..errors import InputError
from ..layout import ResultsLayout
from .columns import RESERVED_CONFIGS
from .layout import SPLITS


@dataclass(frozen=True)
class ObjectRow:
    object_id: str
    split: str
    source_path: str


@dataclass(frozen=True)
class ResultsTree:
    """Paths inside a results folder (the shared layout, :mod:`cedex.layout`), as ``Path`` objects."""

    root: Path

    @property
    def _layout(self) -> ResultsLayout:
        return ResultsLayout(Path(self.root).as_posix())

    def object_file(self, object_id: str) -> Path:
        return Path(self._layout.object_file(object_id))

    def contact_file(self, object_id: str) -> Path:
        return Path(self._layout.contact_file(object_id))

    def grasps_file(self, hand: str, object_id: str) -> Path:
        return Path(self._layout.grasps_file(hand, object_id))

    def filtered_file(self, hand: str, object_id: str) -> Path:
        return Path(self._layout.filtered_file(hand, object_id))

    @property
    def stats_dir(self) -> Path:
        return Path(self._layout.stats_dir())

    def audit_file(self, hand: str, object_id: str) -> Path:
        return Path(self._layout.audit_file(hand, object_id))

    def hands(self) -> list[str]:
        """Hands that have a ``filtered/{hand}/`` folder, sorted."""
        d = self.root / "filtered"
        return sorted(p.name for p in d.iterdir() if p.is_dir() and not p.name.startswith(".")) if d.is_dir() else []


def read_objects(object_list: str | Path) -> list[ObjectRow]:
    """The object list's ids and splits, sorted by object id (mesh files need not exist)."""
    from ..objects.object_list import read_object_list

    entries = read_object_list(object_list, check_files=False)
    rows = sorted((ObjectRow(e.object_id, e.split, e.path) for e in entries), key=lambda r: r.object_id)
    if not rows:
        raise InputError(object_list, None, "at least one object", "an empty list")
    for r in rows:
        if r.split not in SPLITS:
            raise InputError(object_list, f"object {r.object_id}, split", f"one of {SPLITS}", r.split)
    return rows


@dataclass(frozen=True)
class BuildInputs:
    results: ResultsTree
    objects: list[ObjectRow]
    hands: list[str]

    def by_split(self, split: str) -> list[ObjectRow]:
        return [o for o in self.objects if o.split == split]

    def check_files(self) -> None:
        """Raise :class:`InputError` naming the first missing input and how many are missing."""
        first, n_missing = None, 0
        for o in self.objects:
            wanted = [(self.results.object_file(o.object_id), "object file"),
                      (self.results.contact_file(o.object_id), "contact file"),
                      *((self.results.filtered_file(h, o.object_id), "filtered grasps file") for h in self.hands)]
            for p, what in wanted:
                if not p.is_file():
                    n_missing += 1
                    first = first or (p, what)
        if first:
            p, what = first
            more = f" ({n_missing - 1} more inputs missing)" if n_missing > 1 else ""
            raise InputError(p, None, f"an existing {what}", "no such file" + more)


def collect_inputs(results: str | Path, object_list: str | Path, hands: Sequence[str] | None = None) -> BuildInputs:
    tree = ResultsTree(Path(results))
    objects = read_objects(object_list)
    hands = list(hands) if hands else tree.hands()
    if not hands:
        raise InputError(tree.root / "filtered", None, "at least one hand folder filtered/{hand}/", "none")
    if len(set(hands)) != len(hands):
        raise InputError(None, "hands", "distinct hand names", hands)
    for h in hands:
        if h in RESERVED_CONFIGS:
            raise InputError(None, "hands", f"hand names other than {RESERVED_CONFIGS} (config names)", h)
    inputs = BuildInputs(tree, objects, hands)
    inputs.check_files()
    return inputs
