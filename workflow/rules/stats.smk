# Statistics: success (reference and strict profiles) and diversity per hand (from the hand's
# filter manifests: `cedex stats hand` reads the files they list), a summary over hands with the
# paper's numbers beside them, and plots.


rule stats_hand:
    input:
        lambda wildcards: filtered_manifests(wildcards.hand),
    output:
        f"{RESULTS}/stats/{{hand}}.json",
    log:
        f"{LOGS}/stats_hand/{{hand}}.log",
    benchmark:
        f"{BENCHMARKS}/stats_hand/{{hand}}.tsv"
    threads: 1
    resources:
        **stage_resources("stats", mem_mb=2000, runtime=10),
    conda:
        "../envs/cedex.yaml"
    shell:
        "cedex stats hand --hand {wildcards.hand} --out {output} {input} > {log} 2>&1"


rule stats_summary:
    input:
        hand_stats_files(),
    output:
        summary=f"{RESULTS}/stats/summary.json",
        plots=[f"{RESULTS}/stats/{p}" for p in STATS_PLOTS],
    log:
        f"{LOGS}/stats_summary/summary.log",
    benchmark:
        f"{BENCHMARKS}/stats_summary/summary.tsv"
    params:
        plots=lambda wildcards, output: str(Path(output.summary).parent),
    threads: 1
    resources:
        **stage_resources("stats", mem_mb=2000, runtime=10),
    conda:
        "../envs/cedex.yaml"
    shell:
        "cedex stats summary --out {output.summary} --plots {params.plots} {input} > {log} 2>&1"
