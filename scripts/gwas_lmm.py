"""Rule gwas_lmm: one trait's GEMMA association table from its SNP chunks, its lambda_GC and
significance counts."""

from dataclasses import asdict
from pathlib import Path

import numpy as np
import pandas as pd

from cereal3d.gwas.gemma import concatenate_chunks, read_lmm
from cereal3d.gwas.plink import has_position
from cereal3d.gwas.stats import bonferroni_threshold, lambda_gc
from cereal3d.io import atomic_path, script_logger, write_json

log = script_logger(snakemake.log[0], "gwas_lmm")  # noqa: F821 (snakemake injects it)
trait = snakemake.wildcards.trait  # noqa: F821
params, inputs, out = snakemake.params, snakemake.input, snakemake.output  # noqa: F821
chunks = [read_lmm(Path(assoc), Path(gemma_log), params.lmm["test"])
          for assoc, gemma_log in zip(inputs.assoc, inputs.gemma_logs)]
with atomic_path(out.assoc) as assoc, atomic_path(out.gemma_log) as gemma_log:
    fit = concatenate_chunks(chunks, assoc, gemma_log)

table = pd.read_csv(out.assoc, sep="\t", usecols=["chr", "ps", f"p_{fit.test}"], dtype={"chr": str})
p = table[f"p_{fit.test}"].to_numpy()
significance = params.significance
bonferroni_p = bonferroni_threshold(significance["bonferroni_alpha"], fit.n_snps)
result = {
    "trait": trait, **{k: v for k, v in asdict(fit).items() if k not in ("assoc", "log")},
    "p_column": f"p_{fit.test}", "lambda_gc": lambda_gc(p), "bonferroni_p": bonferroni_p,
    "n_significant_snps": int((p < bonferroni_p).sum()),
    "n_suggestive_snps": int((-np.log10(p) >= significance["suggestive_log10p"]).sum()),
    "n_pcs": params.lmm["n_pcs"],
    "n_snps_without_position": int((~has_position(table["chr"], table["ps"])).sum()),
}
write_json(out.fit, result)
log.info(
    "%s: n = %d, %d SNPs in %d chunk(s), pve = %.4f (se %.4f)%s, lambda_GC = %.3f, %d SNPs at "
    "Bonferroni p < %.3g; covariates: intercept + %d kinship PCs (GEMMA's default: none)",
    trait, fit.n_individuals, fit.n_snps, len(chunks), fit.pve, fit.se_pve,
    " AT THE REML UPPER BOUND (kinship ~ scaled identity; se meaningless)" if fit.reml_boundary else "",
    result["lambda_gc"], result["n_significant_snps"], bonferroni_p, params.lmm["n_pcs"],
)
