# Human contact maps: K maps per object sampled from the contact CVAE (`cedex contact sample`,
# one job per shard).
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


for _shard, _objs in SHARDS.items():
    _train = [o for o in _objs if o in TRAIN_SET]
    if not _train:
        continue

    rule:
        """Human-hand grasps on the train objects of a shard -> their human contact files, in one
        process (the hand models are built once per shard)."""
        name:
            f"human_synthesize_{_shard}"
        input:
            objs=[object_file(o) for o in _train],
            settings=stage_config("human"),
        output:
            contacts=[human_contact_file(o) for o in _train],
            reports=[human_report_file(o) for o in _train],
        log:
            f"{LOGS}/human_synthesize/{_shard}.log",
        benchmark:
            f"{BENCHMARKS}/human_synthesize/{_shard}.tsv"
        params:
            seed=SEED,
            script=str(SCRIPTS / "shard.py"),
            cache=shard_cache(f"human_synthesize_{_shard}"),
        threads: THREADS["human"]
        resources:
            **stage_resources("human", mem_mb=3000, runtime=60 * len(_train)),
        conda:
            "../envs/cedex.yaml"
        shell:
            "python {params.script} human --config {input.settings} --seed {params.seed} --workers {threads} "
            "--threads 1 --cache {params.cache} --object {input.objs} --out {output.contacts} "
            "--report {output.reports} > {log} 2>&1"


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


for _shard, _objs in SHARDS.items():

    rule:
        """K human contact maps of each object of the shard from the CVAE (`cedex contact sample`)."""
        name:
            f"sample_contacts_{_shard}"
        input:
            objects=[object_file(o) for o in _objs],
            checkpoint=checkpoint_input,
        output:
            [contact_file(o) for o in _objs],
        log:
            f"{LOGS}/sample_contacts/{_shard}.log",
        benchmark:
            f"{BENCHMARKS}/sample_contacts/{_shard}.tsv"
        params:
            k=CONTACT_MAPS,
            seed=SEED,
            script=str(SCRIPTS / "shard.py"),
            cache=shard_cache(f"sample_contacts_{_shard}"),
        threads: THREADS["contact_sample"]
        resources:
            **stage_resources("contact_sample", mem_mb=2000, runtime=10 + len(_objs)),
        conda:
            "../envs/cedex.yaml"
        shell:
            "python {params.script} contacts --checkpoint {input.checkpoint} -k {params.k} --seed {params.seed} "
            "--threads {threads} --cache {params.cache} --object {input.objects} --out {output} > {log} 2>&1"
