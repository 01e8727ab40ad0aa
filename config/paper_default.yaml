# Table I on the default run's own settings (docs/paper_results.md):
#   snakemake --cores 2 paper_tables --configfile config/paper_default.yaml
# An overlay on config/config.yaml: the default run's hands, sizes (4 maps x 16 poses -> 3 kept per
# map), selection and penetration phase, in its results folder (it shares the run's object files and
# contact maps, and adds results/paper/{default,paper}/). Two settings: `default` (this project's
# method as the run configures it: its `quality` selection) and `paper` (the same candidates' setting
# with the paper's lowest-energy selection). Tables III and IV need their settings
# (config/paper.yaml, config/paper_cpu.yaml); the timed run is off.
paper:
  split: test                   # the 7 test objects of config/objects.tsv
  settings: [default, paper]
  timing:
    enabled: false
