# The paper's tables with this project's simulator (docs/paper_tables.md):
#   snakemake --cores N paper_tables --configfile config/paper.yaml
# An overlay on config/config.yaml (keys here replace its keys). Its own results folder: the
# sizes below differ from the default run's, so the two runs' files never mix.
results: results/paper_run
hands: [barrett, allegro, shadow, robotiq3f, leap]
contact:
  maps: 8                       # human contact maps per object (the shipped CVAE checkpoint)
optimize:                       # every setting's base (paper.overrides change it per setting)
  n_init: 32                    # initial poses per contact map
  top_k: 4                      # kept per map -> 8 x 4 = 32 grasps per hand x object
  iterations: 200               # the paper's
  contact_points: null          # every object point, as the paper (and docs/paper_results.md's runs)
  selection_friction: 1.0       # the force-closure test of docs/paper_results.md's runs (the default run's is 0.3)
  selection_pool: map           # each map its own top_k, as in docs/paper_results.md's runs (the default run's: object)
  penetration_iterations: 120   # the default run's penetration phase (chosen on its train objects: README, "The
  penetration_freeze: true      # workflow"); docs/paper_results.md's runs before 2026-12-25 had 30 steps, unfrozen
paper:
  split: test                   # the tables' objects: the 7 test objects of config/objects.tsv
  # objects: [cube_s, pb_mug]   # or ids instead of the split
  # ablation_hands: [barrett, allegro, shadow]   # hands of Tables III and IV (default: every hand)
  # settings: [default, paper, agnostic, physics_none, physics_spf, physics_spf_erf]
  # overrides: {agnostic: {iterations: 300}}     # optimize keys over a setting's own
  timing:
    enabled: true
    grasps: 64                  # the speed table's unit: 64 grasps
    threads: 1                  # torch threads of the timed run (its job holds every core)
