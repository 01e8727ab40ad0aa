# The embedded default run: `snakemake --cores 2 all` (about 21-24 minutes on a 2-core laptop CPU: README, "The workflow").
# Every key is checked against workflow/schemas/config.schema.yaml.
seed: 0
device: cpu          # cuda: optimize (and the CVAE stages) run on the GPU and ask Snakemake for one
results: results
objects: config/objects.tsv   # 28 objects: 21 train, 7 test (the split is by object)
# The four hands of the paper's tables; LEAP is one more line: - leap
hands:
  - barrett
  - allegro
  - shadow
  - robotiq3f
shard_size: 8        # objects per ingest / optimize / filter job (larger for lists of over 8 x max_shards objects)
threads:
  optimize: 1
  filter: 1
ingest:
  n_points: 2048
  sdf_resolution: 64
  density: 500.0
contact:
  checkpoint: shipped   # shipped | trained | path/to/checkpoint.pt
  maps: 4               # K contact maps per object
optimize:
  n_init: 16            # M initial poses per map (on the 21 train objects, T = 2: 82.3 % held instead of 67.3 % with 4,
                        # 75.4 % with 8: README, "The workflow")
  top_k: 3              # T grasps kept per map (by the pre-simulation tests, then energy) -> K x T = 12 grasps per hand x
                        # object; on the train objects the third held 88 % (T = 2: 91.7 % kept held, 3: 90.4 %, 4: 88.8 %),
                        # 1171 held instead of 795 for 1.5 x the grasps tested and the same optimisation: README, "The workflow"
  selection_friction: 0.3   # the selection's force-closure test with friction 0.3 (OptimizeConfig's default 1.0): on the
                        # train objects 84.4 % held instead of 82.3 % (0.5: 83.8 %): README, "The workflow"
  selection_pool: object    # a map with fewer than top_k candidates that pass (not too deep, in force closure) fills its
                        # rest with the object's other maps' passing ones (OptimizeConfig's default: map); on the train
                        # objects Robotiq-3F's kept grasps held 76.8 % instead of 66.1 % (pybullet with its former
                        # 1 mm collision margin; 56.0 % without it): README, "The workflow"
  iterations: 200       # the paper's
  contact_points: 512   # the contact loss's pairs on 512 farthest-point sites of the 2048 points (null: all;
                        # on the 21 train objects 68.8 % instead of 65.6 % held, at 200 instead of 100 iterations
                        # and fewer job-seconds: README, "The workflow")
  penetration_iterations: 120   # the penetration phase (30 before, OptimizeConfig's default), each grasp stopping at the
  penetration_freeze: true      # first step it has no penetration left (below: or at most a tolerance); on the 21 train
                                # objects at T = 2 89.1 -> 91.5 % held (Allegro 85.7 -> 91.7, Shadow 91.1 -> 94.6; 120 steps unfrozen 89.7 %, Robotiq-3F
                                # 86.9 -> 79.2 %): README, "The workflow"
  penetration_tolerance: 0.001  # a frozen grasp stops once its penetration energy (depths in m summed) is at most this
                                # (OptimizeConfig's default 0: none left); on the 21 train objects at T = 3 90.4 -> 91.5 %
                                # held (Robotiq-3F 84.9 -> 90.5 %); the whole run's optimize 1651 -> 1414 job-s:
                                # README, "The workflow"
sim:                    # the physics test: the reference protocol (src/cedex/sim/protocol.py), in pybullet
                        # (the reference) and MuJoCo (engines: [pybullet, mujoco], the default); pybullet's six-direction test
                        # alone took 886 instead of 1328 filter job-s and 19.0 instead of 22.1 min in the default run;
  protocols: [six_direction, dexgraspbench]   # and BODex's DexGraspBench in MuJoCo as a third label set
                        # robustness: {perturbations: 4} adds the robustness label (about 2.9x the physics time)
audit:
  per_hand: 1           # one (seeded) test object per hand gets a .rrd
dataset:
  license: mit
