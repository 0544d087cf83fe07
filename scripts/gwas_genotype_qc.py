"""Rule gwas_genotype_qc: drop SNPs by MAF and missingness (config), write the PLINK files GEMMA reads."""

from dataclasses import asdict

from cereal3d.gwas.plink import read_plink, write_plink
from cereal3d.gwas.qc import filter_snps
from cereal3d.io import script_logger, write_json

log = script_logger(snakemake.log[0], "gwas_genotype_qc")  # noqa: F821 (snakemake injects it)
params = snakemake.params  # noqa: F821
genotypes = read_plink(snakemake.input[0].removesuffix(".bed"))  # noqa: F821
kept, qc = filter_snps(genotypes, params.maf, params.max_missing)
write_plink(snakemake.output[0].removesuffix(".bed"), kept)  # noqa: F821
write_json(snakemake.output.report, asdict(qc))  # noqa: F821
log.info(
    "%d individuals; %d SNPs in, %d dropped for missingness > %g, %d for MAF < %g, %d kept",
    qc.n_individuals, qc.n_snps_in, qc.n_dropped_missing, qc.max_missing, qc.n_dropped_maf,
    qc.maf, qc.n_snps_kept,
)
