# Human contact maps: K maps per object sampled from the contact CVAE (`cedex contact sample`,
# one job per shard, its declared output the shard's manifest).
# The checkpoint is config contact.checkpoint: `shipped` (the package's default.pt), `trained`
# (trained here: human grasps on the train objects -> `cedex contact train`, or constructed
# synthetic maps with contact.train_data: synthetic) or a checkpoint path.


rule stage_config:
    """results/config/{stage}.yaml: a stage's settings from the config (rewritten, and its
    consumers rerun, only when those settings change)."""
    output:
        f"{RESULTS}/config/{{stage}}.yaml",
    log:
        f"{LOGS}/stage_config/{{stage}}.log",
    benchmark:
        f"{BENCHMARKS}/stage_config/{{stage}}.tsv"
    params:
        settings=lambda wildcards: stage_settings(wildcards.stage),
    localrule: True
    conda:
        "../envs/cedex.yaml"
    script:
        "../scripts/stage_config.py"


rule human_synthesize:
    """Human-hand grasps on the train objects of a shard -> their human contact files, in one
    process (the hand models are built once per shard)."""
    input:
        objs=lambda wildcards: object_manifests(TRAIN_SHARDS[wildcards.shard]),
        settings=stage_config("human"),
    output:
        manifest("human_contacts", "{shard}"),
    log:
        f"{LOGS}/human_synthesize/{{shard}}.log",
    benchmark:
        f"{BENCHMARKS}/human_synthesize/{{shard}}.tsv"
    params:
        seed=SEED,
        script=str(SCRIPTS / "shard.py"),
        objs=lambda wildcards: [object_file(o) for o in TRAIN_SHARDS[wildcards.shard]],
        contacts=lambda wildcards: [human_contact_file(o) for o in TRAIN_SHARDS[wildcards.shard]],
        reports=lambda wildcards: [human_report_file(o) for o in TRAIN_SHARDS[wildcards.shard]],
        cache=lambda wildcards: shard_cache(f"human_synthesize_{wildcards.shard}"),
    threads: THREADS["human"]
    resources:
        **stage_resources("human", mem_mb=3000, runtime=60 * SHARD_SIZE),
    conda:
        "../envs/cedex.yaml"
    shell:
        "python {params.script} human --config {input.settings} --seed {params.seed} --workers {threads} "
        "--threads 1 --cache {params.cache} --object {params.objs} --out {params.contacts} "
        "--report {params.reports} --manifest {output} > {log} 2>&1"


rule contact_synthetic:
    """Constructed human contact files (primitives x capsule patches): training data for
    tests and trials (contact.train_data: synthetic), not for a published dataset."""
    output:
        directory(f"{RESULTS}/contact_model/synthetic"),
    log:
        f"{LOGS}/contact_synthetic/synthetic.log",
    benchmark:
        f"{BENCHMARKS}/contact_synthetic/synthetic.tsv"
    params:
        maps=CONTACT.get("synthetic_maps", 32),
        n_points=config.get("ingest", {}).get("n_points", 2048),
        seed=SEED,
    threads: 1
    resources:
        **stage_resources("contact_synthetic", mem_mb=2000, runtime=10),
    conda:
        "../envs/cedex.yaml"
    shell:
        "cedex contact synthetic --out {output} --maps {params.maps} --n-points {params.n_points} "
        "--seed {params.seed} > {log} 2>&1"


rule train_contact:
    """The contact CVAE trained on this run's human contact files."""
    input:
        data=contact_training_inputs,
        settings=stage_config("contact"),
    output:
        checkpoint=TRAINED_CHECKPOINT,
        curves=TRAINED_SIDE_FILES["losses.png"],
        report=TRAINED_SIDE_FILES["eval.json"],
    log:
        run=f"{LOGS}/train_contact/train.log",
        training=f"{LOGS}/train_contact/cvae.log",  # timestamps and timings: a log, not a result
    benchmark:
        f"{BENCHMARKS}/train_contact/train.tsv"
    threads: THREADS["contact_train"]
    resources:
        **stage_resources("contact_train", mem_mb=4000, runtime=240),
    conda:
        "../envs/cedex.yaml"
    shell:
        "cedex contact train --data {input.data} --out {output.checkpoint} --config {input.settings} "
        "--threads {threads} --no-progress --log {log.training} > {log.run} 2>&1"


rule contact_model:
    """The trained contact CVAE and its side files (config/contact_prior.yaml: the shipped prior)."""
    input:
        TRAINED_CHECKPOINT,
        *TRAINED_SIDE_FILES.values(),
    localrule: True


rule sample_contacts:
    """K human contact maps of each object of the shard from the CVAE (`cedex contact sample`)."""
    input:
        objects=lambda wildcards: object_manifests(SHARDS[wildcards.shard]),
        checkpoint=checkpoint_input,
    output:
        manifest("contacts", "{shard}"),
    log:
        f"{LOGS}/sample_contacts/{{shard}}.log",
    benchmark:
        f"{BENCHMARKS}/sample_contacts/{{shard}}.tsv"
    params:
        k=CONTACT_MAPS,
        seed=SEED,
        script=str(SCRIPTS / "shard.py"),
        objects=lambda wildcards: [object_file(o) for o in SHARDS[wildcards.shard]],
        outs=lambda wildcards: [contact_file(o) for o in SHARDS[wildcards.shard]],
        cache=lambda wildcards: shard_cache(f"sample_contacts_{wildcards.shard}"),
    threads: THREADS["contact_sample"]
    resources:
        **stage_resources("contact_sample", mem_mb=2000, runtime=10 + SHARD_SIZE),
    conda:
        "../envs/cedex.yaml"
    shell:
        "python {params.script} contacts --checkpoint {input.checkpoint} -k {params.k} --seed {params.seed} "
        "--threads {threads} --cache {params.cache} --object {params.objects} --out {params.outs} "
        "--manifest {output} > {log} 2>&1"
