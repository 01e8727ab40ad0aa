# Grasp optimisation: one job per hand x shard; the job runs one `cedex optimize` over all
# objects of its shard (workflow/scripts/shard.py, one process), their contact maps optimised
# together in batches of `optimize.batch_poses` grasps, and writes one grasps file per object.
# Settings: config `optimize` -> results/config/optimize.yaml; a setting of the paper's tables
# (JOB_SETS, common.smk) -> results/paper/{setting}/config/optimize.yaml, its files under
# results/paper/{setting}/ (cedex.layout): the same rule code for every setting.
# One rule per hand x shard with wildcard-free outputs, so Snakemake's output index finds a
# file's producer directly (a {hand} wildcard would make it scan every shard rule per file).

for _setting, _hands, _shards in JOB_SETS:
    for _hand in _hands:
        for _shard, _objs in _shards.items():

            rule:
                name:
                    job_name("optimize", _hand, _shard, _setting)
                input:
                    spec=HAND_SPECS[_hand],
                    settings=stage_config("optimize", _setting),
                    objects=[object_file(o) for o in _objs],
                    contacts=[contact_file(o) for o in _objs],
                output:
                    [grasps_file(_hand, o, _setting) for o in _objs],
                log:
                    LAYOUT.log_file("optimize", _hand, _shard, setting=_setting),
                benchmark:
                    LAYOUT.benchmark_file("optimize", _hand, _shard, setting=_setting)
                params:
                    hand=hand_arg(_hand),
                    script=str(SCRIPTS / "shard.py"),
                threads: THREADS["optimize"]
                resources:
                    **stage_resources("optimize", mem_mb=3000, runtime=10 + 5 * len(_objs)),
                conda:
                    "../envs/cedex.yaml"
                shell:
                    "python {params.script} optimize --hand {params.hand} --config {input.settings} --threads {threads} "
                    "--object {input.objects} --contacts {input.contacts} --out {output} > {log} 2>&1"
