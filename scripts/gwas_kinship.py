"""Rule gwas_kinship: the centred relatedness matrix (gemma -gk 1) once for every trait, and its top
eigenvectors with an intercept as the LMM's covariates."""

import shutil
import tempfile
from pathlib import Path

import numpy as np

from cereal3d.gwas.gemma import kinship, write_covariates
from cereal3d.gwas.plink import read_fam
from cereal3d.gwas.stats import kinship_principal_components
from cereal3d.io import atomic_path, script_logger

log = script_logger(snakemake.log[0], "gwas_kinship")  # noqa: F821 (snakemake injects it)
params, out = snakemake.params, snakemake.output  # noqa: F821
bfile = snakemake.input[0].removesuffix(".bed")  # noqa: F821
n = len(read_fam(f"{bfile}.fam"))
Path(out.kinship).parent.mkdir(parents=True, exist_ok=True)
with tempfile.TemporaryDirectory(dir=Path(out.kinship).parent, prefix=".gemma_") as workdir:
    run = kinship(bfile, n, workdir, params.maf, params.max_missing, executable=params.gemma)
    for source, target in ((run.output("cXX.txt"), out.kinship), (run.output("log.txt"), out.gemma_log)):
        with atomic_path(target) as tmp:
            shutil.copyfile(source, tmp)
log.info("%s: %d x %d kinship from %s SNPs, over all %d genotyped landraces (GEMMA's -gk alone "
         "would use only those with a phenotype)", " ".join(run.command), n, n,
         run.log.get("number of analyzed SNPs/var", "?"), n)

pcs = kinship_principal_components(np.loadtxt(out.kinship), params.n_pcs)
with atomic_path(out.covariates) as tmp:
    write_covariates(tmp, np.column_stack([np.ones(n), pcs]))
log.info("covariates: intercept + top %d kinship eigenvectors (gwas.lmm.n_pcs; GEMMA's default is "
         "none)", params.n_pcs)
