"""Rule gwas_genotype_qc: drop SNPs by MAF and missingness (config), write the PLINK files GEMMA
reads, and the kept SNPs cut into the chunks that GEMMA runs side by side."""

from dataclasses import asdict

from cereal3d.gwas.plink import read_plink, write_plink
from cereal3d.gwas.qc import filter_snps, snp_chunks
from cereal3d.io import atomic_path, script_logger, write_json

log = script_logger(snakemake.log[0], "gwas_genotype_qc")  # noqa: F821 (snakemake injects it)
params, out = snakemake.params, snakemake.output  # noqa: F821
genotypes = read_plink(snakemake.input[0].removesuffix(".bed"))  # noqa: F821
kept, qc = filter_snps(genotypes, params.maf, params.max_missing)
write_plink(out[0].removesuffix(".bed"), kept)
write_json(out.report, asdict(qc))
for path, ids in zip(out.chunks, snp_chunks(kept.bim["snp"], len(out.chunks), snakemake.input[1])):  # noqa: F821
    with atomic_path(path) as tmp:
        tmp.write_text("".join(f"{snp}\n" for snp in ids))
log.info(
    "%d individuals; %d SNPs in, %d dropped for missingness > %g, %d for MAF < %g (GEMMA's "
    "default 0.01), %d kept in %d chunk(s)",
    qc.n_individuals, qc.n_snps_in, qc.n_dropped_missing, qc.max_missing, qc.n_dropped_maf,
    qc.maf, qc.n_snps_kept, len(out.chunks),
)
if qc.n_kept_without_position:
    log.warning("%d kept SNPs have no position (chromosome 0 or position <= 0 in the .bim): GEMMA "
                "tests them, but they join no locus and are not drawn on the Manhattan plot",
                qc.n_kept_without_position)
