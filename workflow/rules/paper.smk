# The paper's tables (docs/paper_tables.md): `snakemake --cores N paper_tables`; not part of `all`.
# Every setting of config `paper.settings` (cedex.paper.config.SETTINGS) runs the optimize_paper and
# filter_paper rules of optimize.smk / filter.smk (SETTING_WILDCARDS, common.smk) on the tables' objects under
# results/paper/{setting}/, on the run's object files and contact maps (shared by every setting).
# A setting's optimiser settings are its own file, results/paper/{setting}/config/optimize.yaml:
# changing one setting's overrides (config paper.overrides.{setting}) rewrites that file only, and
# Snakemake reruns that setting's jobs only. Optional config section (all keys optional):
#   paper:
#     split: test                    # the tables' objects: a split of the object list (or objects: [ids])
#     ablation_hands: [barrett, allegro, shadow]   # hands of Tables III and IV (default: every hand)
#     settings: [default, paper, agnostic, physics_none, physics_spf, physics_spf_erf]
#     overrides: {agnostic: {iterations: 300}}     # optimize keys over a setting's own
#     timing: {enabled: true, grasps: 64, threads: 1, hands: [allegro]}


rule paper_stage_config:
    """results/paper/{setting}/config/optimize.yaml: the run's optimize section with the setting's
    overrides (rewritten, and the setting's jobs rerun, only when they change)."""
    output:
        stage_config("optimize", "{setting}"),
    log:
        LAYOUT.log_file("stage_config", "optimize", setting="{setting}"),
    benchmark:
        LAYOUT.benchmark_file("stage_config", "optimize", setting="{setting}")
    wildcard_constraints:
        setting="|".join(PAPER.settings),
    params:
        settings=lambda wildcards: PAPER.optimize_settings(config, wildcards.setting),
    localrule: True
    conda:
        "../envs/cedex.yaml"
    script:
        "../scripts/stage_config.py"


if not PAPER.objects:

    rule paper_tables:
        """No objects for the tables: say how to choose them."""
        log:
            LAYOUT.log_file("paper_tables", "tables"),
        benchmark:
            LAYOUT.benchmark_file("paper_tables", "tables")
        localrule: True
        run:
            if "paper" not in config:
                raise WorkflowError(
                    "config 'paper': missing; the tables run with a paper: section, e.g. "
                    "snakemake paper_tables --configfile config/paper.yaml (docs/paper_tables.md)"
                )
            raise WorkflowError(
                f"config 'paper': the object list {OBJECT_LIST} has no '{PAPER.split}' objects for the tables; "
                "set paper.split (test | train | all) or paper.objects"
            )

else:

    rule paper_timing:
        """The timed optimisation of 64 grasps of one hand (cedex.paper.timing): the job holds every
        core of the run, so no other job runs beside the measurement."""
        input:
            spec=hand_spec_input,
            settings=stage_config("optimize", PAPER.timing_setting()),
            objects=object_manifests(PAPER.objects[:1]),
            contacts=contact_manifests(PAPER.objects[:1]),
        output:
            LAYOUT.timing_file("{hand}"),
        log:
            LAYOUT.log_file("paper_timing", "{hand}"),
        params:
            hand=lambda wildcards: hand_arg(wildcards.hand),
            grasps=PAPER.timing_grasps,
            object=object_file(PAPER.objects[0]),
            contacts=contact_file(PAPER.objects[0]),
            torch_threads=PAPER.timing_threads,
        threads: all_cores
        resources:
            **stage_resources("optimize", mem_mb=4000, runtime=30),
        conda:
            "../envs/cedex.yaml"
        shell:
            "OMP_NUM_THREADS={params.torch_threads} MKL_NUM_THREADS={params.torch_threads} python -m cedex.paper.timing "
            "--hand {params.hand} --object {params.object} --contacts {params.contacts} --config {input.settings} "
            "--grasps {params.grasps} --threads {params.torch_threads} > {output} 2> {log}"


    rule paper_tables:
        """Tables I, III, IV and the timing table from every setting's filtered files (cedex.paper.tables)."""
        input:
            settings=[stage_config("optimize", s) for s in PAPER.settings],
            filtered=paper_filtered_manifests(),
            timing=[LAYOUT.timing_file(h) for h in PAPER.timing_hands],
        output:
            **LAYOUT.tables_files(),
        log:
            LAYOUT.log_file("paper_tables", "tables"),
        benchmark:
            LAYOUT.benchmark_file("paper_tables", "tables")
        params:
            spec=lambda wildcards: paper_tables_spec(),
        localrule: True
        conda:
            "../envs/cedex.yaml"
        script:
            "../scripts/paper_tables.py"
