# Hand models: the URDF the simulator uses, exported from each hand spec.


rule export_hand:
    input:
        spec=hand_spec_input,
    output:
        urdf=f"{RESULTS}/hands/{{hand}}/{{hand}}.urdf",
    log:
        f"{LOGS}/export_hand/{{hand}}.log",
    benchmark:
        f"{BENCHMARKS}/export_hand/{{hand}}.tsv"
    params:
        outdir=lambda wildcards, output: str(Path(output.urdf).parent),
    localrule: True
    conda:
        "../envs/cedex.yaml"
    shell:
        "cedex hands export-urdf {input.spec} {params.outdir} > {log} 2>&1"
