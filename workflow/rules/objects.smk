# Object ingest: mesh -> surface points, SDF grid, mass properties, convex parts.
# One job per shard of `shard_size` objects (`cedex objects prepare-list --only ...`), whose
# declared output is the shard's manifest (results/shards/objects/{shard}.json).
# A job reruns when an object's row (path, unit, scale), its mesh file or the ingest
# settings change; adding objects to the list does not redo the others' shards unless the
# shard boundaries move.


rule prepare_objects:
    input:
        meshes=shard_meshes,
    output:
        manifest("objects", "{shard}"),
    log:
        f"{LOGS}/prepare_objects/{{shard}}.log",
    benchmark:
        f"{BENCHMARKS}/prepare_objects/{{shard}}.tsv"
    params:
        object_list=OBJECT_LIST,
        outdir=str(Path(object_file("x")).parent),
        only=lambda wildcards: " ".join(SHARDS[wildcards.shard]),
        rows=shard_rows,
        outs=lambda wildcards: [object_file(o) for o in SHARDS[wildcards.shard]],
        flags=ingest_args(),
        script=str(SCRIPTS / "shard.py"),
    threads: 1
    resources:
        **stage_resources("prepare", mem_mb=2000, runtime=10 + 2 * SHARD_SIZE),
    conda:
        "../envs/cedex.yaml"
    shell:
        "(cedex objects prepare-list {params.object_list} {params.outdir} --only {params.only} --force "
        "{params.flags} && python {params.script} manifest --out {params.outs} --manifest {output}) > {log} 2>&1"
