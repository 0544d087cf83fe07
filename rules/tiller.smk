# Tiller traits from the actual-size model (automatic) or from CloudCompare picks (landmarks column).
from cereal3d.tiller.landmarks import sample_picks_path


rule tiller:
    input:
        model="results/models/{sample}.ply",
        landmarks=lambda wildcards: list(filter(None, [sample_picks_path(get_sample(wildcards))])),
    output:
        traits="results/tiller/{sample}/traits.json",
        skeleton="results/tiller/{sample}/skeleton.ply",
        organs="results/tiller/{sample}/organs.ply",
    params:
        cfg=config["tiller"],
        landrace=lambda wildcards: get_sample(wildcards)["landrace"],
        landmarks=lambda wildcards: sample_picks_path(get_sample(wildcards)),
    log:
        "logs/tiller/{sample}.log",
    benchmark:
        "benchmarks/tiller/{sample}.tsv"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=10,
    conda:
        "../envs/tiller.yaml"
    script:
        "../scripts/tiller.py"


rule tiller_table:
    input:
        traits=expand("results/tiller/{sample}/traits.json", sample=SAMPLES.index),
    output:
        tsv="results/tables/tiller_traits.tsv",
    log:
        "logs/tiller/table.log",
    benchmark:
        "benchmarks/tiller/table.tsv"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    conda:
        "../envs/tiller.yaml"
    script:
        "../scripts/tiller_table.py"


rule tiller_snapshot:
    input:
        model="results/models/{sample}.ply",
        organs="results/tiller/{sample}/organs.ply",
        skeleton="results/tiller/{sample}/skeleton.ply",
    output:
        png=report(
            "results/tiller/{sample}/snapshot.png",
            caption="../report/tiller_snapshot.rst",
            category="Tiller",
            subcategory="Snapshots",
            labels={"sample": "{sample}"},
        ),
    log:
        "logs/tiller/snapshot_{sample}.log",
    benchmark:
        "benchmarks/tiller/snapshot_{sample}.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=5,
    conda:
        "../envs/tiller.yaml"
    script:
        "../scripts/tiller_snapshot.py"


rule tiller_figures:
    input:
        table="results/tables/tiller_traits.tsv",
    output:
        distributions=report(
            "results/tiller/trait_distributions.png",
            caption="../report/tiller_distributions.rst",
            category="Tiller",
            subcategory="Batch",
        ),
        correlations=report(
            "results/tiller/trait_correlations.png",
            caption="../report/tiller_correlations.rst",
            category="Tiller",
            subcategory="Batch",
        ),
    log:
        "logs/tiller/figures.log",
    benchmark:
        "benchmarks/tiller/figures.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/tiller.yaml"
    script:
        "../scripts/tiller_figures.py"


FINAL_TARGETS.extend(rules.tiller_table.output)
FINAL_TARGETS.extend(rules.tiller_figures.output)
FINAL_TARGETS.extend(expand(rules.tiller_snapshot.output.png, sample=SAMPLES.index))
