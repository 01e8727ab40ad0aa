# The selection study on train objects (docs/paper_results.md, "Why the kept grasps are chosen by
# quality"): every candidate kept (top_k = n_init) with its pre-simulation tests recorded, so that
# any selection rule can be scored offline on the same simulated grasps
# (tests/benchmarks/selection_offline.py). Train objects only: the test objects stay unseen.
#   snakemake --cores 2 --configfile config/paper.yaml config/selection_train.yaml -- \
#     results/selection_train/paper/default/filtered/{hand}/{object}.h5 ...   (each hand x object below;
#   the command with the loop that lists them is in docs/paper_results.md)
results: results/selection_train
hands: [barrett, allegro, shadow]
contact:
  maps: 4
optimize:
  n_init: 8
  top_k: 8
  iterations: 200
paper:
  objects: [cube_m, box_l, cylinder_m, torus_m, pyramid_m, sphere_m, ellipsoid_m, pb_duck, pb_teddy,
            pb_random_000, pb_random_008, pb_random_100]
  settings: [default]
  timing: {enabled: false}
