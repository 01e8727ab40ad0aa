"""Where every stage file lives in a results folder: the one layout that the workflow
(``workflow/rules/common.smk``) and the Python code (the dataset build, the paper's tables) share.

A *setting* is a level of its own (the paper's tables: docs/paper_tables.md)::

    {results}/objects/{object}.h5, contacts/{object}.h5     shared by every setting and hand
    {results}/grasps/{hand}/{object}.h5, filtered/...        the default run (setting None)
    {results}/config/{stage}.yaml                            the default run's stage settings
    {results}/paper/{setting}/grasps/{hand}/{object}.h5      one setting of the tables
    {results}/paper/{setting}/filtered/{hand}/{object}.h5
    {results}/paper/{setting}/config/optimize.yaml           that setting's optimiser settings
    {results}/paper/timing/{hand}.json, tables.md, tables.json, plots/
    {results}/shards/{stage}/[{hand}/]{shard}.json           a shard job's manifest (cedex.io.manifest)
    {results}/paper/{setting}/shards/{stage}/{hand}/{shard}.json

Paths are strings joined with '/' (what Snakemake takes). Ground floor: the standard library only.
"""

from __future__ import annotations

from dataclasses import dataclass

PAPER_DIR = "paper"
TABLE_PLOTS = ("success_by_setting.png", "ablations.png")


@dataclass(frozen=True)
class ResultsLayout:
    """The paths of one results folder ``root``."""

    root: str = "results"

    def base(self, setting: str | None = None) -> str:
        """The folder of a setting's grasps, filtered files and settings (``root`` for the default run)."""
        return self.root if setting is None else f"{self.root}/{PAPER_DIR}/{setting}"

    # ------------------------------------------------------------------ stage files
    def object_file(self, object_id: str) -> str:
        return f"{self.root}/objects/{object_id}.h5"

    def contact_file(self, object_id: str) -> str:
        return f"{self.root}/contacts/{object_id}.h5"

    def human_contact_file(self, object_id: str) -> str:
        return f"{self.root}/human_contacts/{object_id}.h5"

    def human_report_file(self, object_id: str) -> str:
        return f"{self.root}/human_contacts/{object_id}.json"

    def grasps_file(self, hand: str, object_id: str, setting: str | None = None) -> str:
        return f"{self.base(setting)}/grasps/{hand}/{object_id}.h5"

    def filtered_file(self, hand: str, object_id: str, setting: str | None = None) -> str:
        return f"{self.base(setting)}/filtered/{hand}/{object_id}.h5"

    def manifest(self, stage: str, shard: str, hand: str | None = None, setting: str | None = None) -> str:
        """The manifest of a shard job (the files it wrote; cedex.io.manifest): ``stage`` is the folder
        of its per-object files (objects, contacts, human_contacts, grasps, filtered)."""
        return f"{self.base(setting)}/shards/{stage}/" + ("" if hand is None else f"{hand}/") + f"{shard}.json"

    def manifest_roots(self) -> list[str]:
        """The folders that hold manifests: the run's and every setting's (``paper/*/shards``)."""
        return [f"{self.root}/shards", f"{self.paper_dir()}"]

    def stage_config(self, stage: str, setting: str | None = None) -> str:
        """The settings file a stage's CLI reads (written by the workflow from the run's config)."""
        return f"{self.base(setting)}/config/{stage}.yaml"

    def shard_cache(self, job: str) -> str:
        """Where a shard job keeps its finished objects when another object fails (cedex.shard_cache)."""
        return f"{self.root}/.shard_cache/{job}"

    def stats_dir(self) -> str:
        return f"{self.root}/stats"

    def audit_file(self, hand: str, object_id: str) -> str:
        return f"{self.root}/audit/{hand}/{object_id}.rrd"

    # ------------------------------------------------------------------ job logs and benchmarks
    def log_file(self, *parts: str, setting: str | None = None) -> str:
        """``logs/{parts...}.log`` (a setting's jobs under ``logs/paper/{setting}/``)."""
        return f"{self._jobs('logs', setting)}/{'/'.join(parts)}.log"

    def benchmark_file(self, *parts: str, setting: str | None = None) -> str:
        """``benchmarks/{parts...}.tsv`` (Snakemake's wall time, memory and CPU time of a job)."""
        return f"{self._jobs('benchmarks', setting)}/{'/'.join(parts)}.tsv"

    def _jobs(self, kind: str, setting: str | None) -> str:
        return f"{self.root}/{kind}" if setting is None else f"{self.root}/{kind}/{PAPER_DIR}/{setting}"

    # ------------------------------------------------------------------ the paper's tables
    def paper_dir(self) -> str:
        return f"{self.root}/{PAPER_DIR}"

    def timing_file(self, hand: str) -> str:
        return f"{self.paper_dir()}/timing/{hand}.json"

    def tables_files(self) -> dict[str, str]:
        """The outputs of the tables' aggregation: md, json and the plots."""
        d = self.paper_dir()
        return {"md": f"{d}/tables.md", "json": f"{d}/tables.json",
                **{p.removesuffix(".png"): f"{d}/plots/{p}" for p in TABLE_PLOTS}}


def job_name(stage: str, hand: str, shard: str, setting: str | None = None) -> str:
    """The name of one shard job (its shard cache folder): ``filter_allegro_s00000`` (default run)
    or ``filter_allegro_s00000_paper`` (setting ``paper`` of the tables)."""
    return f"{stage}_{hand}_{shard}" + ("" if setting is None else f"_{setting}")
