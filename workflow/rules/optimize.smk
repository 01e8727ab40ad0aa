# Grasp optimisation: one job per hand x shard; the job runs one `cedex optimize` over all
# objects of its shard (workflow/scripts/shard.py, one process), their contact maps optimised
# together in batches of `optimize.batch_poses` grasps, and writes one grasps file per object.
# Settings: config `optimize` -> results/config/optimize.yaml.
# One rule per hand x shard with wildcard-free outputs, so Snakemake's output index finds a
# file's producer directly (a {hand} wildcard would make it scan every shard rule per file).

for _hand in HANDS:
    for _shard, _objs in SHARDS.items():

        rule:
            name:
                f"optimize_{_hand}_{_shard}"
            input:
                spec=HAND_SPECS[_hand],
                settings=stage_config("optimize"),
                objects=[object_file(o) for o in _objs],
                contacts=[contact_file(o) for o in _objs],
            output:
                [grasps_file(_hand, o) for o in _objs],
            log:
                f"{LOGS}/optimize/{_hand}/{_shard}.log",
            benchmark:
                f"{BENCHMARKS}/optimize/{_hand}/{_shard}.tsv"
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
