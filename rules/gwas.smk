# GWAS with GEMMA: phenotype table, genotype QC, one kinship, one LMM job per trait (a failing trait
# does not stop the others under --keep-going), lead SNPs, candidate genes, plots, summary table.

GWAS = config["gwas"]
GWAS_TRAITS = GWAS["traits"]
GWAS_QC = "results/gwas/genotypes/qc"


wildcard_constraints:
    trait="|".join(map(re.escape, GWAS_TRAITS)),


rule gwas_phenotypes:
    input:
        unpack(get_gwas_phenotype_sources),
    output:
        table="results/tables/phenotypes.tsv",
        dropped="results/tables/phenotypes_dropped.tsv",
    params:
        cfg=GWAS["phenotypes"],
        traits=GWAS_TRAITS,
    log:
        "logs/gwas/phenotypes.log",
    benchmark:
        "benchmarks/gwas/phenotypes.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/gwas.yaml"
    script:
        "../scripts/gwas_phenotypes.py"


rule gwas_genotype_qc:
    input:
        multiext(GWAS["genotypes"], ".bed", ".bim", ".fam"),
    output:
        multiext(GWAS_QC, ".bed", ".bim", ".fam"),
        report="results/gwas/genotypes/qc.json",
    params:
        maf=GWAS["maf"],
        max_missing=GWAS["max_missing"],
    log:
        "logs/gwas/genotype_qc.log",
    benchmark:
        "benchmarks/gwas/genotype_qc.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    conda:
        "../envs/gwas.yaml"
    script:
        "../scripts/gwas_genotype_qc.py"


rule gwas_kinship:
    input:
        multiext(GWAS_QC, ".bed", ".bim", ".fam"),
    output:
        kinship="results/gwas/kinship/kinship.cXX.txt",
        gemma_log="results/gwas/kinship/kinship.log.txt",
    params:
        maf=GWAS["maf"],
        max_missing=GWAS["max_missing"],
        gemma=GWAS["gemma"],
    log:
        "logs/gwas/kinship.log",
    benchmark:
        "benchmarks/gwas/kinship.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    conda:
        "../envs/gwas.yaml"
    script:
        "../scripts/gwas_kinship.py"


rule gwas_lmm:
    input:
        genotypes=multiext(GWAS_QC, ".bed", ".bim", ".fam"),
        kinship="results/gwas/kinship/kinship.cXX.txt",
        phenotypes="results/tables/phenotypes.tsv",
    output:
        assoc="results/gwas/{trait}/assoc.tsv",
        fit="results/gwas/{trait}/lmm.json",
        gemma_log="results/gwas/{trait}/gemma.log.txt",
    params:
        lmm=GWAS["lmm"],
        maf=GWAS["maf"],
        max_missing=GWAS["max_missing"],
        significance=GWAS["significance"],
        gemma=GWAS["gemma"],
    log:
        "logs/gwas/lmm_{trait}.log",
    benchmark:
        "benchmarks/gwas/lmm_{trait}.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=60,
    conda:
        "../envs/gwas.yaml"
    script:
        "../scripts/gwas_lmm.py"


rule gwas_loci:
    input:
        assoc="results/gwas/{trait}/assoc.tsv",
        fit="results/gwas/{trait}/lmm.json",
        annotation=GWAS["annotation"],
        known_genes=get_known_genes,
    output:
        leads="results/gwas/{trait}/leads.tsv",
        candidates="results/gwas/{trait}/candidates.tsv",
        manhattan=report(
            "results/gwas/{trait}/manhattan.png",
            caption="../report/gwas_manhattan.rst",
            category="GWAS",
            subcategory="{trait}",
        ),
        qq=report(
            "results/gwas/{trait}/qq.png",
            caption="../report/gwas_qq.rst",
            category="GWAS",
            subcategory="{trait}",
        ),
    params:
        clump=GWAS["clump"],
        significance=GWAS["significance"],
    log:
        "logs/gwas/loci_{trait}.log",
    benchmark:
        "benchmarks/gwas/loci_{trait}.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    conda:
        "../envs/gwas.yaml"
    script:
        "../scripts/gwas_loci.py"


rule gwas_summary:
    input:
        fits=expand("results/gwas/{trait}/lmm.json", trait=GWAS_TRAITS),
        leads=expand("results/gwas/{trait}/leads.tsv", trait=GWAS_TRAITS),
        candidates=expand("results/gwas/{trait}/candidates.tsv", trait=GWAS_TRAITS),
    output:
        summary="results/tables/gwas_summary.tsv",
    params:
        traits=GWAS_TRAITS,
    log:
        "logs/gwas/summary.log",
    benchmark:
        "benchmarks/gwas/summary.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/gwas.yaml"
    script:
        "../scripts/gwas_summary.py"


FINAL_TARGETS.extend(
    [
        *rules.gwas_summary.output,
        *expand(
            "results/gwas/{trait}/{name}",
            trait=GWAS_TRAITS,
            name=["assoc.tsv", "leads.tsv", "candidates.tsv", "manhattan.png", "qq.png"],
        ),
    ]
)
