"""Rule gwas_lmm: one trait's GEMMA linear mixed model, its lambda_GC and significance counts."""

import shutil
import tempfile
from dataclasses import asdict
from pathlib import Path

import numpy as np
import pandas as pd

from cereal3d.gwas.gemma import lmm
from cereal3d.gwas.phenotypes import aligned
from cereal3d.gwas.plink import read_fam
from cereal3d.gwas.stats import bonferroni_threshold, kinship_principal_components, lambda_gc
from cereal3d.io import atomic_path, script_logger, write_json

log = script_logger(snakemake.log[0], "gwas_lmm")  # noqa: F821 (snakemake injects it)
trait = snakemake.wildcards.trait  # noqa: F821
params, inputs, out = snakemake.params, snakemake.input, snakemake.output  # noqa: F821
bfile = inputs.genotypes[0].removesuffix(".bed")
fam_ids = read_fam(f"{bfile}.fam")["iid"].tolist()
phenotype = aligned(pd.read_csv(inputs.phenotypes, sep="\t"), trait, fam_ids)
covariates = None
if params.lmm["n_pcs"] > 0:
    pcs = kinship_principal_components(np.loadtxt(inputs.kinship), params.lmm["n_pcs"])
    covariates = np.column_stack([np.ones(len(fam_ids)), pcs])

Path(out.assoc).parent.mkdir(parents=True, exist_ok=True)
with tempfile.TemporaryDirectory(dir=Path(out.assoc).parent, prefix=".gemma_") as workdir:
    fit = lmm(bfile, inputs.kinship, phenotype, workdir, params.lmm["test"], params.maf,
              params.max_missing, covariates, executable=params.gemma)
    for source, target in ((fit.assoc, out.assoc), (fit.log, out.gemma_log)):
        with atomic_path(target) as tmp:
            shutil.copyfile(source, tmp)

p = pd.read_csv(out.assoc, sep="\t")[f"p_{fit.test}"].to_numpy()
significance = params.significance
bonferroni_p = bonferroni_threshold(significance["bonferroni_alpha"], fit.n_snps)
result = {
    "trait": trait, **{k: v for k, v in asdict(fit).items() if k not in ("assoc", "log")},
    "p_column": f"p_{fit.test}", "lambda_gc": lambda_gc(p), "bonferroni_p": bonferroni_p,
    "n_significant_snps": int((p < bonferroni_p).sum()),
    "n_suggestive_snps": int((-np.log10(p) >= significance["suggestive_log10p"]).sum()),
    "n_pcs": params.lmm["n_pcs"],
}
write_json(out.fit, result)
log.info(
    "%s: n = %d, %d SNPs, pve = %.4f (se %.4f)%s, lambda_GC = %.3f, %d SNPs at Bonferroni p < %.3g",
    trait, fit.n_individuals, fit.n_snps, fit.pve, fit.se_pve,
    " AT THE REML UPPER BOUND (kinship ~ scaled identity; se meaningless)" if fit.reml_boundary else "",
    result["lambda_gc"], result["n_significant_snps"], bonferroni_p,
)
