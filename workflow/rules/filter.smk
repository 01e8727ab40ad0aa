# The physics test (pybullet six-direction protocol, and the other engines and protocols of
# config `sim`): one job per hand x shard, `cedex filter` for every object of the shard;
# `--workers` = the job's threads; one filtered file per object and the shard's manifest (its
# declared output). Settings: config `sim` -> results/config/sim.yaml (shared by the paper's
# settings: rule `filter_paper`). The audited (hand, object) pairs of the default run also
# record the object's trajectory (config audit.trajectory) for their .rrd.

for _variant in SETTING_WILDCARDS:

    rule:
        name:
            shard_rule_name("filter", _variant)
        input:
            spec=hand_spec_input,
            settings=stage_config("sim"),
            objects=lambda wildcards: object_manifests(shard_objects(wildcards)),
            grasps=manifest("grasps", "{shard}", "{hand}", _variant),
        output:
            manifest("filtered", "{shard}", "{hand}", _variant),
        log:
            LAYOUT.log_file("filter", "{hand}", "{shard}", setting=_variant),
        benchmark:
            LAYOUT.benchmark_file("filter", "{hand}", "{shard}", setting=_variant)
        params:
            hand=lambda wildcards: hand_arg(wildcards.hand),
            objects=lambda wildcards: [object_file(o) for o in shard_objects(wildcards)],
            grasps=lambda wildcards: [grasps_file(wildcards.hand, o, _setting(wildcards)) for o in shard_objects(wildcards)],
            outs=lambda wildcards: [filtered_file(wildcards.hand, o, _setting(wildcards)) for o in shard_objects(wildcards)],
            trajectory=lambda wildcards: trajectory_flag(wildcards.hand, shard_objects(wildcards), _setting(wildcards)),
            script=str(SCRIPTS / "shard.py"),
            cache=lambda wildcards: shard_cache(job_name("filter", wildcards.hand, wildcards.shard, _setting(wildcards))),
        threads: THREADS["filter"]
        resources:
            **stage_resources("filter", mem_mb=2000, runtime=10 + 5 * SHARD_SIZE),
        conda:
            "../envs/cedex.yaml"
        shell:
            "python {params.script} filter --hand {params.hand} --config {input.settings} --workers {threads} "
            "{params.trajectory} --cache {params.cache} --object {params.objects} --grasps {params.grasps} "
            "--out {params.outs} --manifest {output} > {log} 2>&1"
