# The built-in demo batch: a synthetic population and synthetic tiller captures with known truth.
# Only simulation, validation and benchmark code may read the truth/ folders written here.


rule simulate_population:
    output:
        bed=f"{DEMO_OUTDIR}/population/genotypes.bed",
        bim=f"{DEMO_OUTDIR}/population/genotypes.bim",
        fam=f"{DEMO_OUTDIR}/population/genotypes.fam",
        phenotypes=f"{DEMO_OUTDIR}/population/phenotypes.tsv",
        gff3=f"{DEMO_OUTDIR}/population/genes.gff3",
        known_genes=f"{DEMO_OUTDIR}/population/known_genes.tsv",
        truth_traits=f"{DEMO_OUTDIR}/population/truth/traits.tsv",
        truth_qtl=f"{DEMO_OUTDIR}/population/truth/qtl.tsv",
    params:
        cfg=config["demo"]["population"],
        seed=config["demo"]["seed"],
    log:
        "logs/simulate/population.log",
    benchmark:
        "benchmarks/simulate/population.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=20,
    conda:
        "../envs/simulate.yaml"
    script:
        "../scripts/simulate_population.py"


rule simulate_capture:
    input:
        truth_traits=f"{DEMO_OUTDIR}/population/truth/traits.tsv",
    output:
        images=directory(f"{DEMO_OUTDIR}/captures/{{sample}}/images"),
        depth=directory(f"{DEMO_OUTDIR}/captures/{{sample}}/depth"),
        truth=directory(f"{DEMO_OUTDIR}/captures/{{sample}}/truth"),
    params:
        cfg=config["demo"]["capture"],
        seed=config["demo"]["seed"],
        landrace=lambda wildcards: get_sample(wildcards)["landrace"],
    log:
        "logs/simulate/capture_{sample}.log",
    benchmark:
        "benchmarks/simulate/capture_{sample}.tsv"
    threads: 2
    resources:
        mem_mb=4000,
        runtime=30,
    conda:
        "../envs/simulate.yaml"
    script:
        "../scripts/simulate_capture.py"


if config["demo"]["enabled"]:
    FINAL_TARGETS.extend(rules.simulate_population.output)
