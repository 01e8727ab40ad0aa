$schema: "https://json-schema.org/draft/2020-12/schema"
description: >-
  CEDex workflow configuration (config/config.yaml). Every mapping is closed
  (additionalProperties: false): an unknown key or a value of the wrong type is an error
  that names it. The per-stage sections (optimize, sim, human, contact.model/train/eval) are
  written to results/config/{stage}.yaml and read by the stage's CLI, which checks them again.
type: object
additionalProperties: false
required: [seed, objects, hands]

$defs:
  posint: {type: integer, minimum: 1}
  nonnegint: {type: integer, minimum: 0}
  posnum: {type: number, exclusiveMinimum: 0}
  nonnegnum: {type: number, minimum: 0}
  fraction: {type: number, minimum: 0, maximum: 1}
  device:
    type: string
    pattern: "^(cpu|auto|cuda(:[0-9]+)?|mps)$"
  intlist: {type: array, items: {type: integer, minimum: 1}}
  numlist: {type: array, items: {type: number, exclusiveMinimum: 0}}
  resources:
    type: object
    additionalProperties: {type: [string, number]}
  sim_profile:
    type: object
    additionalProperties: false
    properties:
      hand_friction: {$ref: "#/$defs/nonnegnum"}
      object_friction: {$ref: "#/$defs/nonnegnum"}
      force_per_mass: {$ref: "#/$defs/nonnegnum"}

properties:
  seed:
    type: integer
    minimum: 0
    description: global seed; every job derives its own from (seed, stage, hand, object)
  device:
    $ref: "#/$defs/device"
    default: cpu
    description: torch device for the tensor stages (cpu, cuda, cuda:1, auto); cuda makes optimize ask for a GPU
  results:
    type: string
    default: results
    description: output folder
  objects:
    type: string
    description: object list TSV (object_id, path, unit, split)
  hands:
    description: >-
      built-in hand names (or names given a file under hand_specs); or a mapping name -> null (built in),
      a spec file, or a URDF/MJCF model (.urdf, .xml, .mjcf) that the workflow onboards
    oneOf:
      - type: array
        minItems: 1
        uniqueItems: true
        items: {type: string, pattern: "^[a-z0-9_]+$"}
      - type: object
        minProperties: 1
        propertyNames: {pattern: "^[a-z0-9_]+$"}
        additionalProperties: {type: ["string", "null"]}
  hand_specs:
    type: object
    additionalProperties: {type: string}
    description: "hand name -> spec file, or a URDF/MJCF model to onboard, for hands that are not built in"
  shard_size:
    $ref: "#/$defs/posint"
    default: 8
    description: objects per ingest, optimize and filter job (at least; see max_shards)
  max_shards:
    $ref: "#/$defs/posint"
    default: 2000
    description: >-
      at most this many shards: a longer object list gets shards of ceil(objects / max_shards)
      objects, so the DAG's jobs (about 10 per shard) stay few enough to build in about a minute
  threads:
    type: object
    additionalProperties: false
    description: threads (cores) each job of a stage asks for
    properties:
      optimize: {$ref: "#/$defs/posint"}
      filter: {$ref: "#/$defs/posint"}
      human: {$ref: "#/$defs/posint"}
      contact_train: {$ref: "#/$defs/posint"}
      contact_sample: {$ref: "#/$defs/posint"}
  ingest:
    type: object
    additionalProperties: false
    properties:
      n_points: {type: integer, minimum: 64}
      sdf_resolution: {type: integer, minimum: 16, maximum: 256}
      density: {type: number, exclusiveMinimum: 0}
      collision: {enum: [auto, coacd, voxel, voxel_fit, split, hull]}

  contact:
    type: object
    additionalProperties: false
    description: the contact CVAE; model/train/eval are the sections of `cedex contact train --config`
    properties:
      checkpoint:
        type: string
        minLength: 1
        default: shipped
        description: >-
          `shipped` (src/cedex/contact/checkpoints/default.pt), `trained` (trained by this run:
          results/contact_model/cvae.pt) or the path of a checkpoint
      maps:
        $ref: "#/$defs/posint"
        default: 64
        description: K, contact maps sampled per object
      train_data:
        enum: [human, synthetic]
        default: human
        description: >-
          with checkpoint trained: `human` (cedex human synthesize on the train objects) or
          `synthetic` (cedex contact synthetic, constructed maps for tests)
      synthetic_maps: {$ref: "#/$defs/posint"}
      model:
        type: object
        additionalProperties: false
        properties:
          n_points: {type: integer, minimum: 16}
          part_names: {type: array, items: {type: string}}
          coord_scale: {$ref: "#/$defs/posnum"}
          sa_npoints: {$ref: "#/$defs/intlist"}
          sa_radii: {$ref: "#/$defs/numlist"}
          sa_nsample: {$ref: "#/$defs/intlist"}
          sa_mlps: {type: array, items: {$ref: "#/$defs/intlist"}}
          global_mlp: {$ref: "#/$defs/intlist"}
          fp_mlps: {type: array, items: {$ref: "#/$defs/intlist"}}
          fourier_bands: {$ref: "#/$defs/nonnegint"}
          decoder_tokens: {$ref: "#/$defs/posint"}
          part_tokens: {$ref: "#/$defs/posint"}
          latent_contact: {$ref: "#/$defs/posint"}
          latent_part: {$ref: "#/$defs/posint"}
          encoder_hidden: {$ref: "#/$defs/posint"}
          decoder_hidden: {$ref: "#/$defs/posint"}
          part_pool_hidden: {$ref: "#/$defs/posint"}
      train:
        type: object
        additionalProperties: false
        properties:
          epochs: {$ref: "#/$defs/posint"}
          steps: {type: [integer, "null"], minimum: 1}
          objects_per_batch: {$ref: "#/$defs/posint"}
          maps_per_object: {$ref: "#/$defs/posint"}
          lr: {$ref: "#/$defs/posnum"}
          lr_final_fraction: {$ref: "#/$defs/fraction"}
          weight_decay: {$ref: "#/$defs/nonnegnum"}
          grad_clip: {$ref: "#/$defs/posnum"}
          contact_loss: {enum: [l1, bce], description: "l1 (the design's) or per-point Bernoulli cross-entropy"}
          contact_weight: {$ref: "#/$defs/nonnegnum"}
          contact_pos_weight: {$ref: "#/$defs/posnum", description: "bce: the weight of the contact term"}
          lambda_part: {$ref: "#/$defs/nonnegnum"}
          lambda_kl: {$ref: "#/$defs/nonnegnum"}
          kl_anneal_fraction: {$ref: "#/$defs/fraction"}
          augment_rotation: {type: boolean}
          fit_prior: {type: boolean, description: "sample from a Gaussian fitted to the training posteriors"}
          calibrate_density: {type: boolean, description: "shift sampled maps' logits to the training data's density"}
          min_thumb_opposition_deg: {type: [number, "null"], minimum: 0, exclusiveMaximum: 180}
          holdout_objects: {type: array, items: {type: string}}
          val_fraction: {type: number, minimum: 0, exclusiveMaximum: 1}
          eval_every: {$ref: "#/$defs/posint"}
          eval_maps_per_object: {$ref: "#/$defs/posint"}
          log_every: {$ref: "#/$defs/posint"}
          seed: {$ref: "#/$defs/nonnegint"}
          device: {$ref: "#/$defs/device"}
      eval:
        type: object
        additionalProperties: false
        properties:
          samples: {$ref: "#/$defs/posint"}
          contact_threshold: {$ref: "#/$defs/fraction"}
          coherence_radius: {$ref: "#/$defs/posnum"}
          coherence_min_points: {$ref: "#/$defs/posint"}
          seed: {$ref: "#/$defs/nonnegint"}
      sample:
        type: object
        additionalProperties: false
        description: "how maps are drawn from the prior (cedex.contact.config.SampleConfig)"
        properties:
          opposed: {type: boolean}
          max_rounds: {$ref: "#/$defs/posint"}
          min_opposition_deg: {type: number, minimum: 0, exclusiveMaximum: 180}
          contact_threshold: {$ref: "#/$defs/fraction"}
          min_points: {$ref: "#/$defs/posint"}

  human:
    type: object
    additionalProperties: false
    description: >-
      settings of `cedex human synthesize` (src/cedex/human/synthesize.py SynthesisConfig); the
      seed is the run's, the workers are threads.human
    properties:
      hand: {type: string}
      grasp_types: {type: array, minItems: 1, items: {type: string}}
      n_init: {$ref: "#/$defs/posint"}
      attempts_per_type: {$ref: "#/$defs/posint"}
      iterations: {$ref: "#/$defs/nonnegint"}
      penetration_iterations: {$ref: "#/$defs/nonnegint"}
      preshape: {$ref: "#/$defs/fraction"}
      preshape_noise: {$ref: "#/$defs/nonnegnum"}
      weights:
        type: object
        description: energy weights (touch, closure, posture, spf, erf, srf, joint_limit)
        additionalProperties: {$ref: "#/$defs/nonnegnum"}
      lr_position: {$ref: "#/$defs/posnum"}
      lr_rotation: {$ref: "#/$defs/posnum"}
      lr_joints: {$ref: "#/$defs/posnum"}
      contact:
        type: object
        description: the capsule contact definition (caps_top, caps_bot, caps_rad, decay, chunk)
      contact_surface_spacing: {$ref: "#/$defs/posnum"}
      min_contact_points: {$ref: "#/$defs/nonnegint"}
      sim:
        type: object
        description: physics-test overrides for the human hand (the sim section's keys)
      device: {$ref: "#/$defs/device"}
      dtype: {enum: [float32, float64]}

  optimize:
    type: object
    additionalProperties: false
    description: settings of `cedex optimize` (src/cedex/optimize/config.py OptimizeConfig)
    properties:
      n_init:
        $ref: "#/$defs/posint"
        description: M, initial wrist poses per contact map
      batch_poses:
        type: integer
        minimum: 1
        maximum: 65536
        description: >-
          most grasps optimised together: the contact maps (M grasps each, at least one map per
          batch) of all objects of a shard share batches up to this size
      iterations: {$ref: "#/$defs/nonnegint"}
      penetration_iterations: {$ref: "#/$defs/nonnegint"}
      penetration_freeze:
        type: boolean
        description: >-
          a grasp stops moving in the penetration phase once it has no penetration left (its
          penetration energy is 0, or at most penetration_tolerance); the phase ends when every
          grasp of the batch has stopped
      penetration_tolerance:
        type: number
        minimum: 0
        description: >-
          with penetration_freeze, a grasp stops once its penetration energy is at most this
          (0: once it has no penetration left)
      prune_at:
        type: [integer, "null"]
        minimum: 1
        description: >-
          successive halving: after this many main-phase steps each contact map goes on optimising
          only its prune_keep lowest-energy grasps (the others keep their parameters and still face
          the selection); null: every grasp runs every step
      prune_keep:
        type: [integer, "null"]
        minimum: 1
        description: >-
          with prune_at, the grasps of each contact map that go on (at least top_k, at most n_init)
      penetration_probe_points: {$ref: "#/$defs/posint"}
      penetration_probe_candidates:
        $ref: "#/$defs/posint"
        description: object probe points per grasp tested against the hand (broad phase)
      penetration_lr_scale:
        type: [number, "null"]
        exclusiveMinimum: 0
        description: learning rates of the penetration phase / the main ones (null = lr_final_fraction)
      hand_points: {type: [integer, "null"], minimum: 1}
      top_k:
        $ref: "#/$defs/posint"
        description: T, grasps kept per contact map (at most n_init)
      selection:
        enum: [quality, energy]
        description: "energy: the T lowest energies; quality: pre-simulation tests first (penetration, force closure, links in contact), then energy"
      selection_max_penetration: {$ref: "#/$defs/nonnegnum", description: "m; deeper grasps rank last"}
      selection_contact_distance: {$ref: "#/$defs/nonnegnum", description: "m; hand points this close to the surface are contacts"}
      selection_friction: {$ref: "#/$defs/nonnegnum", description: friction coefficient of the force-closure test}
      selection_penetration_step:
        type: [number, "null"]
        exclusiveMinimum: 0
        description: "m of penetration that count as one hand link fewer in contact (null: links only)"
      selection_mapped_parts:
        type: boolean
        description: "rank grasps that leave a mapped part away from the object last but for depth (off: counted under quality/ only)"
      selection_pool:
        enum: [map, object]
        description: "map: each map keeps its top_k of its own candidates; object: a map with fewer passing ones fills its rest from the object's other maps"
      lr_position: {$ref: "#/$defs/posnum"}
      lr_rotation: {$ref: "#/$defs/posnum"}
      lr_joints: {$ref: "#/$defs/posnum"}
      lr_final_fraction: {$ref: "#/$defs/fraction"}
      weights:
        type: object
        additionalProperties: false
        properties:
          contact: {$ref: "#/$defs/nonnegnum"}
          spf: {$ref: "#/$defs/nonnegnum"}
          erf: {$ref: "#/$defs/nonnegnum"}
          srf: {$ref: "#/$defs/nonnegnum"}
          joint_limit: {$ref: "#/$defs/nonnegnum"}
      spf_threshold: {$ref: "#/$defs/posnum"}
      spf_eta: {$ref: "#/$defs/nonnegnum"}
      contact_threshold: {$ref: "#/$defs/posnum"}
      contact_points:
        type: [integer, "null"]
        minimum: 1
        description: "the contact loss's pairs on this many farthest-point sites of the object (null: every point)"
      alignment: {enum: [aligned, agnostic]}
      physics_losses: {enum: [none, spf, spf_erf, all]}
      seed: {$ref: "#/$defs/nonnegint"}
      device: {$ref: "#/$defs/device"}
      dtype: {enum: [float32, float64]}

  sim:
    type: object
    additionalProperties: false
    description: settings of `cedex filter` (src/cedex/sim/protocol.py SimConfig)
    properties:
      time_step: {$ref: "#/$defs/posnum"}
      substeps: {$ref: "#/$defs/posint"}
      close_duration: {$ref: "#/$defs/posnum"}
      force_duration: {$ref: "#/$defs/posnum"}
      directions:
        type: array
        minItems: 1
        items: {enum: ["+x", "-x", "+y", "-y", "+z", "-z"]}
      displacement_threshold: {$ref: "#/$defs/posnum"}
      drive:
        type: object
        additionalProperties: false
        properties:
          stiffness: {$ref: "#/$defs/posnum"}
          damping: {$ref: "#/$defs/posnum"}
          max_force: {$ref: "#/$defs/posnum"}
          max_force_prismatic: {$ref: "#/$defs/posnum"}
          velocity_gain: {$ref: "#/$defs/nonnegnum"}
          armature: {$ref: "#/$defs/nonnegnum", description: "kg m^2 added to every finger joint (MuJoCo only)"}
      solver_iterations: {$ref: "#/$defs/posint"}
      force_substeps: {anyOf: [{$ref: "#/$defs/posint"}, {type: "null"}], description: "physics steps a control step in the force phases (pybullet; null: substeps)"}
      force_solver_iterations: {anyOf: [{$ref: "#/$defs/posint"}, {type: "null"}], description: "pybullet's solver iterations in the force phases (null: solver_iterations)"}
      friction_anchor: {type: boolean}
      open_delta: {anyOf: [{$ref: "#/$defs/fraction"}, {type: "null"}]}
      close_delta: {anyOf: [{$ref: "#/$defs/fraction"}, {type: "null"}]}
      density: {anyOf: [{$ref: "#/$defs/posnum"}, {type: "null"}]}
      max_penetration: {anyOf: [{$ref: "#/$defs/posnum"}, {type: "null"}]}
      max_linear_speed: {$ref: "#/$defs/posnum"}
      max_angular_speed: {$ref: "#/$defs/posnum"}
      stop_on_failure: {type: boolean}
      stop_at_threshold: {type: boolean, description: "with stop_on_failure: a failing phase ends at the control step its displacement reaches the threshold"}
      settle_steps: {$ref: "#/$defs/nonnegint", description: "a force phase ends once the object and joints moved under their settle tolerances over this many control steps (0: off)"}
      settle_tolerance: {$ref: "#/$defs/posnum", description: "m: the object's position, see settle_steps"}
      settle_angle_tolerance: {anyOf: [{$ref: "#/$defs/posnum"}, {type: "null"}], description: "rad: the object's orientation (null: settle_tolerance)"}
      settle_joint_tolerance: {anyOf: [{$ref: "#/$defs/posnum"}, {type: "null"}], description: "rad: every revolute joint (null: settle_tolerance; prismatic joints are held to settle_tolerance, m)"}
      contact_distance: {$ref: "#/$defs/posnum"}
      engines:
        type: array
        minItems: 1
        uniqueItems: true
        items: {enum: [pybullet, mujoco]}
        contains: {const: pybullet}
        description: "simulators of the six-direction test (default both; pybullet is the reference; mujoco adds mujoco/* to the filtered files)"
      success_rule:
        enum: [pybullet, mujoco, both]
        description: "which engine decides success (both: held in both; mujoco needs it in engines)"
      protocols:
        type: array
        minItems: 1
        uniqueItems: true
        items: {enum: [six_direction, dexgraspbench]}
        contains: {const: six_direction}
        description: "label sets: six_direction (the contract's, always) and dexgraspbench (BODex's benchmark in MuJoCo: dexgraspbench/* in the filtered files)"
      mujoco_impratio: {type: number, minimum: 1, description: "MuJoCo's friction-to-normal impedance ratio (elliptic cones)"}
      mujoco_condim: {enum: [3, 4, 6], description: "MuJoCo's contact dimension (4: with torsional friction)"}
      robustness:
        type: object
        additionalProperties: false
        description: "a robustness label per held grasp: share of seeded perturbations still holding in pybullet (src/cedex/sim/robustness.py)"
        properties:
          perturbations: {type: integer, minimum: 0, maximum: 64, description: "perturbations per held grasp (0: no label)"}
          wrist_shift: {type: number, minimum: 0, maximum: 0.005, description: "m the wrist moves, in a seeded random direction"}
          mass_change: {type: number, minimum: 0, maximum: 0.9, description: "fraction of the mass added (even perturbations) or removed (odd)"}
          seed: {$ref: "#/$defs/nonnegint"}
      reference: {$ref: "#/$defs/sim_profile"}
      strict: {$ref: "#/$defs/sim_profile"}

  audit:
    type: object
    additionalProperties: false
    description: which (hand, object) pairs get a rerun recording
    properties:
      pairs:
        type: array
        items: {type: string, pattern: "^[a-z0-9_]+/[A-Za-z0-9_.-]+$"}
        description: explicit HAND/OBJECT pairs (replaces per_hand)
      per_hand:
        $ref: "#/$defs/nonnegint"
        default: 1
        description: objects drawn per hand (seeded; test objects first)
      max_grasps: {$ref: "#/$defs/posint"}
      trajectory:
        type: boolean
        default: true
        description: the audited pairs' physics test also records the object's trajectory

  dataset:
    type: object
    additionalProperties: false
    properties:
      license: {type: string}
      pretty_name: {type: string}
      default_config: {type: string, description: "the hand marked default (default: the first hand)"}

  resources:
    type: object
    additionalProperties: false
    description: >-
      extra or replaced job resources per stage (every shard job of the stage), e.g.
      optimize: {slurm_partition: gpu, runtime: 120, mem_mb: 8000}
    properties:
      prepare: {$ref: "#/$defs/resources"}
      human: {$ref: "#/$defs/resources"}
      contact_synthetic: {$ref: "#/$defs/resources"}
      contact_train: {$ref: "#/$defs/resources"}
      contact_sample: {$ref: "#/$defs/resources"}
      optimize: {$ref: "#/$defs/resources"}
      filter: {$ref: "#/$defs/resources"}
      stats: {$ref: "#/$defs/resources"}
      audit: {$ref: "#/$defs/resources"}

  paper:
    type: object
    additionalProperties: false
    description: >-
      the paper's tables (workflow/rules/paper.smk, docs/paper_tables.md): which objects, hands and
      settings `snakemake paper_tables` runs; each setting is the run's optimize section with the
      setting's overrides (cedex.paper.config.SETTINGS, then paper.overrides.{setting})
    properties:
      split: {enum: [test, train, all], default: test, description: "the tables' objects: a split of the object list"}
      objects: {type: array, items: {type: string}, minItems: 1, description: object ids instead of the split}
      ablation_hands: {type: array, items: {type: string}, minItems: 1, description: "hands of Tables III and IV (default: every hand)"}
      settings:
        type: array
        minItems: 1
        items: {enum: [default, paper, agnostic, physics_none, physics_spf, physics_spf_erf]}
        description: "the settings run (default: all); Table I needs paper and default"
      overrides:
        type: object
        propertyNames: {enum: [default, paper, agnostic, physics_none, physics_spf, physics_spf_erf]}
        additionalProperties: {type: object}
        description: "setting -> optimize keys over the setting's own (checked as the optimize section)"
      timing:
        type: object
        additionalProperties: false
        properties:
          enabled: {type: boolean, default: true}
          grasps: {$ref: "#/$defs/posint", default: 64, description: initial poses of the timed optimisation}
          threads: {$ref: "#/$defs/posint", default: 1, description: "torch threads it runs on (the job reserves every core)"}
          hands: {type: array, items: {type: string}, minItems: 1, description: "default: every hand"}
