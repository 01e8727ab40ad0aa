"""The dataset card: ``results/dataset/README.md``, rendered and checked.

:func:`render_card` rebuilds the card from the Jinja templates in ``dataset_card/``,
the parquet files (their schema, row counts and the ``cedex`` metadata every shard
carries) and the statistics recomputed from them; the stats stage's PNG plots
(``results/stats/*.png``) are added when present.

Figures: the card must render on the Hugging Face Hub, and the dataset folder
holds only parquet and the card, so figures are embedded in the card as
``data:image/png;base64`` images by default (about 20-40 kB each). Every figure's
numbers are also in the statistics table, so a renderer that drops data URIs
loses no information. With ``figure_base_url`` (and ``figure_dir``) the PNGs
are written outside the dataset folder instead and linked by URL, for a
publisher that uploads them elsewhere.

:func:`check_card` returns the problems it finds (an empty list when the card is
right): the YAML header is valid dataset-card metadata (parsed with
``huggingface_hub.DatasetCard`` and with the ``datasets`` parsers that
``load_dataset`` uses, plus CEDex's own checks), every parquet column is documented
and every documented column exists (with its dtype and shape), the statistics
table matches the statistics recomputed from the parquet files, and the
configs' ``data_files`` match the files.
"""

from __future__ import annotations

import base64
import importlib.util
import json
import logging
import re
from dataclasses import dataclass, field
from pathlib import Path

import pyarrow.parquet as pq
import yaml

from ..errors import InputError
from ..human_parts import HUMAN_PARTS
from ..io.atomic import write_text_atomic
from .columns import (CONTACTS, FORCE_PHASES, GRASPS, MUJOCO, OBJECTS, ROBUSTNESS, Column, arrow_leaf_and_shape,
                      columns_for, parse_shape_text)
from .metadata import read_cedex_metadata
from .layout import CARD_NAME, SPLITS, config_shards, other_files, parquet_files, split_pattern
from .stats import (AGREEMENT_COLUMNS, ALL, DEXGRASPBENCH_COLUMNS, NA, ROBUSTNESS_COLUMNS, STAT_COLUMNS, TableRow,
                    dataset_statistics, dexgraspbench_table, engine_agreement, format_stat, robustness_table,
                    size_category, total_grasps)

log = logging.getLogger(__name__)

DEFAULT_LICENSE = "mit"
DEFAULT_PRETTY_NAME = "CEDex cross-embodiment dexterous grasps"
TAGS = ["robotics", "grasping", "dexterous-grasping", "grasp-synthesis", "cross-embodiment", "robot-hands",
        "contact-maps", "physics-simulation", "point-cloud", "cedex"]
KNOWN_LICENSES = {
    "apache-2.0", "mit", "bsd-2-clause", "bsd-3-clause", "cc0-1.0", "cc-by-4.0", "cc-by-sa-4.0", "cc-by-nc-4.0",
    "cc-by-nc-sa-4.0", "cc-by-nd-4.0", "cc-by-nc-nd-4.0", "cc-by-3.0", "cc-by-sa-3.0", "odc-by", "odbl", "pddl",
    "cdla-permissive-2.0", "cdla-sharing-1.0", "gpl-3.0", "lgpl-3.0", "agpl-3.0", "mpl-2.0", "unlicense",
    "openrail", "other", "unknown",
}
MAX_EMBED_BYTES = 512 << 10
COLUMNS_BEGIN = re.compile(r"<!--\s*cedex:columns\s+configs=\"(?P<configs>[^\"]*)\"\s*-->")
COLUMNS_END = "<!-- /cedex:columns -->"
STATS_BEGIN = "<!-- cedex:stats -->"
STATS_END = "<!-- /cedex:stats -->"
COLUMN_HEADERS = ("column", "dtype", "shape", "unit", "frame", "description")


# ----------------------------------------------------------------------------- where the templates are


def card_templates_dir() -> Path:
    """``dataset_card/`` of the source checkout, or ``cedex/_data/dataset_card`` in a wheel."""
    from ..resources import _PKG, _REPO

    for c in (_REPO / "dataset_card", _PKG / "_data" / "dataset_card"):
        if (c / "templates").is_dir():
            return c
    raise InputError(_REPO / "dataset_card", "templates", "the dataset card templates folder", "missing")


def _load_figures_module(card_dir: Path):
    path = card_dir / "figures.py"
    spec = importlib.util.spec_from_file_location("cedex_dataset_card_figures", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


# ----------------------------------------------------------------------------- reading the dataset


@dataclass
class ConfigInfo:
    """One config as found on disk: its kind, metadata, schema and per-split files and rows."""

    name: str
    kind: str
    meta: dict
    schema: object  # pa.Schema
    splits: dict[str, dict] = field(default_factory=dict)  # split -> {files, rows, num_bytes, download_size}

    @property
    def rows(self) -> int:
        return sum(s["rows"] for s in self.splits.values())

    def features(self):
        from datasets import Features

        return Features.from_arrow_schema(self.schema)

    def documented_columns(self) -> list[Column]:
        """The column docs for this config's kind, in the parquet file's column order."""
        spec = {c.name: c for c in columns_for(self.kind, energy_terms=self.meta.get("energy_terms", ()),
                                                hands=self.meta.get("hands", ()),
                                                features=self.meta.get("features", ()))}
        names = list(self.schema.names)
        missing = [n for n in names if n not in spec]
        if missing:
            raise InputError(None, f"config {self.name}", "columns this version of CEDex documents",
                             f"undocumented columns {missing} (written by another version?)")
        return [spec[n] for n in names]


def scan_dataset(root: str | Path) -> list[ConfigInfo]:
    """The configs under ``root/data/``: hands first (in the build's order), then objects, contacts."""
    root = Path(root)
    shards = config_shards(root)
    if not shards:
        raise InputError(root, "data", "parquet shards data/{config}/{split}-*.parquet", "none")
    infos = []
    for name, splits in shards.items():
        first = root / sorted(splits[next(iter(sorted(splits)))])[0]
        meta = read_cedex_metadata(first)
        if not meta:
            raise InputError(first, "cedex", "the cedex parquet metadata (written by `cedex dataset build`)", "missing")
        info = ConfigInfo(name, meta.get("kind", "?"), meta, pq.read_schema(first))
        for split in SPLITS:
            files = sorted(splits.get(split, []))
            if not files:
                continue
            rows = nbytes = size = 0
            for rel in files:
                md = pq.ParquetFile(root / rel).metadata
                rows += md.num_rows
                nbytes += sum(md.row_group(i).total_byte_size for i in range(md.num_row_groups))
                size += (root / rel).stat().st_size
            info.splits[split] = {"files": files, "rows": rows, "num_bytes": nbytes, "download_size": size}
        infos.append(info)
    hands_order = next((i.meta.get("hands") for i in infos if i.meta.get("hands")), [])
    rank = {h: k for k, h in enumerate(hands_order)}
    kind_rank = {GRASPS: 0, OBJECTS: 1, CONTACTS: 2}
    infos.sort(key=lambda i: (kind_rank.get(i.kind, 3), rank.get(i.name, len(rank)), i.name))
    return infos


# ----------------------------------------------------------------------------- the YAML header


def card_metadata(infos: list[ConfigInfo], n_grasps: int, license: str, pretty_name: str) -> dict:
    from datasets import DatasetInfo, SplitDict, SplitInfo

    default = next((i.meta.get("default_config") for i in infos if i.meta.get("default_config")), None)
    configs, dataset_info = [], []
    for info in infos:
        entry = {"config_name": info.name,
                 "data_files": [{"split": s, "path": split_pattern(info.name, s)} for s in info.splits]}
        if info.name == default:
            entry["default"] = True
        configs.append(entry)
        sd = SplitDict()
        for s, v in info.splits.items():
            sd.add(SplitInfo(name=s, num_bytes=v["num_bytes"], num_examples=v["rows"]))
        di = DatasetInfo(features=info.features(), splits=sd,
                         download_size=sum(v["download_size"] for v in info.splits.values()),
                         dataset_size=sum(v["num_bytes"] for v in info.splits.values()))
        dataset_info.append({"config_name": info.name, **di._to_yaml_dict()})
    return {
        "license": license,
        "pretty_name": pretty_name,
        "task_categories": ["robotics"],
        "tags": TAGS,
        "size_categories": [size_category(n_grasps)],
        "configs": configs,
        "dataset_info": dataset_info,
    }


# ----------------------------------------------------------------------------- rendering


def _cell(text) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _column_rows(cols: list[Column]) -> list[list[str]]:
    return [[f"`{c.name}`", c.dtype, f"`{c.shape_text}`", c.unit or "-", c.frame or "-", c.doc] for c in cols]


def _png_markdown(fig: dict, base_url: str | None, figure_dir: Path | None) -> str:
    if base_url:
        if figure_dir is not None:
            figure_dir.mkdir(parents=True, exist_ok=True)
            (figure_dir / f"{fig['name']}.png").write_bytes(fig["png"])
        return f"![{fig['alt']}]({base_url.rstrip('/')}/{fig['name']}.png)"
    data = base64.b64encode(fig["png"]).decode()
    return f"![{fig['alt']}](data:image/png;base64,{data})"


def _stats_dicts(stats) -> list[dict]:
    return [{"config": s.config, "split": s.split, **s.values, "displacement_hist": list(s.displacement_hist)}
            for s in stats]


def _stats_stage_figures(stats_dir: Path | None, base_url, figure_dir) -> list[dict]:
    out = []
    if stats_dir is None or not Path(stats_dir).is_dir():
        return out
    for p in sorted(Path(stats_dir).glob("*.png")):
        data = p.read_bytes()
        title = p.stem.replace("_", " ")
        fig = {"name": f"stats_{p.stem}", "png": data, "alt": f"stats stage plot: {title}"}
        if len(data) > MAX_EMBED_BYTES and not base_url:
            md = f"*(not embedded: `{p.name}` is {len(data) // 1024} kB; see `results/stats/{p.name}`)*"
        else:
            md = _png_markdown(fig, base_url, figure_dir)
        out.append({"title": title, "file": p.name, "markdown": md})
    return out


def _stats_stage_summary(stats_dir: Path | None, stats) -> dict | None:
    """The stats stage's ``summary.json`` as table rows (numbers the parquet files cannot give: surface coverage,
    penetration quantiles, the paper's reference success rate); a warning is logged where its grasp counts
    differ from the parquet files' (the two were made from different filtered files)."""
    path = Path(stats_dir) / "summary.json" if stats_dir else None
    if path is None or not path.is_file():
        return None
    try:
        data = json.loads(path.read_text())
    except ValueError:
        log.warning("%s: not JSON; the card leaves it out", path)
        return None
    hands = data.get("hands") or {}
    counts = {s.config: s.values for s in stats if s.split == ALL}

    def pct(v):
        return NA if v is None else f"{100 * float(v):.1f}"

    def mm(v):
        return NA if v is None else f"{1000 * float(v):.2f}"

    rows = []
    for hand, h in sorted(hands.items()):
        mine = counts.get(hand)
        if mine is not None and (h.get("n_grasps"), h.get("n_success")) != (mine["grasps"], mine["successful"]):
            log.warning("%s: %s has %s grasps / %s successful, the parquet files %s / %s", path, hand,
                        h.get("n_grasps"), h.get("n_success"), mine["grasps"], mine["successful"])
        reasons = ", ".join(f"{k} {v}" for k, v in sorted((h.get("failure_reasons") or {}).items()) if k)
        rows.append([hand, pct(h.get("coverage")), mm(h.get("penetration_mean_m")), mm(h.get("penetration_p90_m")),
                     pct(h.get("reference_success_rate")), reasons or "-"])
    ref = data.get("reference") or {}
    return {"file": path.name, "rows": rows, "source": ref.get("source", "")}


def _column_groups(infos: list[ConfigInfo]) -> list[dict]:
    """Hand configs with the same columns share one table."""
    groups: dict[tuple, dict] = {}
    for info in infos:
        if info.kind != GRASPS:
            continue
        cols = info.documented_columns()
        key = tuple((c.name, c.shape) for c in cols)
        g = groups.setdefault(key, {"configs": [], "rows": _column_rows(cols)})
        g["configs"].append(info.name)
    return list(groups.values())


def _threshold(infos: list[ConfigInfo]) -> float:
    """The physics test's displacement threshold (m) as the filtered files record it (0.02 when they do not)."""
    for info in infos:
        for attrs in info.meta.get("provenance", {}).get("filtered_attrs", []):
            v = attrs.get("displacement_threshold")
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                return float(v)
    return 0.02


def card_context(root: Path, stats_dir: Path | None, *, license: str, pretty_name: str,
                 figure_base_url: str | None, figure_dir: Path | None) -> dict:
    infos = scan_dataset(root)
    stats = dataset_statistics(root)
    n_grasps = total_grasps(stats)
    meta = card_metadata(infos, n_grasps, license, pretty_name)
    header = yaml.safe_dump(meta, sort_keys=False, allow_unicode=True, width=4096, default_flow_style=False)
    figures_mod = _load_figures_module(card_templates_dir())
    figures = []
    for fig in figures_mod.render_figures(_stats_dicts(stats), threshold_m=_threshold(infos)):
        figures.append({**{k: v for k, v in fig.items() if k != "png"},
                        "markdown": _png_markdown(fig, figure_base_url, figure_dir)})
    hands = [i for i in infos if i.kind == GRASPS]
    objects = next((i for i in infos if i.kind == OBJECTS), None)
    contacts = next((i for i in infos if i.kind == CONTACTS), None)
    software = next((i.meta.get("software") for i in infos if i.meta.get("software")), {})
    robot_parts = contacts.meta.get("robot_part_names", {}) if contacts else {}
    hand_rows = []
    for h in hands:
        hand_rows.append({
            "name": h.name, "dof": h.meta.get("sizes", {}).get("D"), "joint_names": h.meta.get("joint_names", []),
            "parts": robot_parts.get(h.name, []), "splits": {s: v["rows"] for s, v in h.splits.items()},
            "files": sum(len(v["files"]) for v in h.splits.values()),
            "energy_terms": h.meta.get("energy_terms", []),
            "directions": h.meta.get("directions", list(FORCE_PHASES)),
            "provenance": h.meta.get("provenance", {}),
        })
    stat_rows = [[s.config, s.split] + [s.formatted()[k] for k, _, _ in STAT_COLUMNS] for s in stats]
    return {
        "header": header.rstrip("\n"),
        "meta": meta,
        "pretty_name": pretty_name,
        "license": license,
        "configs": infos,
        "hands": hand_rows,
        "objects": objects,
        "contacts": contacts,
        "n_grasps": n_grasps,
        "n_objects": objects.rows if objects else 0,
        "n_maps": contacts.rows if contacts else 0,
        "n_points": (objects.meta.get("sizes", {}).get("N") if objects else None),
        "grasp_groups": _column_groups(infos),
        "object_rows": _column_rows(objects.documented_columns()) if objects else [],
        "contact_rows": _column_rows(contacts.documented_columns()) if contacts else [],
        "column_headers": COLUMN_HEADERS,
        "stat_headers": ["config", "split"] + [h for _, h, _ in STAT_COLUMNS],
        "stat_rows": stat_rows,
        "figures": figures,
        "stats_stage_figures": _stats_stage_figures(stats_dir, figure_base_url, figure_dir),
        "stats_stage_summary": _stats_stage_summary(stats_dir, stats),
        "software": software,
        "human_parts": list(HUMAN_PARTS),
        "force_phases": next((h["directions"] for h in hand_rows), list(FORCE_PHASES)),
        "threshold_cm": _threshold(infos) * 100,
        "default_config": next((c["config_name"] for c in meta["configs"] if c.get("default")), None),
        "columns_begin": lambda configs: f'<!-- cedex:columns configs="{",".join(configs)}" -->',
        "columns_end": COLUMNS_END,
        "stats_begin": STATS_BEGIN,
        "stats_end": STATS_END,
        "tables": {"agreement": _table_context(AGREEMENT_TABLE, engine_agreement(root)),
                   "robustness": _table_context(ROBUSTNESS_TABLE, robustness_table(root)),
                   "dexgraspbench": _table_context(DEXGRASPBENCH_TABLE, dexgraspbench_table(root))},
        "robustness_settings": _robustness_settings(infos),
        "mujoco_hands": [h.name for h in hands if MUJOCO in h.meta.get("features", [])],
        "robustness_hands": [h.name for h in hands if ROBUSTNESS in h.meta.get("features", [])],
    }


def _table_context(table: CheckedTable, rows: list[TableRow]) -> dict:
    """A checked table for the template: markers, headers and formatted rows (no rows: the section is left out)."""
    return {"begin": table.begin, "end": table.end, "headers": table.headers,
            "rows": [r.cells(table.columns) for r in rows]}


def _robustness_settings(infos: list[ConfigInfo]) -> list[dict]:
    """The distinct robustness settings the filtered files record (``robustness_config``)."""
    out = []
    for info in infos:
        for attrs in info.meta.get("provenance", {}).get("filtered_attrs", []):
            v = attrs.get("robustness_config")
            if isinstance(v, dict) and v not in out:
                out.append(v)
    return out


def _environment(card_dir: Path):
    import jinja2

    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(card_dir / "templates")),
        undefined=jinja2.StrictUndefined, keep_trailing_newline=True, trim_blocks=True, lstrip_blocks=True,
        autoescape=False,
    )
    env.filters["cell"] = _cell
    env.filters["tojson_pretty"] = lambda v: json.dumps(v, indent=2, sort_keys=True)
    env.filters["yaml"] = lambda v: yaml.safe_dump(v, sort_keys=True, default_flow_style=False, width=4096).rstrip()
    return env


def render_card_text(root: str | Path, stats_dir: str | Path | None = None, *, license: str = DEFAULT_LICENSE,
                     pretty_name: str = DEFAULT_PRETTY_NAME, figure_base_url: str | None = None,
                     figure_dir: str | Path | None = None, templates: str | Path | None = None) -> str:
    card_dir = Path(templates) if templates else card_templates_dir()
    ctx = card_context(Path(root), Path(stats_dir) if stats_dir else None, license=license, pretty_name=pretty_name,
                       figure_base_url=figure_base_url, figure_dir=Path(figure_dir) if figure_dir else None)
    text = _environment(card_dir).get_template("README.md.j2").render(**ctx)
    return re.sub(r"\n{3,}", "\n\n", text)


def render_card(root: str | Path, stats_dir: str | Path | None = None, **options) -> Path:
    """Write ``root/README.md`` (atomically) and return its path."""
    text = render_card_text(root, stats_dir, **options)
    out = Path(root) / CARD_NAME
    write_text_atomic(out, text)
    _umask_mode(out)
    log.info("wrote %s (%d kB)", out, len(text.encode()) // 1024)
    return out


def _umask_mode(path: Path) -> None:
    """Temporary files are created 0600; give the card the umask's usual mode."""
    import os

    mask = os.umask(0)
    os.umask(mask)
    path.chmod(0o666 & ~mask)


# ----------------------------------------------------------------------------- checking


def split_front_matter(text: str) -> tuple[str | None, str]:
    m = re.match(r"^---\r?\n(.*?)\r?\n---\r?\n", text, flags=re.S)
    if not m:
        return None, text
    return m.group(1), text[m.end():]


def _md_table(lines: list[str]) -> list[list[str]]:
    """Rows of the first markdown table in ``lines`` (header row included, separator dropped)."""
    rows = []
    for ln in lines:
        s = ln.strip()
        if not s.startswith("|"):
            if rows:
                break
            continue
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", s.strip("|"))]
        if all(re.fullmatch(r":?-{2,}:?", c) for c in cells if c):
            continue
        rows.append([c.replace("\\|", "|") for c in cells])
    return rows


def documented_columns(body: str) -> dict[str, dict[str, dict]]:
    """``{config: {column: {dtype, shape}}}`` from the card's columns tables."""
    out: dict[str, dict[str, dict]] = {}
    lines = body.splitlines()
    i = 0
    while i < len(lines):
        m = COLUMNS_BEGIN.search(lines[i])
        if not m:
            i += 1
            continue
        j = i + 1
        while j < len(lines) and COLUMNS_END not in lines[j]:
            j += 1
        rows = _md_table(lines[i + 1:j])
        header = [h.lower() for h in rows[0]] if rows else []
        for cfg in [c.strip() for c in m["configs"].split(",") if c.strip()]:
            cols = out.setdefault(cfg, {})
            for r in rows[1:]:
                rec = dict(zip(header, r))
                name = rec.get("column", "").strip("`").strip()
                if name:
                    cols[name] = {"dtype": rec.get("dtype", ""), "shape": rec.get("shape", "")}
        i = j + 1
    return out


def _num(text: str):
    t = text.strip().strip("*").strip()
    if t == NA:
        return None
    try:
        return float(t.replace(",", ""))
    except ValueError:
        return "unparsable"


def _check_header(card_path: Path, text: str, infos: list[ConfigInfo], root: Path, n_grasps: int) -> list[str]:
    problems: list[str] = []
    p = lambda msg: problems.append(f"{card_path}: {msg}")  # noqa: E731
    front, _ = split_front_matter(text)
    if front is None:
        p("YAML header: expected a metadata block between '---' lines at the top, got none")
        return problems
    try:
        from huggingface_hub import DatasetCard

        card = DatasetCard(text, ignore_metadata_errors=False)
        data = card.data
    except Exception as e:  # noqa: BLE001 - any parse error is a card problem
        p(f"YAML header: not valid dataset-card metadata ({type(e).__name__}: {e})")
        return problems
    meta = data.to_dict()
    for key in ("license", "pretty_name", "task_categories", "tags", "size_categories", "configs", "dataset_info"):
        if not meta.get(key):
            p(f"YAML header: field '{key}' is missing or empty")
    lic = meta.get("license")
    for l_ in ([lic] if isinstance(lic, str) else lic or []):
        if l_ not in KNOWN_LICENSES:
            p(f"YAML header: field 'license': expected a Hub licence identifier, got {l_!r}")
    if "robotics" not in (meta.get("task_categories") or []):
        p("YAML header: field 'task_categories': expected it to include 'robotics'")
    want_size = size_category(n_grasps)
    if meta.get("size_categories") and want_size not in meta["size_categories"]:
        p(f"YAML header: field 'size_categories': the dataset has {n_grasps} grasps ({want_size}), "
          f"got {meta['size_categories']}")
    try:
        from datasets.utils.metadata import MetadataConfigs

        mc = MetadataConfigs.from_dataset_card_data(data)
    except Exception as e:  # noqa: BLE001
        p(f"YAML header: field 'configs': not valid for `datasets` ({e})")
        mc = {}
    try:
        from datasets.info import DatasetInfosDict

        dinfos = DatasetInfosDict.from_dataset_card_data(data)
    except Exception as e:  # noqa: BLE001
        p(f"YAML header: field 'dataset_info': not valid for `datasets` ({e})")
        dinfos = {}
    by_name = {i.name: i for i in infos}
    defaults = [n for n, c in mc.items() if c.get("default")]
    if len(defaults) != 1:
        p(f"YAML header: field 'configs': expected exactly one config with 'default: true', got {defaults}")
    # data_files <-> files
    claimed: dict[str, str] = {}
    for name, cfg in mc.items():
        if name not in by_name:
            p(f"YAML header: config '{name}' has no parquet files under data/{name}/")
        df = cfg.get("data_files")
        entries = df if isinstance(df, list) else [df]
        for e in entries:
            if not isinstance(e, dict):
                p(f"YAML header: config '{name}': expected data_files entries with 'split' and 'path', got {e!r}")
                continue
            paths = e["path"] if isinstance(e["path"], list) else [e["path"]]
            matched = sorted({f.relative_to(root).as_posix() for pat in paths for f in root.glob(pat) if f.is_file()})
            if not matched:
                p(f"YAML header: config '{name}', split '{e['split']}': data_files {paths} match no file")
            for f in matched:
                if f in claimed:
                    p(f"YAML header: config '{name}': file {f} is also claimed by {claimed[f]}")
                claimed[f] = f"config '{name}' split '{e['split']}'"
            real = by_name.get(name)
            if real is not None:
                want = real.splits.get(e["split"], {}).get("files", [])
                if matched and matched != want:
                    p(f"YAML header: config '{name}', split '{e['split']}': data_files match {matched}, "
                      f"but the split's files are {want}")
    for name in by_name:
        if name not in mc:
            p(f"YAML header: config '{name}' (files under data/{name}/) is not listed in 'configs'")
    for f in parquet_files(root):
        if f not in claimed:
            p(f"YAML header: file {f} is matched by no config's data_files")
    for f in other_files(root):
        p(f"dataset folder: {f} is neither parquet nor the card (only those belong in the folder)")
    # dataset_info <-> parquet schema and row counts
    for name, real in by_name.items():
        di = dinfos.get(name)
        if di is None:
            p(f"YAML header: config '{name}' has no 'dataset_info' entry")
            continue
        feats = real.features()
        if di.features is None:
            p(f"YAML header: dataset_info of config '{name}': 'features' missing")
        else:
            for col in feats:
                if col not in di.features:
                    p(f"YAML header: dataset_info of config '{name}': column '{col}' is in the parquet files "
                      "but not in 'features'")
                elif di.features[col] != feats[col]:
                    p(f"YAML header: dataset_info of config '{name}': column '{col}': features say "
                      f"{di.features[col]}, the parquet files have {feats[col]}")
            for col in di.features:
                if col not in feats:
                    p(f"YAML header: dataset_info of config '{name}': column '{col}' is in 'features' "
                      "but not in the parquet files")
        splits = di.splits or {}
        for s, v in real.splits.items():
            if s not in splits:
                p(f"YAML header: dataset_info of config '{name}': split '{s}' missing")
            elif splits[s].num_examples != v["rows"]:
                p(f"YAML header: dataset_info of config '{name}', split '{s}': num_examples "
                  f"{splits[s].num_examples}, the parquet files have {v['rows']} rows")
        for s in splits:
            if s not in real.splits:
                p(f"YAML header: dataset_info of config '{name}': split '{s}' has no files")
        size = sum(v["download_size"] for v in real.splits.values())
        if di.download_size is not None and di.download_size != size:
            p(f"YAML header: dataset_info of config '{name}': download_size {di.download_size}, "
              f"the files take {size} bytes")
    return problems


def _check_columns(card_path: Path, body: str, infos: list[ConfigInfo]) -> list[str]:
    problems = []
    docs = documented_columns(body)
    for info in infos:
        doc = docs.get(info.name)
        if doc is None:
            problems.append(f"{card_path}: config '{info.name}': no columns table documents it")
            continue
        symbols: dict[str, int] = {}
        for f in info.schema:
            if f.name not in doc:
                problems.append(f"{card_path}: config '{info.name}': column '{f.name}' is in the parquet files "
                                "but not documented in the card")
                continue
            dtype, shape = arrow_leaf_and_shape(f.type)
            d = doc[f.name]
            if d["dtype"].strip("`") != dtype:
                problems.append(f"{card_path}: config '{info.name}': column '{f.name}': the card says dtype "
                                f"{d['dtype']!r}, the parquet files have {dtype!r}")
            want = parse_shape_text(d["shape"])
            if want is None:
                problems.append(f"{card_path}: config '{info.name}': column '{f.name}': shape {d['shape']!r} "
                                "does not parse (expected e.g. [], [3], [D], [N, 3])")
                continue
            ok = len(want) == len(shape)
            for w, g in zip(want, shape):
                if not ok:
                    break
                if isinstance(w, int):
                    ok = w == g
                else:
                    ok = symbols.setdefault(w, g) == g
            if not ok:
                problems.append(f"{card_path}: config '{info.name}': column '{f.name}': the card says shape "
                                f"{d['shape']}, the parquet files have {list(shape)} "
                                f"(symbols so far: {symbols})")
        for name in doc:
            if name not in info.schema.names:
                problems.append(f"{card_path}: config '{info.name}': column '{name}' is documented in the card "
                                "but not in the parquet files")
    for cfg in docs:
        if cfg not in {i.name for i in infos}:
            problems.append(f"{card_path}: the card documents config '{cfg}', which has no parquet files")
    return problems


@dataclass(frozen=True)
class CheckedTable:
    """A card table that ``cedex card check`` compares with the data: found between ``begin`` and ``end``, its rows
    keyed by the leading ``key_names`` cells, then one cell per ``columns`` entry ((key, header, decimals))."""

    title: str
    begin: str
    end: str
    key_names: tuple[str, ...]
    columns: tuple

    @property
    def headers(self) -> list[str]:
        return list(self.key_names) + [h for _, h, _ in self.columns]

    def found(self, body: str) -> tuple[list[str], list[list[str]]] | None:
        """(header, rows) of the card's table, None when its markers are missing."""
        if self.begin not in body:
            return None
        rows = _md_table(body.split(self.begin, 1)[1].split(self.end, 1)[0].splitlines())
        return (rows[0], rows[1:]) if rows else ([], [])

    def check(self, card_path: Path, body: str, computed: list[TableRow], required: bool = True) -> list[str]:
        """Problems of the card's table against ``computed`` (a missing table is one unless not ``required`` and
        nothing was computed)."""
        problems: list[str] = []
        p = lambda msg: problems.append(f"{card_path}: {self.title}: {msg}")  # noqa: E731
        found = self.found(body)
        if found is None:
            if required or computed:
                p(f"missing (expected it between '{self.begin}' and '{self.end}')")
            return problems
        header, rows = found
        if [h.strip() for h in header] != self.headers:
            p(f"expected the columns {self.headers}, got {header}")
            return problems
        data = {r.key: r for r in computed}
        n = len(self.key_names)
        where = lambda key: ", ".join(f"{k} '{v}'" for k, v in zip(self.key_names, key))  # noqa: E731
        seen = set()
        for r in rows:
            key = tuple(c.strip("`") for c in r[:n])
            seen.add(key)
            row = data.get(key)
            if row is None:
                p(f"row {where(key)} is not in the data")
                continue
            for (k, h, dec), cell in zip(self.columns, r[n:]):
                card_v, data_txt = _num(cell), format_stat(row.values[k], dec)
                if card_v == "unparsable":
                    p(f"{where(key)}, column '{h}': {cell!r} is not a number")
                elif (card_v is None) != (data_txt == NA) or (
                        card_v is not None and abs(card_v - float(data_txt)) > 0.5 * 10 ** -dec + 1e-9):
                    p(f"{where(key)}, column '{h}': the card says {cell}, the data gives {data_txt}")
        for key in data:
            if key not in seen:
                p(f"no row for {where(key)}")
        return problems


STATS_TABLE = CheckedTable("statistics table", STATS_BEGIN, STATS_END, ("config", "split"), STAT_COLUMNS)
AGREEMENT_TABLE = CheckedTable("engine agreement table", "<!-- cedex:agreement -->", "<!-- /cedex:agreement -->",
                               ("config", "profile"), AGREEMENT_COLUMNS)
ROBUSTNESS_TABLE = CheckedTable("robustness table", "<!-- cedex:robustness -->", "<!-- /cedex:robustness -->",
                                ("config",), ROBUSTNESS_COLUMNS)
DEXGRASPBENCH_TABLE = CheckedTable("DexGraspBench table", "<!-- cedex:dexgraspbench -->", "<!-- /cedex:dexgraspbench -->",
                                   ("config",), DEXGRASPBENCH_COLUMNS)


def _stat_table_rows(stats) -> list[TableRow]:
    return [TableRow((s.config, s.split), s.values) for s in stats]


def check_card(root: str | Path) -> list[str]:
    """Every problem of ``root/README.md`` against the parquet files (empty when it is right)."""
    root = Path(root)
    card_path = root / CARD_NAME
    if not card_path.is_file():
        return [f"{card_path}: expected the dataset card, got no such file"]
    text = card_path.read_text(encoding="utf-8")
    try:
        infos = scan_dataset(root)
    except InputError as e:
        return [str(e)]
    stats = dataset_statistics(root)
    _, body = split_front_matter(text)
    problems = _check_header(card_path, text, infos, root, total_grasps(stats))
    problems += _check_columns(card_path, body, infos)
    problems += STATS_TABLE.check(card_path, body, _stat_table_rows(stats))
    problems += AGREEMENT_TABLE.check(card_path, body, engine_agreement(root), required=False)
    problems += ROBUSTNESS_TABLE.check(card_path, body, robustness_table(root), required=False)
    problems += DEXGRASPBENCH_TABLE.check(card_path, body, dexgraspbench_table(root), required=False)
    return problems
