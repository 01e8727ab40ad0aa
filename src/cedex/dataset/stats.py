"""The card's statistics, recomputed from the parquet files (streamed by row group).

Per hand config and split (``train``, ``test`` and ``all``): objects, grasps,
successful grasps, success and strict-success rates, diversity and joint
diversity of the successful grasps, mean initial penetration, and a histogram of
each simulated grasp's largest displacement over the force phases.

Diversity (docs/design.md): the standard deviation, across the successful grasps, of
each dimension of [wrist xyz (m), wrist Euler XYZ (rad), joints (rad)] in the
object frame, averaged over the dimensions; joint diversity averages the joint
dimensions only. The standard deviation is the sample one (ddof = 1, as
``torch.std`` in the reference implementations); fewer than two successful grasps
give no value; grasps of all objects of a hand pool into one set. The grasp vectors
are :func:`cedex.metrics.grasp_vectors` (the definitions of :mod:`cedex.metrics`,
which the stats stage uses too), accumulated in one streaming pass.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

from ..metrics import grasp_vectors
from .columns import GRASPS
from .metadata import read_cedex_metadata
from .layout import SPLITS, config_shards

ALL = "all"
#: displacement histogram bin edges (m): 1 mm bins to 5 cm, then one overflow bin
DISPLACEMENT_EDGES = np.concatenate([np.arange(0.0, 0.0501, 0.0025), [np.inf]])

#: (key, table header, decimals) of the statistics table, in column order
STAT_COLUMNS = (
    ("objects", "objects", 0),
    ("grasps", "grasps", 0),
    ("successful", "successful", 0),
    ("success_pct", "success (%)", 1),
    ("strict_pct", "strict success (%)", 1),
    ("diversity", "diversity (rad)", 3),
    ("joint_diversity", "joint diversity (rad)", 3),
    ("penetration_mm", "mean penetration (mm)", 2),
)
NA = "n/a"


@dataclass
class Moments:
    """Running count, mean and M2 per dimension (Chan et al.'s parallel update), float64."""

    n: int = 0
    mean: np.ndarray | None = None
    m2: np.ndarray | None = None

    def add(self, x: np.ndarray) -> None:
        if len(x) == 0:
            return
        x = np.asarray(x, np.float64)
        nb, mb = len(x), x.mean(0)
        m2b = ((x - mb) ** 2).sum(0)
        if self.n == 0:
            self.n, self.mean, self.m2 = nb, mb, m2b
            return
        n = self.n + nb
        d = mb - self.mean
        self.mean = self.mean + d * nb / n
        self.m2 = self.m2 + m2b + d * d * self.n * nb / n
        self.n = n

    def merge(self, other: "Moments") -> "Moments":
        out = Moments(self.n, None if self.mean is None else self.mean.copy(), None if self.m2 is None else self.m2.copy())
        if other.n:
            if out.n == 0:
                return Moments(other.n, other.mean.copy(), other.m2.copy())
            n = out.n + other.n
            d = other.mean - out.mean
            out.mean = out.mean + d * other.n / n
            out.m2 = out.m2 + other.m2 + d * d * out.n * other.n / n
            out.n = n
        return out

    def std(self) -> np.ndarray | None:
        return None if self.n < 2 else np.sqrt(self.m2 / (self.n - 1))


@dataclass
class Accumulator:
    objects: set = field(default_factory=set)
    grasps: int = 0
    successful: int = 0
    strict: int = 0
    penetration_sum: float = 0.0
    moments: Moments = field(default_factory=Moments)
    hist: np.ndarray = field(default_factory=lambda: np.zeros(len(DISPLACEMENT_EDGES) - 1, np.int64))

    def merge(self, o: "Accumulator") -> "Accumulator":
        return Accumulator(self.objects | o.objects, self.grasps + o.grasps, self.successful + o.successful,
                           self.strict + o.strict, self.penetration_sum + o.penetration_sum,
                           self.moments.merge(o.moments), self.hist + o.hist)


@dataclass(frozen=True)
class SplitStats:
    config: str
    split: str
    values: dict  # key of STAT_COLUMNS -> number or None
    dof: int
    displacement_hist: tuple[int, ...]

    def formatted(self) -> dict[str, str]:
        return {k: format_stat(self.values[k], dec) for k, _, dec in STAT_COLUMNS}


def format_stat(value, decimals: int) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return NA
    return f"{int(value)}" if decimals == 0 else f"{float(value):.{decimals}f}"


STAT_INPUT_COLUMNS = ["object_id", "success", "success_strict", "wrist_pos", "wrist_quat_wxyz", "q",
                      "penetration_m", "displacement_m"]


def _fixed(col) -> np.ndarray:
    """A fixed-size-list column -> (rows, n) numpy."""
    arr = col.combine_chunks() if hasattr(col, "combine_chunks") else col
    n = arr.type.list_size
    return np.asarray(arr.flatten().to_numpy(zero_copy_only=False)).reshape(-1, n)


def accumulate_file(path: Path, acc: Accumulator) -> int:
    """Add one grasp shard to ``acc``; returns the number of joints D."""
    pf = pq.ParquetFile(path)
    D = pf.schema_arrow.field("q").type.list_size
    for i in range(pf.num_row_groups):
        t = pf.read_row_group(i, columns=STAT_INPUT_COLUMNS)
        succ = t["success"].to_numpy(zero_copy_only=False).astype(bool)
        strict = t["success_strict"].to_numpy(zero_copy_only=False).astype(bool)
        acc.objects.update(t["object_id"].to_pylist())
        acc.grasps += t.num_rows
        acc.successful += int(succ.sum())
        acc.strict += int(strict.sum())
        acc.penetration_sum += float(np.asarray(t["penetration_m"].to_numpy(zero_copy_only=False), np.float64).sum())
        disp = _fixed(t["displacement_m"]).astype(np.float64)
        simulated = np.isfinite(disp).any(axis=1)  # grasps rejected before simulation have no displacement
        if simulated.any():
            acc.hist += np.histogram(np.nanmax(disp[simulated], axis=1), bins=DISPLACEMENT_EDGES)[0]
        if succ.any():
            x = grasp_vectors(_fixed(t["wrist_pos"])[succ], _fixed(t["wrist_quat_wxyz"])[succ], _fixed(t["q"])[succ])
            acc.moments.add(x)
    return D


def _values(acc: Accumulator, D: int) -> dict:
    std = acc.moments.std()
    g = acc.grasps
    return {
        "objects": len(acc.objects),
        "grasps": g,
        "successful": acc.successful,
        "success_pct": 100.0 * acc.successful / g if g else None,
        "strict_pct": 100.0 * acc.strict / g if g else None,
        "diversity": float(std.mean()) if std is not None else None,
        "joint_diversity": float(std[6:].mean()) if std is not None and D > 0 else None,
        "penetration_mm": 1000.0 * acc.penetration_sum / g if g else None,
    }


def grasp_configs(root: str | Path) -> list[str]:
    """Configs under ``data/`` whose shards are grasp configs (one per hand), sorted."""
    out = []
    for config, splits in sorted(config_shards(root).items()):
        first = next(iter(sorted(f for fs in splits.values() for f in fs)))
        if read_cedex_metadata(Path(root) / first).get("kind") == GRASPS:
            out.append(config)
    return out


def dataset_statistics(root: str | Path) -> list[SplitStats]:
    """One :class:`SplitStats` per (hand config, split present) plus ``all`` per hand."""
    root = Path(root)
    shards = config_shards(root)
    out: list[SplitStats] = []
    for config in grasp_configs(root):
        per_split: dict[str, Accumulator] = {}
        D = 0
        for split in SPLITS:
            files = shards[config].get(split, [])
            if not files:
                continue
            acc = Accumulator()
            for rel in files:
                D = accumulate_file(root / rel, acc)
            per_split[split] = acc
        total = Accumulator()
        for split, acc in per_split.items():
            out.append(SplitStats(config, split, _values(acc, D), D, tuple(int(x) for x in acc.hist)))
            total = total.merge(acc)
        out.append(SplitStats(config, ALL, _values(total, D), D, tuple(int(x) for x in total.hist)))
    return out


def total_grasps(stats: list[SplitStats]) -> int:
    return sum(s.values["grasps"] for s in stats if s.split == ALL)


def size_category(n: int) -> str:
    """Hugging Face's ``size_categories`` value for ``n`` rows."""
    bounds = [(1_000, "n<1K"), (10_000, "1K<n<10K"), (100_000, "10K<n<100K"), (1_000_000, "100K<n<1M"),
              (10_000_000, "1M<n<10M"), (100_000_000, "10M<n<100M"), (1_000_000_000, "100M<n<1B"),
              (10_000_000_000, "1B<n<10B"), (100_000_000_000, "10B<n<100B"), (1_000_000_000_000, "100B<n<1T")]
    for b, name in bounds:
        if n < b:
            return name
    return "n>1T"


# ----------------------------------------------------------------------------- optional columns' tables

#: (key, table header, decimals) of the engine agreement table: one row per (hand config, profile)
AGREEMENT_COLUMNS = (
    ("grasps", "grasps", 0),
    ("pybullet_pct", "pybullet success (%)", 1),
    ("mujoco_pct", "MuJoCo success (%)", 1),
    ("agree_pct", "agreement (%)", 1),
    ("only_pybullet", "held in pybullet only", 0),
    ("only_mujoco", "held in MuJoCo only", 0),
)
#: (key, table header, decimals) of the robustness table: one row per hand config
ROBUSTNESS_COLUMNS = (
    ("grasps", "grasps", 0),
    ("measured", "measured", 0),
    ("mean", "mean robustness", 3),
    ("robust_pct", "robustness 1 (%)", 1),
)
#: (key, table header, decimals) of the DexGraspBench table: one row per hand config
DEXGRASPBENCH_COLUMNS = (
    ("grasps", "grasps", 0),
    ("sixdir_pct", "six-direction success (%)", 1),
    ("dexgraspbench_pct", "DexGraspBench success (%)", 1),
    ("both_pct", "held in both (%)", 1),
    ("only_sixdir", "held in the six-direction test only", 0),
    ("only_dexgraspbench", "held in DexGraspBench only", 0),
)
#: profile -> (MuJoCo's flag, the agreement column)
PROFILES = {"reference": ("success_mujoco", "engines_agree"),
            "strict": ("success_strict_mujoco", "engines_agree_strict")}


@dataclass(frozen=True)
class TableRow:
    """One row of a checked card table: ``key`` (its leading text cells) and ``values`` (key -> number or None)."""

    key: tuple[str, ...]
    values: dict

    def cells(self, columns) -> list[str]:
        return list(self.key) + [format_stat(self.values[k], dec) for k, _, dec in columns]


def _column_arrays(root: Path, config: str, names: list[str]) -> dict[str, np.ndarray] | None:
    """The scalar columns ``names`` of a hand config over all its shards (None where its schema lacks one)."""
    files = [f for fs in config_shards(root)[config].values() for f in sorted(fs)]
    parts: dict[str, list] = {n: [] for n in names}
    for rel in files:
        pf = pq.ParquetFile(root / rel)
        if any(n not in pf.schema_arrow.names for n in names):
            return None
        for i in range(pf.num_row_groups):
            t = pf.read_row_group(i, columns=names)
            for n in names:
                parts[n].append(t[n].to_numpy(zero_copy_only=False))
    return {n: np.concatenate(v) if v else np.zeros(0) for n, v in parts.items()}


def _pct(count: int, total: int) -> float | None:
    return 100.0 * count / total if total else None


def engine_agreement(root: str | Path) -> list[TableRow]:
    """Per hand config with MuJoCo's columns and profile: pybullet's and MuJoCo's success rates, the share of grasps
    where they agree and the two kinds of disagreement. pybullet's flag is recovered from the columns
    (``engines_agree`` is pybullet == MuJoCo), so it is right under every ``success_rule``."""
    root = Path(root)
    rows = []
    for config in grasp_configs(root):
        names = [c for pair in PROFILES.values() for c in pair]
        cols = _column_arrays(root, config, names)
        if cols is None:
            continue
        for profile, (mj_name, agree_name) in PROFILES.items():
            mj, agree = cols[mj_name].astype(bool), cols[agree_name].astype(bool)
            pb = agree == mj
            g = len(mj)
            rows.append(TableRow((config, profile), {
                "grasps": g, "pybullet_pct": _pct(int(pb.sum()), g), "mujoco_pct": _pct(int(mj.sum()), g),
                "agree_pct": _pct(int(agree.sum()), g), "only_pybullet": int((pb & ~mj).sum()),
                "only_mujoco": int((mj & ~pb).sum())}))
    return rows


def robustness_table(root: str | Path) -> list[TableRow]:
    """Per hand config with the ``robustness`` column: grasps, grasps it was measured on (finite), its mean over
    those, and the share of them that held under every perturbation."""
    root = Path(root)
    rows = []
    for config in grasp_configs(root):
        cols = _column_arrays(root, config, ["robustness"])
        if cols is None:
            continue
        r = cols["robustness"].astype(np.float64)
        m = r[np.isfinite(r)]
        rows.append(TableRow((config,), {"grasps": len(r), "measured": len(m),
                                          "mean": float(m.mean()) if len(m) else None,
                                          "robust_pct": _pct(int((m >= 1.0).sum()), len(m))}))
    return rows


def dexgraspbench_table(root: str | Path) -> list[TableRow]:
    """Per hand config with ``success_dexgraspbench``: the two test families side by side on the same grasps,
    the six-direction test's reference flag (``success``) against DexGraspBench's, and where they part."""
    root = Path(root)
    rows = []
    for config in grasp_configs(root):
        cols = _column_arrays(root, config, ["success", "success_dexgraspbench"])
        if cols is None:
            continue
        six, dgb = cols["success"].astype(bool), cols["success_dexgraspbench"].astype(bool)
        g = len(six)
        rows.append(TableRow((config,), {
            "grasps": g, "sixdir_pct": _pct(int(six.sum()), g), "dexgraspbench_pct": _pct(int(dgb.sum()), g),
            "both_pct": _pct(int((six & dgb).sum()), g), "only_sixdir": int((six & ~dgb).sum()),
            "only_dexgraspbench": int((dgb & ~six).sum())}))
    return rows
