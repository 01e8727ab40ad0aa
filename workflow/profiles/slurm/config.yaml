# SLURM clusters: snakemake --profile workflow/profiles/slurm all
# Needs the executor plugin (pip install snakemake-executor-plugin-slurm) and a shared
# filesystem; run it on a login node (inside tmux/screen: Snakemake submits and waits).
# Replace the account and partition placeholders; see README "Running on a SLURM cluster".
executor: slurm
jobs: 200                   # jobs queued or running at once
latency-wait: 60            # s to wait for output files to appear on the shared filesystem
retries: 1                  # resubmit a failed job once (e.g. a node failure)
rerun-incomplete: true
keep-going: true
printshellcmds: true
show-failed-logs: true
max-jobs-per-timespan: "50/1s"
default-resources:
  slurm_account: "YOUR_ACCOUNT"       # placeholder: sbatch --account
  slurm_partition: "YOUR_PARTITION"   # placeholder: sbatch --partition
  mem_mb: 4000
  runtime: 60                         # minutes
  cpus_per_task: 1
# per-rule overrides; the rules declare threads, mem_mb, runtime (and gpu=1 for the tensor
# stages when config device is cuda). The shard jobs are the rules prepare_objects,
# human_synthesize, sample_contacts, optimize and filter (optimize_paper and filter_paper for
# the tables), one job per [hand x] shard: set them here, or per stage in the workflow config,
# e.g. `resources: {optimize: {slurm_partition: gpu, runtime: 240}}`.
set-resources:
  package:
    mem_mb: 16000
    runtime: 120
  train_contact:
    mem_mb: 16000
    runtime: 480
# with device: cuda, GPU jobs go to a GPU partition, e.g.
#   train_contact:
#     slurm_partition: "YOUR_GPU_PARTITION"
#     gpu: 1
