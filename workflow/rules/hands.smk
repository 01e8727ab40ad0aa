# Hand models: the URDF the simulator uses, exported from each hand spec; and the spec (with its
# validation report) of each hand the config gives as a URDF or MJCF model.


rule onboard_hand:
    input:
        model=lambda wildcards: ONBOARDED[wildcards.hand],
    output:
        spec=f"{RESULTS}/hands/{{hand}}/{{hand}}.yaml",
        report=f"{RESULTS}/hands/{{hand}}/{{hand}}.report.md",
        parts=f"{RESULTS}/hands/{{hand}}/{{hand}}.parts.png",
    log:
        f"{LOGS}/onboard_hand/{{hand}}.log",
    benchmark:
        f"{BENCHMARKS}/onboard_hand/{{hand}}.tsv"
    wildcard_constraints:
        hand="|".join(ONBOARDED) or "(?!)",
    localrule: True
    conda:
        "../envs/cedex.yaml"
    shell:
        "cedex hands onboard {input.model} --out {output.spec} --name {wildcards.hand} --grasp-check > {log} 2>&1"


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
