"""The CEDex metadata every parquet shard carries (schema metadata under the key ``cedex``).

Written by the export (:func:`cedex.dataset.export.make_schema`), read by the card and the
statistics; it lives apart from both so neither imports the other to read a shard's facts.
"""

from __future__ import annotations

import json
from pathlib import Path

import pyarrow.parquet as pq

METADATA_KEY = b"cedex"


def read_cedex_metadata(path: str | Path) -> dict:
    """The shard's CEDex metadata (config, kind, sizes, provenance, ...); ``{}`` where it has none."""
    md = pq.read_schema(path).metadata or {}
    return json.loads(md[METADATA_KEY]) if METADATA_KEY in md else {}
