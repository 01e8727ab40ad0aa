# The workflow profile: Snakemake 9 applies profiles/default/ beside the Snakefile to every run of
# this workflow, so the README's plain `snakemake --cores 2 all` gets these settings (with any
# --profile given too; `--workflow-profile none` turns it off).
# - rerun-incomplete: after a hard kill (kill -9, a lost node) the same command reruns the jobs
#   that were running instead of stopping with IncompleteFilesException (outputs are written
#   atomically, so no finished file is lost; the stale lock is cleared by the Snakefile)
# - show-failed-logs: a failed job's log (the stage's error, naming the file and field) is shown
#   on the console, not only Snakemake's CalledProcessError
rerun-incomplete: true
show-failed-logs: true
printshellcmds: true
