# The contact prior's training run (issue 13): human-hand grasps on 301 objects that need no
# download (config/contact_prior_objects.tsv, written by `cedex objects write-prior-list`: the
# default list's 21 train objects, 180 pybullet_data random_urdfs, 100 random primitives; none of
# the default list's test objects), then the contact CVAE trained on their maps.
#   snakemake --cores 2 --configfile config/contact_prior.yaml contact_model
# Resumable: each shard of 8 objects is one human_synthesize job (about 3 min on one core).
# The shipped checkpoint (src/cedex/contact/checkpoints/default.pt) is this run's result.
results: results/contact_prior
objects: config/contact_prior_objects.tsv
shard_size: 8
contact:
  checkpoint: trained
  train:
    steps: 3000                   # about 27 passes over the ~3 600 kept maps (an epoch is 32 maps a step)
    eval_every: 500
    min_thumb_opposition_deg: 90  # train on the maps whose thumb opposes another finger
    calibrate_density: true       # sampled maps as dense as the training maps (cedex.contact.prior)
  sample:
    opposed: true                 # the sampler keeps opposed maps first (cedex.contact.config.SampleConfig)
threads:
  contact_train: 2
