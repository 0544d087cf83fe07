"""Rule gwas_lmm_chunk: GEMMA's linear mixed model for one trait on one chunk of the SNPs."""

import shutil
import tempfile
from pathlib import Path

from cereal3d.gwas.gemma import lmm
from cereal3d.io import atomic_path, script_logger

log = script_logger(snakemake.log[0], "gwas_lmm_chunk")  # noqa: F821 (snakemake injects it)
params, inputs, out = snakemake.params, snakemake.input, snakemake.output  # noqa: F821
Path(out.assoc).parent.mkdir(parents=True, exist_ok=True)
with tempfile.TemporaryDirectory(dir=Path(out.assoc).parent, prefix=".gemma_") as workdir:
    fit = lmm(inputs.genotypes[0].removesuffix(".bed"), inputs.kinship, inputs.phenotype, workdir,
              params.test, params.maf, params.max_missing, inputs.covariates, inputs.snps,
              executable=params.gemma)
    for source, target in ((fit.assoc, out.assoc), (fit.log, out.gemma_log)):
        with atomic_path(target) as tmp:
            shutil.copyfile(source, tmp)
log.info("%s chunk %s: %d SNPs, n = %d, pve = %.4f; MAF >= %g (GEMMA's default 0.01), missing <= %g",
         snakemake.wildcards.trait, snakemake.wildcards.chunk, fit.n_snps, fit.n_individuals,  # noqa: F821
         fit.pve, params.maf, params.max_missing)
