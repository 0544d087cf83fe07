# GWAS with GEMMA: phenotype table and the traits fit for GEMMA (a checkpoint: a trait with too few
# values or no variance is skipped, with its reason in the summary), genotype QC, one kinship, each
# trait's LMM in SNP chunks side by side (a failing trait does not stop the others under
# --keep-going), lead SNPs, candidate genes, plots, summary table.

from cereal3d.grains.landraces import LandraceMeanRules

GWAS = config["gwas"]
# gwas.traits, then the grain traits per landrace where the batch's grain scans name landraces
GWAS_GRAIN_TRAITS = (
    LandraceMeanRules.from_config(config["grains"]["landrace_means"]).gwas_traits
    if GRAIN_LANDRACE_SCANS and GWAS["phenotypes"]["measured"]
    else []
)
GWAS_TRAITS = GWAS["traits"] + [t for t in GWAS_GRAIN_TRAITS if t not in GWAS["traits"]]
GWAS_QC = "results/gwas/genotypes/qc"
GWAS_CHUNKS = range(GWAS["lmm"]["snp_chunks"])


wildcard_constraints:
    trait="|".join(map(re.escape, GWAS_TRAITS)),
    chunk=r"\d+",


checkpoint gwas_phenotypes:
    input:
        unpack(get_gwas_phenotype_sources),
    output:
        table="results/tables/phenotypes.tsv",
        dropped="results/tables/phenotypes_dropped.tsv",
        screen="results/gwas/traits.tsv",
        gemma=directory("results/gwas/gemma_phenotypes"),
    params:
        cfg=GWAS["phenotypes"],
        traits=GWAS_TRAITS,
        min_individuals=GWAS["lmm"]["min_individuals"],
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
        chunks=expand("results/gwas/genotypes/chunks/{chunk}.snps.txt", chunk=GWAS_CHUNKS),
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
        covariates="results/gwas/kinship/covariates.txt",
    params:
        maf=GWAS["maf"],
        max_missing=GWAS["max_missing"],
        gemma=GWAS["gemma"],
        n_pcs=GWAS["lmm"]["n_pcs"],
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


rule gwas_lmm_chunk:
    input:
        genotypes=multiext(GWAS_QC, ".bed", ".bim", ".fam"),
        kinship="results/gwas/kinship/kinship.cXX.txt",
        covariates="results/gwas/kinship/covariates.txt",
        phenotype=get_gwas_phenotype_file,
        snps="results/gwas/genotypes/chunks/{chunk}.snps.txt",
    output:
        assoc=temp("results/gwas/{trait}/chunks/{chunk}.assoc.txt"),
        gemma_log=temp("results/gwas/{trait}/chunks/{chunk}.log.txt"),
    params:
        test=GWAS["lmm"]["test"],
        maf=GWAS["maf"],
        max_missing=GWAS["max_missing"],
        gemma=GWAS["gemma"],
    log:
        "logs/gwas/lmm_{trait}_{chunk}.log",
    benchmark:
        "benchmarks/gwas/lmm_{trait}_{chunk}.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=60,
    conda:
        "../envs/gwas.yaml"
    script:
        "../scripts/gwas_lmm_chunk.py"


rule gwas_trait_results:
    input:
        assoc=expand("results/gwas/{{trait}}/chunks/{chunk}.assoc.txt", chunk=GWAS_CHUNKS),
        gemma_logs=expand("results/gwas/{{trait}}/chunks/{chunk}.log.txt", chunk=GWAS_CHUNKS),
        annotation=GWAS["annotation"],
        known_genes=get_known_genes,
    output:
        assoc="results/gwas/{trait}/assoc.tsv",
        fit="results/gwas/{trait}/lmm.json",
        gemma_log="results/gwas/{trait}/gemma.log.txt",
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
        lmm=GWAS["lmm"],
        significance=GWAS["significance"],
        clump=GWAS["clump"],
    log:
        "logs/gwas/results_{trait}.log",
    benchmark:
        "benchmarks/gwas/results_{trait}.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    conda:
        "../envs/gwas.yaml"
    script:
        "../scripts/gwas_trait_results.py"


rule gwas_summary:
    input:
        screen="results/gwas/traits.tsv",
        fits=get_gwas_trait_outputs("lmm.json"),
        leads=get_gwas_trait_outputs("leads.tsv"),
        candidates=get_gwas_trait_outputs("candidates.tsv"),
        plots=get_gwas_trait_outputs("manhattan.png"),
        qq=get_gwas_trait_outputs("qq.png"),
    output:
        summary="results/tables/gwas_summary.tsv",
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


# the summary asks for every analysed trait's outputs
FINAL_TARGETS.append(rules.gwas_summary.output.summary)
