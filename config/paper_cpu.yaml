# The reduced tables this project measured on 2 CPU cores (docs/paper_results.md):
#   snakemake --cores 2 paper_tables --configfile config/paper.yaml config/paper_cpu.yaml
# An overlay on config/paper.yaml: the paper's 200 iterations, smaller batches (4 maps x 8
# initial poses per object, 2 kept per map: 8 grasps per hand, object and setting), Table I on
# Barrett, Allegro and Shadow (the hands of the published averages), Tables III and IV on
# Allegro only (the faithful hand-agnostic loss costs about 27x the aligned one on a CPU).
results: results/paper_cpu
hands: [barrett, allegro, shadow]
contact:
  maps: 4
optimize:
  n_init: 8
  top_k: 2
  iterations: 200
paper:
  split: test
  ablation_hands: [allegro]
