# CEDex: cross-embodiment dexterous grasp synthesis, one Snakemake DAG.
# Usage: snakemake --cores 2 all            (the embedded default config)
#        snakemake --cores 2 all --configfile my.yaml
#        snakemake --profile workflow/profiles/slurm all
#
# objects -> [human grasps -> contact CVAE training] -> contact maps -> optimize (hand x shard)
#         -> filter (hand x shard) -> stats -> package (dataset + card, checked) -> audit -> all
# The paper's tables are a separate target: snakemake --cores 2 paper_tables (docs/paper_tables.md)
from snakemake.utils import min_version

min_version("9.0")

import sys
from pathlib import Path

from snakemake.exceptions import WorkflowError

from cedex.errors import CedexError
from cedex.run_lock import clear_stale_locks, forget_run, record_run
from cedex.settings import read_yaml

if clear_stale_locks():  # a run killed hard left its lock: the same command resumes (cedex.run_lock)
    print("Removed the lock of a killed run (.snakemake/locks); resuming.", file=sys.stderr)

if Path("config/config.yaml").is_file():  # Snakemake's own message names neither the file nor the line
    try:
        read_yaml("config/config.yaml")
    except CedexError as e:
        raise WorkflowError(f"Error in the config file: {e}") from None


configfile: "config/config.yaml"


include: "workflow/rules/common.smk"
include: "workflow/rules/objects.smk"
include: "workflow/rules/hands.smk"
include: "workflow/rules/contacts.smk"
include: "workflow/rules/optimize.smk"
include: "workflow/rules/filter.smk"
include: "workflow/rules/stats.smk"
include: "workflow/rules/package.smk"
include: "workflow/rules/audit.smk"
include: "workflow/rules/paper.smk"


onstart:
    record_run()


onsuccess:
    forget_run()


onerror:
    forget_run()


rule all:
    default_target: True
    input:
        # every stage's shard manifests: the per-object files they list are products (deleting one
        # removes its manifest when the DAG is built, so its job and what depends on it rerun)
        object_manifests(),
        contact_manifests(),
        grasps_manifests(),
        filtered_manifests(),
        hand_urdfs(),
        hand_stats_files(),
        stats_summary_files(),
        f"{RESULTS}/dataset/README.md",
        audit_files(),
    localrule: True
