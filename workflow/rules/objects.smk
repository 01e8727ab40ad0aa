# Object ingest: mesh -> surface points, SDF grid, mass properties, convex parts.
# One job per shard of `shard_size` objects (`cedex objects prepare-list --only ...`).
# A job reruns when an object's row (path, unit, scale), its mesh file or the ingest
# settings change; adding objects to the list does not redo the others' shards unless the
# shard boundaries move.


for _shard, _objs in SHARDS.items():

    rule:
        name:
            f"prepare_objects_{_shard}"
        input:
            meshes=_mesh_files(_objs),
        output:
            [object_file(o) for o in _objs],
        log:
            f"{LOGS}/prepare_objects/{_shard}.log",
        benchmark:
            f"{BENCHMARKS}/prepare_objects/{_shard}.tsv"
        params:
            object_list=OBJECT_LIST,
            outdir=lambda wildcards, output: str(Path(output[0]).parent),
            only=" ".join(_objs),
            rows=_rows(_objs),
            flags=ingest_args(),
        threads: 1
        resources:
            **stage_resources("prepare", mem_mb=2000, runtime=10 + 2 * len(_objs)),
        conda:
            "../envs/cedex.yaml"
        shell:
            "cedex objects prepare-list {params.object_list} {params.outdir} --only {params.only} --force "
            "{params.flags} > {log} 2>&1"
