# The Hugging Face dataset: parquet shards per hand (+ objects and contacts configs) and the
# card rendered from dataset_card/ and the stats; `cedex card check` fails the job when the
# card and the data disagree (the rule fails on a mismatch).

rule package:
    input:
        objects=object_manifests(),
        contacts=contact_manifests(),
        grasps=grasps_manifests(),
        filtered=filtered_manifests(),
        stats=hand_stats_files(),
        summary=stats_summary_files(),
        object_list=OBJECT_LIST,
    output:
        # the card stands for the folder: a directory() output would put Snakemake's
        # .snakemake_timestamp into it (only the card and parquet belong there); the dataset
        # build replaces the whole folder atomically
        card=f"{RESULTS}/dataset/README.md",
    log:
        f"{LOGS}/package/package.log",
    benchmark:
        f"{BENCHMARKS}/package/package.tsv"
    params:
        results=lambda wildcards, input: str(Path(input[0]).parents[2]),  # results/shards/objects/sNNNNN.json
        dataset=lambda wildcards, output: str(Path(output.card).parent),
        stats=lambda wildcards, input: str(Path(input.summary[0]).parent),
        hands=" ".join(HANDS),
        default=DATASET.get("default_config", HANDS[0]),
        card=_card_flags(),
    localrule: True
    conda:
        "../envs/cedex.yaml"
    shell:
        "(cedex dataset build --results {params.results} --object-list {input.object_list} --out {params.dataset} "
        "--hands {params.hands} --default-config {params.default} --no-card --no-progress "
        "&& cedex card render --dataset {params.dataset} --stats {params.stats} {params.card} "
        "&& cedex card check --dataset {params.dataset}) > {log} 2>&1"
