# Audit recordings: results/audit/{hand}/{object}.rrd for the configured sample of
# (hand, object) pairs (config audit.pairs or audit.per_hand), each checked with
# `rerun rrd verify`.


rule audit:
    input:
        # the manifests of the object's shard (the files of every stage the recording reads)
        obj=lambda wildcards: manifest("objects", SHARD_OF[wildcards.object]),
        contacts=lambda wildcards: manifest("contacts", SHARD_OF[wildcards.object]),
        grasps=lambda wildcards: manifest("grasps", SHARD_OF[wildcards.object], wildcards.hand),
        filtered=lambda wildcards: manifest("filtered", SHARD_OF[wildcards.object], wildcards.hand),
    output:
        f"{RESULTS}/audit/{{hand}}/{{object}}.rrd",
    log:
        f"{LOGS}/audit/{{hand}}/{{object}}.log",
    benchmark:
        f"{BENCHMARKS}/audit/{{hand}}/{{object}}.tsv"
    params:
        hand=lambda wildcards: hand_arg(wildcards.hand),
        results=lambda wildcards, input: str(Path(input[0]).parents[2]),  # results/shards/objects/sNNNNN.json
        max_grasps=f"--max-grasps {AUDIT['max_grasps']}" if "max_grasps" in AUDIT else "",
    threads: 1
    resources:
        **stage_resources("audit", mem_mb=3000, runtime=20),
    conda:
        "../envs/cedex.yaml"
    shell:
        "cedex audit --hand {params.hand} --object {wildcards.object} --results {params.results} "
        "--out {output} {params.max_grasps} --verify --no-progress > {log} 2>&1"
