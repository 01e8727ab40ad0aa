# The physics test (pybullet six-direction protocol): one job per hand x shard, `cedex filter`
# for every object of the shard; `--workers` = the job's threads. Settings: config `sim` ->
# results/config/sim.yaml. The audited (hand, object) pairs also record the object's
# trajectory (config audit.trajectory) for their .rrd. Rules per hand x shard, as optimize.

for _hand in HANDS:
    for _shard, _objs in SHARDS.items():

        rule:
            name:
                f"filter_{_hand}_{_shard}"
            input:
                spec=HAND_SPECS[_hand],
                settings=stage_config("sim"),
                objects=[object_file(o) for o in _objs],
                grasps=[grasps_file(_hand, o) for o in _objs],
            output:
                [filtered_file(_hand, o) for o in _objs],
            log:
                f"{LOGS}/filter/{_hand}/{_shard}.log",
            benchmark:
                f"{BENCHMARKS}/filter/{_hand}/{_shard}.tsv"
            params:
                hand=hand_arg(_hand),
                trajectory=_trajectory_flag(_hand, _objs),
                script=str(SCRIPTS / "shard.py"),
                cache=shard_cache(f"filter_{_hand}_{_shard}"),
            threads: THREADS["filter"]
            resources:
                **stage_resources("filter", mem_mb=2000, runtime=10 + 5 * len(_objs)),
            conda:
                "../envs/cedex.yaml"
            shell:
                "python {params.script} filter --hand {params.hand} --config {input.settings} --workers {threads} "
                "{params.trajectory} --cache {params.cache} --object {input.objects} --grasps {input.grasps} --out {output} > {log} 2>&1"
