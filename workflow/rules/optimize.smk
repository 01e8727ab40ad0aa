# Grasp optimisation: one job per hand x shard; the job runs one `cedex optimize` over all
# objects of its shard (workflow/scripts/shard.py, one process), their contact maps optimised
# together in batches of `optimize.batch_poses` grasps, and writes one grasps file per object
# and the shard's manifest (its declared output: cedex.io.manifest).
# Settings: config `optimize` -> results/config/optimize.yaml; a setting of the paper's tables
# -> results/paper/{setting}/config/optimize.yaml, its files under results/paper/{setting}/
# (cedex.layout): rule `optimize_paper`, the same code on the tables' shards (PAPER_SHARDS).

for _variant in SETTING_WILDCARDS:

    rule:
        name:
            shard_rule_name("optimize", _variant)
        input:
            spec=hand_spec_input,
            settings=stage_config("optimize", _variant),
            objects=lambda wildcards: object_manifests(shard_objects(wildcards)),
            contacts=lambda wildcards: contact_manifests(shard_objects(wildcards)),
        output:
            manifest("grasps", "{shard}", "{hand}", _variant),
        log:
            LAYOUT.log_file("optimize", "{hand}", "{shard}", setting=_variant),
        benchmark:
            LAYOUT.benchmark_file("optimize", "{hand}", "{shard}", setting=_variant)
        params:
            hand=lambda wildcards: hand_arg(wildcards.hand),
            objects=lambda wildcards: [object_file(o) for o in shard_objects(wildcards)],
            contacts=lambda wildcards: [contact_file(o) for o in shard_objects(wildcards)],
            outs=lambda wildcards: [grasps_file(wildcards.hand, o, _setting(wildcards)) for o in shard_objects(wildcards)],
            script=str(SCRIPTS / "shard.py"),
        threads: THREADS["optimize"]
        resources:
            **stage_resources("optimize", mem_mb=3000, runtime=10 + 5 * SHARD_SIZE),
        conda:
            "../envs/cedex.yaml"
        shell:
            "python {params.script} optimize --hand {params.hand} --config {input.settings} --threads {threads} "
            "--object {params.objects} --contacts {params.contacts} --out {params.outs} --manifest {output} > {log} 2>&1"
