# The paper's tables (docs/paper_tables.md): `snakemake --cores N paper_tables`.
# Included by the Snakefile (after common.smk); not part of `all`.
# Uses PAPER_CONFIG, PAPER_OUT and paper_flags() from common.smk. Optional config key `paper:` (all entries optional):
#   paper:
#     config: config/paper.yaml      # the bench settings
#     objects: [cube_s, pb_mug]      # object ids instead of the paper config's split
#     hands: [barrett, allegro]      # hands instead of the paper config's
#     ablation_hands: [allegro]      # hands of Tables III and IV
#     jobs: 2                        # units at once (the rule's threads; capped by --cores)
#     set: ["contact.k=4"]           # more `cedex bench --set KEY=VALUE` overrides
# The workflow's `seed` and `device` are passed on, so the tables use the run's global seed.
#
# Two rules: paper_runs does the work (optimise + physics test per setting x hand x object,
# resumable unit by unit: a rerun after a failure or a kill redoes only what is missing) and
# writes units.json; paper_tables (local) aggregates the finished units into the tables.

rule paper_runs:
    input:
        config=PAPER_CONFIG,
    output:
        manifest=f"{PAPER_OUT}/units.json",
    log:
        f"{LOGS}/paper/runs.log",
    benchmark:
        f"{BENCHMARKS}/paper/runs.tsv"
    params:
        out=lambda wildcards, output: os.path.dirname(output[0]),
        flags=paper_flags(),
    threads: PAPER_JOBS
    resources:
        mem_mb=lambda wildcards, threads: 2500 * threads,
    conda:
        "../envs/cedex.yaml"
    shell:
        "cedex bench --config {input.config} --out {params.out} --jobs {threads} --threads 1 "
        "--no-tables --no-progress {params.flags} > {log} 2>&1"


rule paper_tables:
    input:
        config=PAPER_CONFIG,
        manifest=f"{PAPER_OUT}/units.json",
    output:
        md=f"{PAPER_OUT}/tables.md",
        json=f"{PAPER_OUT}/tables.json",
        plots=[f"{PAPER_OUT}/plots/success_by_setting.png", f"{PAPER_OUT}/plots/ablations.png"],
    log:
        f"{LOGS}/paper/tables.log",
    benchmark:
        f"{BENCHMARKS}/paper/tables.tsv"
    params:
        out=lambda wildcards, output: os.path.dirname(output[0]),
        flags=paper_flags(),
    localrule: True
    conda:
        "../envs/cedex.yaml"
    shell:
        "cedex bench --config {input.config} --out {params.out} --tables-only {params.flags} > {log} 2>&1"
