# The physics test (pybullet six-direction protocol): one job per hand x shard, `cedex filter`
# for every object of the shard; `--workers` = the job's threads. Settings: config `sim` ->
# results/config/sim.yaml (shared by the paper's settings, JOB_SETS in common.smk). The audited
# (hand, object) pairs of the default run also record the object's trajectory (config
# audit.trajectory) for their .rrd. Rules per hand x shard, as optimize.

for _setting, _hands, _shards in JOB_SETS:
    for _hand in _hands:
        for _shard, _objs in _shards.items():

            rule:
                name:
                    job_name("filter", _hand, _shard, _setting)
                input:
                    spec=HAND_SPECS[_hand],
                    settings=stage_config("sim"),
                    objects=[object_file(o) for o in _objs],
                    grasps=[grasps_file(_hand, o, _setting) for o in _objs],
                output:
                    [filtered_file(_hand, o, _setting) for o in _objs],
                log:
                    LAYOUT.log_file("filter", _hand, _shard, setting=_setting),
                benchmark:
                    LAYOUT.benchmark_file("filter", _hand, _shard, setting=_setting)
                params:
                    hand=hand_arg(_hand),
                    trajectory=_trajectory_flag(_hand, _objs) if _setting is None else "",
                    script=str(SCRIPTS / "shard.py"),
                    cache=shard_cache(job_name("filter", _hand, _shard, _setting)),
                threads: THREADS["filter"]
                resources:
                    **stage_resources("filter", mem_mb=2000, runtime=10 + 5 * len(_objs)),
                conda:
                    "../envs/cedex.yaml"
                shell:
                    "python {params.script} filter --hand {params.hand} --config {input.settings} --workers {threads} "
                    "{params.trajectory} --cache {params.cache} --object {input.objects} --grasps {input.grasps} --out {output} > {log} 2>&1"
