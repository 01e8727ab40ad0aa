"""The parquet export: results tree -> ``results/dataset/data/{config}/{split}-*.parquet``.

Files are streamed object by object (memory stays at one object's rows plus one
row group), rows are ordered by (object id, row in the HDF5 file), shard and row
group boundaries depend only on the row counts, and no timestamps are written:
the same inputs give the same bytes. Every shard's schema carries the HF
``Features`` (``huggingface`` metadata) and a ``cedex`` JSON entry with the
config's sizes, names and provenance, which ``cedex card render`` reads.

The whole folder is written under a temporary name and swapped in at the end
(:func:`~cedex.io.atomic.atomic_dir`), so a killed build leaves the old dataset.
"""

from __future__ import annotations

import json
import logging
import platform
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from ..errors import InputError
from ..human_parts import HUMAN_PARTS
from ..io import schema as S
from ..io.atomic import atomic_dir
from ..io.filtered import filtered_header, read_filtered
from ..io.grasps import read_grasps
from ..io.h5read import dataset_shape, read_root
from .columns import CONTACTS, GRASPS, OBJECTS, Column, columns_for, features_for, optional_grasp_values
from .layout import SPLITS, shard_count, shard_relpath
from .metadata import METADATA_KEY
from .sources import BuildInputs, ObjectRow, collect_inputs

log = logging.getLogger(__name__)

FORMAT_VERSION = 1
TARGET_SHARD_BYTES = 256 << 20  # uncompressed; parquet shards come out smaller
TARGET_ROW_GROUP_BYTES = 32 << 20
COMPACT_TABLES = 64  # a split writer merges its buffered tables once it holds this many
PARQUET_OPTIONS = dict(compression="zstd", compression_level=6, write_statistics=True, use_dictionary=True)


def software_versions() -> dict[str, str]:
    """Versions of the software that wrote the dataset (recorded in every shard)."""
    import importlib.metadata as md

    from .. import __version__

    out = {"cedex": __version__, "python": platform.python_version()}
    for dist in ("numpy", "h5py", "pyarrow", "datasets", "torch", "pytorch-kinematics", "trimesh", "pybullet", "mujoco"):
        try:
            out[dist] = md.version(dist)
        except md.PackageNotFoundError:
            pass
    return out


# ----------------------------------------------------------------------------- arrow helpers


def row_bytes(columns: Sequence[Column], sizes: dict[str, int]) -> int:
    item = {"float32": 4, "float64": 8, "int64": 8, "bool": 1, "string": 16}
    return sum(item[c.dtype] * int(np.prod(c.resolve(sizes), dtype=np.int64)) for c in columns)


def to_arrow(values, arrow_type: pa.DataType) -> pa.Array:
    """numpy (rows, *shape) or a list of strings -> an array of ``arrow_type`` (nested fixed-size lists)."""
    if pa.types.is_fixed_size_list(arrow_type):
        arr = np.asarray(values) if not isinstance(values, np.ndarray) else values
        rows = arr.shape[0] if arr.ndim else 0
        n = arrow_type.list_size
        inner = arr.reshape((rows * n,) + arr.shape[2:]) if arr.ndim > 1 else arr
        if arr.ndim < 2 or arr.shape[1] != n:
            raise ValueError(f"shape {arr.shape} does not fit {arrow_type}")
        return pa.FixedSizeListArray.from_arrays(to_arrow(inner, arrow_type.value_type), type=arrow_type)
    if pa.types.is_string(arrow_type):
        return pa.array([str(v) for v in np.asarray(values, dtype=object).tolist()], type=arrow_type)
    return pa.array(np.ascontiguousarray(values), type=arrow_type)


def make_schema(columns: Sequence[Column], sizes: dict[str, int], meta: dict) -> tuple[pa.Schema, object]:
    features = features_for(columns, sizes)
    schema = features.arrow_schema
    md = dict(schema.metadata or {})
    md[METADATA_KEY] = json.dumps(meta, sort_keys=True).encode()
    return schema.with_metadata(md), features


class SplitWriter:
    """Writes ``total`` rows of one config's split into ``n`` shards, row groups of fixed size."""

    def __init__(self, root: Path, config: str, split: str, schema: pa.Schema, total: int,
                 rows_per_shard: int, rows_per_group: int):
        self.root, self.config, self.split, self.schema = root, config, split, schema
        self.total = total
        self.n = shard_count(total, rows_per_shard)
        self.per_shard = -(-total // self.n)  # balanced shards
        self.per_group = max(1, min(rows_per_group, self.per_shard))
        self.written = 0
        self.shard = -1
        self.writer: pq.ParquetWriter | None = None
        self.buffer: list[pa.Table] = []
        self.buffered = 0
        self.paths: list[str] = []

    def _open(self, i: int) -> None:
        if self.writer is not None:
            self.writer.close()
        rel = shard_relpath(self.config, self.split, i, self.n)
        path = self.root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        self.writer = pq.ParquetWriter(path, self.schema, **PARQUET_OPTIONS)
        self.shard = i
        self.paths.append(rel)

    def _flush(self, rows: int) -> None:
        table = pa.concat_tables(self.buffer).combine_chunks() if len(self.buffer) > 1 else self.buffer[0]
        head, rest = table.slice(0, rows), table.slice(rows)
        shard = self.written // self.per_shard
        if shard != self.shard:
            self._open(shard)
        self.writer.write_table(head, row_group_size=rows)
        self.written += rows
        self.buffer = [rest] if rest.num_rows else []
        self.buffered = rest.num_rows

    def _next_cut(self) -> int:
        """Rows until the next row-group or shard boundary."""
        in_shard = self.written % self.per_shard
        return min(self.per_group, self.per_shard - in_shard, self.total - self.written)

    def write(self, table: pa.Table) -> None:
        if table.num_rows == 0:
            return
        if self.written + self.buffered + table.num_rows > self.total:
            raise RuntimeError(f"{self.config}/{self.split}: more rows than the {self.total} counted")
        self.buffer.append(table)
        self.buffered += table.num_rows
        if len(self.buffer) >= COMPACT_TABLES:
            # one table per object costs Arrow's per-array overhead (aligned, padded buffers: kilobytes a
            # table) many times over when an object's rows are few; merged, the buffer costs its data only.
            # The row groups cut from it are the same, so are the files' bytes.
            self.buffer = [pa.concat_tables(self.buffer).combine_chunks()]
        while self.buffered and self.buffered >= self._next_cut():
            self._flush(self._next_cut())

    def close(self) -> list[str]:
        while self.buffered:
            self._flush(min(self._next_cut(), self.buffered))
        if self.writer is not None:
            self.writer.close()
        if self.written != self.total:
            raise RuntimeError(f"{self.config}/{self.split}: wrote {self.written} rows, expected {self.total}")
        return self.paths


def _table(columns: Sequence[Column], schema: pa.Schema, data: dict) -> pa.Table:
    arrays = [to_arrow(data[c.name], schema.field(c.name).type) for c in columns]
    return pa.Table.from_arrays(arrays, schema=schema)


def _progress(iterable: Iterable, desc: str, total: int, progress: bool):
    if not progress:
        return iterable
    from tqdm.auto import tqdm

    return tqdm(iterable, desc=desc, total=total, unit="obj", leave=False)


# ----------------------------------------------------------------------------- provenance


def _json_attr(v):
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, str):
        try:
            parsed = json.loads(v)
            return parsed if isinstance(parsed, (dict, list)) else v
        except ValueError:
            return v
    return v


class _Distinct:
    """Distinct JSON-serialisable values, in sorted order of their JSON text (at most ``cap`` kept)."""

    def __init__(self, cap: int = 16):
        self.seen: dict[str, object] = {}
        self.cap = cap
        self.dropped = 0

    def add(self, value) -> None:
        key = json.dumps(value, sort_keys=True)
        if key in self.seen:
            return
        if len(self.seen) >= self.cap:
            self.dropped += 1
            return
        self.seen[key] = value

    def values(self) -> list:
        out = [self.seen[k] for k in sorted(self.seen)]
        return out + ([{"more_distinct_values_not_listed": self.dropped}] if self.dropped else [])


# ----------------------------------------------------------------------------- configs


@dataclass
class ConfigReport:
    config: str
    kind: str
    rows: dict[str, int] = field(default_factory=dict)
    files: list[str] = field(default_factory=list)


def _grasp_sizes(inputs: BuildInputs, hand: str):
    """(joint names, energy terms, force directions, optional column groups, {split: [(object, G)]}) of one hand,
    checked across files.

    A file of 0 grasps (an object where none was kept) must have the hand's joints; the columns
    (energy terms, force directions, the optional groups: MuJoCo's flags, robustness) come from the files
    that have rows, and every such file must have the same.
    """
    counts: dict[str, list[tuple[ObjectRow, int]]] = {s: [] for s in SPLITS}
    # one header at a time (memory flat in the files): every file is compared with the first file that
    # has rows (its joints with the first file's too, since a file of 0 rows may come first)
    first_any = first = None
    keys = (("joint_names", "joints"), ("energy_terms", "energy terms"), ("directions", "force directions"),
            ("features", "optional results (mujoco/ group, robustness)"))
    empty_before: list[Path] = []  # files of 0 rows seen before the first with rows: their joints are checked then
    for o in inputs.objects:
        path = inputs.results.filtered_file(hand, o.object_id)
        h = filtered_header(path)
        if h["joint_names"] is None:
            raise InputError(path, "joint_names", "an attribute (the grasps file's, copied)", "missing")
        counts[o.split].append((o, h["G"]))
        first_any = first_any or {k: h[k] for k, _ in keys}
        if first is None and h["G"]:
            first = {k: h[k] for k, _ in keys}
        ref = first or first_any
        for key, what in keys:
            if h[key] != ref[key] and (h["G"] or key == "joint_names"):
                raise InputError(path, key, f"the {what} {ref[key]} (as in the other files of {hand})", h[key])
        if first is None:
            empty_before.append(path)
    if first is not None and first["joint_names"] != first_any["joint_names"]:
        raise InputError(empty_before[0], "joint_names", f"the joints {first['joint_names']} (as in the other files "
                         f"of {hand})", first_any["joint_names"])
    first = first or first_any
    return first["joint_names"], first["energy_terms"], first["directions"], first["features"], counts


def export_grasps(inputs: BuildInputs, hand: str, root: Path, base_meta: dict, progress: bool) -> ConfigReport:
    joint_names, terms, directions, features, counts = _grasp_sizes(inputs, hand)
    columns = columns_for(GRASPS, energy_terms=terms, features=features)
    sizes = {"D": len(joint_names), "K": len(directions)}
    prov_opt, prov_filter, seeds, versions = _Distinct(), _Distinct(), _Distinct(), _Distinct()
    # provenance needs a pass over the attributes; they are small, read them first so every shard has it
    for o in inputs.objects:
        gattrs: dict = {}
        gpath = inputs.results.grasps_file(hand, o.object_id)
        if gpath.exists():
            gattrs = {k: _json_attr(v) for k, v in read_root(gpath, "grasps")[0].items()
                      if k not in ("joint_names", "object_id")}
        if "config" in gattrs:
            prov_opt.add(gattrs["config"])
        if "seed" in gattrs:
            seeds.add(gattrs["seed"])
        if "cedex_version" in gattrs:
            versions.add(gattrs["cedex_version"])
        fattrs = {k: _json_attr(v) for k, v in read_root(inputs.results.filtered_file(hand, o.object_id), "filtered")[0].items()
                  if k != "joint_names" and "object" not in k and k not in ("hand", "filter_hand")}
        # the filter stage's own attributes: what it did not copy unchanged from the grasps file
        prov_filter.add({k: v for k, v in fattrs.items() if k not in gattrs or gattrs[k] != v})
    meta = {
        **base_meta, "config": hand, "kind": GRASPS, "hand": hand, "sizes": sizes, "joint_names": joint_names,
        "energy_terms": terms, "directions": directions, "features": features,
        "provenance": {"optimize_config": prov_opt.values(), "optimize_seed": seeds.values(),
                       "cedex_version_of_grasps": versions.values(), "filtered_attrs": prov_filter.values()},
    }
    schema, _ = make_schema(columns, sizes, meta)
    rb = row_bytes(columns, sizes)
    report = ConfigReport(hand, GRASPS)
    for split in SPLITS:
        items = counts[split]
        total = sum(g for _, g in items)
        if total == 0:
            continue
        w = SplitWriter(root, hand, split, schema, total, TARGET_SHARD_BYTES // rb, TARGET_ROW_GROUP_BYTES // rb)
        for o, G in _progress(items, f"{hand}/{split}", len(items), progress):
            if G == 0:
                continue
            fpath = inputs.results.filtered_file(hand, o.object_id)
            ff = read_filtered(fpath)
            if ff.count != G:
                raise InputError(fpath, "success", f"{G} rows", ff.count)
            g, f32, i64 = ff.grasps, np.float32, np.int64
            data = {
                "object_id": [o.object_id] * G, "split": [split] * G, "hand": [hand] * G,
                "grasp_index": np.arange(G, dtype=i64),
                "joint_names": np.array([joint_names] * G, dtype=object),
                "wrist_pos": g.wrist_pos.astype(f32), "wrist_quat_wxyz": g.wrist_quat_wxyz.astype(f32),
                "q": g.q.astype(f32), "q_after_close": ff.q_after_close.astype(f32), "energy": g.energy.astype(f32),
                **{f"energy_{t}": g.energy_terms[t].astype(f32) for t in terms},
                "contact_index": g.contact_index.astype(i64), "init_index": g.init_index.astype(i64),
                "success": ff.success, "success_strict": ff.success_strict,
                "displacement_m": ff.displacement_m.astype(f32), "penetration_m": ff.penetration_m.astype(f32),
                "failure_reason": list(ff.failure_reason),
                **optional_grasp_values(ff),
            }
            w.write(_table(columns, schema, data))
        report.files += w.close()
        report.rows[split] = total
    return report


def _object_fields(path: Path) -> dict:
    """The ``objects`` row of one object file (validated against the object contract)."""
    S.validate_object_file(path)
    a, arr = read_root(path, "object", (S.POINTS, S.NORMALS))
    return {
        "object_id": a[S.OBJECT_ID],
        "source_path": a[S.SOURCE_PATH],
        "unit_scale": float(a[S.UNIT_SCALE]),
        "center": np.asarray(a[S.CENTER], np.float64),
        "points": arr[S.POINTS].astype(np.float32),
        "normals": arr[S.NORMALS].astype(np.float32),
        "mass": float(a[S.MASS]),
        "volume": float(a[S.VOLUME]),
        "bbox_extent": np.asarray(a[S.BBOX_EXTENT], np.float64),
        "density": float(a[S.DENSITY]),
        "watertight_method": a[S.WATERTIGHT_METHOD],
        "seed": int(a[S.SEED]) if S.SEED in a else None,
    }


def _n_points(inputs: BuildInputs) -> int:
    return int(dataset_shape(inputs.results.object_file(inputs.objects[0].object_id), "object", S.POINTS)[0])


def export_objects(inputs: BuildInputs, root: Path, base_meta: dict, progress: bool) -> ConfigReport:
    N = _n_points(inputs)
    columns = columns_for(OBJECTS)
    sizes = {"N": N}
    densities, methods, seeds = _Distinct(), {}, _Distinct()
    rows_by_split: dict[str, list[dict]] = {s: [] for s in SPLITS}
    report = ConfigReport(OBJECTS, OBJECTS)
    # objects are few enough per shard to collect provenance while streaming; do a cheap attribute pass first
    for o in inputs.objects:
        path = inputs.results.object_file(o.object_id)
        n = dataset_shape(path, "object", S.POINTS)[0]
        if n != N:
            raise InputError(path, S.POINTS, f"N = {N} points (as in the other object files)", n)
        a, _ = read_root(path, "object")
        densities.add(float(a[S.DENSITY]) if S.DENSITY in a else None)
        m = a.get(S.WATERTIGHT_METHOD, "unknown")
        methods[m] = methods.get(m, 0) + 1
        seeds.add(int(a[S.SEED]) if S.SEED in a else None)
        rows_by_split[o.split].append(o)
    meta = {**base_meta, "config": OBJECTS, "kind": OBJECTS, "sizes": sizes,
            "provenance": {"density": densities.values(), "watertight_method": dict(sorted(methods.items())),
                           "ingest_seed": seeds.values()}}
    schema, _ = make_schema(columns, sizes, meta)
    rb = row_bytes(columns, sizes)
    for split in SPLITS:
        objs = rows_by_split[split]
        if not objs:
            continue
        w = SplitWriter(root, OBJECTS, split, schema, len(objs), TARGET_SHARD_BYTES // rb, TARGET_ROW_GROUP_BYTES // rb)
        for o in _progress(objs, f"objects/{split}", len(objs), progress):
            path = inputs.results.object_file(o.object_id)
            r = _object_fields(path)
            if r["object_id"] != o.object_id:
                raise InputError(path, S.OBJECT_ID, f"'{o.object_id}' (the file's name in the object list)", r["object_id"])
            data = {c.name: [r[c.name]] if c.dtype == "string" else np.asarray([r[c.name]]) for c in columns
                    if c.name in r}
            data["split"] = [split]
            data["source_path"] = [o.source_path]
            w.write(_table(columns, schema, data))
        report.files += w.close()
        report.rows[split] = len(objs)
    return report


def _aligned(inputs: BuildInputs, hand: str, object_id: str) -> tuple[np.ndarray, np.ndarray, list[str], Path]:
    """(contact (K,N), part (K,N,Bp), part names, file) of one hand on one object: the filtered file's
    ``aligned/`` group, else the grasps file's."""
    for path in (inputs.results.filtered_file(hand, object_id), inputs.results.grasps_file(hand, object_id)):
        if not path.exists():
            continue
        aligned = read_grasps(path).groups.get("aligned", {})  # a filtered file holds its grasps file's datasets
        if "contact" in aligned and "part" in aligned:
            names = aligned.get("@part_names")
            if names is None:
                raise InputError(path, "aligned@part_names", "an attribute", "missing")
            return (np.asarray(aligned["contact"], np.float32), np.asarray(aligned["part"], np.float32),
                    [str(n) for n in names], path)
    raise InputError(inputs.results.grasps_file(hand, object_id), "aligned/contact",
                     "the aligned robot maps (in the filtered or the grasps file)", "missing")


def export_contacts(inputs: BuildInputs, root: Path, base_meta: dict, progress: bool) -> ConfigReport:
    from ..io.contacts import read_contacts

    N = _n_points(inputs)
    hands = list(inputs.hands)
    # sizes: K per object from the contact files, Bp per hand from the first object's aligned maps
    part_names: dict[str, list[str]] = {}
    Ks: dict[str, int] = {}
    for o in inputs.objects:
        Ks[o.object_id] = int(dataset_shape(inputs.results.contact_file(o.object_id), "contact", "contact")[0])
    for h in hands:
        _, _, names, _ = _aligned(inputs, h, inputs.objects[0].object_id)
        part_names[h] = names
    columns = columns_for(CONTACTS, hands=hands)
    sizes = {"N": N, **{f"B_{h}": len(part_names[h]) for h in hands}}
    meta = {**base_meta, "config": CONTACTS, "kind": CONTACTS, "sizes": sizes, "hands": hands,
            "human_part_names": list(HUMAN_PARTS), "robot_part_names": part_names}
    schema, _ = make_schema(columns, sizes, meta)
    rb = row_bytes(columns, sizes)
    report = ConfigReport(CONTACTS, CONTACTS)
    for split in SPLITS:
        objs = inputs.by_split(split)
        total = sum(Ks[o.object_id] for o in objs)
        if total == 0:
            continue
        w = SplitWriter(root, CONTACTS, split, schema, total, TARGET_SHARD_BYTES // rb, TARGET_ROW_GROUP_BYTES // rb)
        for o in _progress(objs, f"contacts/{split}", len(objs), progress):
            cpath = inputs.results.contact_file(o.object_id)
            maps = read_contacts(cpath, n_points=N)
            K = maps.count
            data = {"object_id": [o.object_id] * K, "split": [split] * K, "map_index": np.arange(K, dtype=np.int64),
                    "contact": maps.contact, "part": maps.part}
            for h in hands:
                c, p, names, apath = _aligned(inputs, h, o.object_id)
                if names != part_names[h]:
                    raise InputError(apath, "aligned@part_names", f"{part_names[h]} (as for the other objects)", names)
                if c.shape != (K, N) or p.shape != (K, N, len(names)):
                    raise InputError(apath, "aligned/part", f"shapes (K,N) and (K,N,{len(names)}) with K={K}, N={N} "
                                     "(one aligned map per human map)", (c.shape, p.shape))
                data[f"aligned_contact_{h}"] = c
                data[f"aligned_part_{h}"] = p
            w.write(_table(columns, schema, data))
        report.files += w.close()
        report.rows[split] = total
    return report


# ----------------------------------------------------------------------------- the build


def export_parquet(inputs: BuildInputs, root: Path, default_config: str | None = None,
                   progress: bool = True) -> list[ConfigReport]:
    """Write every config's shards under ``root`` (which should be empty)."""
    default = default_config or inputs.hands[0]
    if default not in inputs.hands:
        raise InputError(None, "default_config", f"one of the hands {inputs.hands}", default)
    base = {"format": FORMAT_VERSION, "software": software_versions(), "default_config": default,
            "hands": list(inputs.hands)}
    reports = []
    for h in inputs.hands:
        log.info("exporting grasps of %s", h)
        reports.append(export_grasps(inputs, h, root, base, progress))
    log.info("exporting objects")
    reports.append(export_objects(inputs, root, base, progress))
    log.info("exporting contact maps")
    reports.append(export_contacts(inputs, root, base, progress))
    for r in reports:
        log.info("%s: %s rows in %d files", r.config, ", ".join(f"{s} {n}" for s, n in r.rows.items()), len(r.files))
    return reports


def build_dataset(results: str | Path, object_list: str | Path, out: str | Path, hands: Sequence[str] | None = None,
                  *, stats_dir: str | Path | None = None, render: bool = True, default_config: str | None = None,
                  card_options: dict | None = None, progress: bool = True) -> list[ConfigReport]:
    """Filtered + object + contact files -> ``out/`` (parquet shards and, with ``render``, the card)."""
    inputs = collect_inputs(results, object_list, hands)
    out = Path(out)
    with atomic_dir(out) as tmp:
        reports = export_parquet(inputs, tmp, default_config, progress)
        if render:
            from .card import render_card

            render_card(tmp, stats_dir=stats_dir if stats_dir is not None else inputs.results.stats_dir,
                        **(card_options or {}))
        publishable(tmp)
    return reports


def publishable(root: Path) -> None:
    """Give the folder and its files the umask's usual modes (temporary folders and files are created 0700/0600)."""
    import os

    mask = os.umask(0)
    os.umask(mask)
    for p in [root, *root.rglob("*")]:
        p.chmod((0o777 if p.is_dir() else 0o666) & ~mask)
