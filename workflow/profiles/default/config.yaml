# Local runs: snakemake --profile workflow/profiles/default all
# (the same as `snakemake --cores 2 all` plus a memory budget; rerun-incomplete and
# show-failed-logs come from the workflow profile, profiles/default/, on every run)
cores: 2
keep-going: false
# memory Snakemake may hand out to jobs at once (each optimize job asks for 3 GB)
resources:
  - mem_mb=12000
default-resources:
  - mem_mb=2000
