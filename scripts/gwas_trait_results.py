"""Rule gwas_trait_results: one trait's GEMMA association table from its SNP chunks, lambda_GC and
significance counts, lead SNPs, candidate genes, Manhattan and QQ plots (one job per trait, so
that the 165k-row table is read once)."""

from pathlib import Path

import pandas as pd

from cereal3d.gwas import clump, plots
from cereal3d.gwas.gemma import concatenate_chunks, read_lmm
from cereal3d.gwas.summary import fit_record
from cereal3d.io import atomic_path, script_logger, write_json, write_tsv

log = script_logger(snakemake.log[0], "gwas_trait_results")  # noqa: F821 (snakemake injects it)
trait = snakemake.wildcards.trait  # noqa: F821
params, inputs, out = snakemake.params, snakemake.input, snakemake.output  # noqa: F821
chunks = [read_lmm(Path(assoc), Path(gemma_log), params.lmm["test"])
          for assoc, gemma_log in zip(inputs.assoc, inputs.gemma_logs)]
with atomic_path(out.assoc) as assoc_path, atomic_path(out.gemma_log) as gemma_log:
    fit = concatenate_chunks(chunks, assoc_path, gemma_log)
    assoc = pd.read_csv(assoc_path, sep="\t")
record = fit_record(trait, fit, assoc, params.significance, params.lmm["n_pcs"])
write_json(out.fit, record)
log.info(
    "%s: n = %d, %d SNPs in %d chunk(s) (%d without position), pve = %.4f (se %.4f)%s, lambda_GC = "
    "%.3f, %d SNPs at Bonferroni p < %.3g; covariates: intercept + %d kinship PCs (GEMMA's "
    "default: none)", trait, fit.n_individuals, fit.n_snps, len(chunks),
    record["n_snps_without_position"], fit.pve, fit.se_pve,
    " AT THE REML UPPER BOUND (kinship ~ scaled identity; se meaningless)" if fit.reml_boundary else "",
    record["lambda_gc"], record["n_significant_snps"], record["bonferroni_p"], params.lmm["n_pcs"],
)

p_column = record["p_column"]
suggestive_p = 10.0 ** -params.significance["suggestive_log10p"]
threshold = record["bonferroni_p"] if params.clump["threshold"] == "bonferroni" else suggestive_p
leads = clump.clump(assoc, p_column, threshold, params.clump["window_kb"])
for hit in clump.unplaced_hits(assoc, p_column, threshold).itertuples():
    log.warning("%s: %s (p = %.3g) passes the %s threshold but has no position in the .bim: it "
                "joins no locus and has no candidate genes", trait, hit.rs, getattr(hit, p_column),
                params.clump["threshold"])
genes = clump.read_gff3_genes(inputs.annotation)
known = clump.read_known_genes(inputs.known_genes[0]) if inputs.known_genes else None
candidates = clump.candidate_genes(leads, genes, known)
leads = clump.annotate_leads(leads, candidates)
write_tsv(out.leads, leads)
write_tsv(out.candidates, candidates)

labels = {locus: clump.lead_label(locus, candidates) for locus in leads["locus"]}
plots.manhattan(out.manhattan, assoc, p_column, trait, params.significance["suggestive_log10p"],
                record["bonferroni_p"], leads, labels)
plots.qq(out.qq, assoc[p_column].to_numpy(), trait, record["lambda_gc"])
for lead in leads.itertuples():
    log.info("%s locus %d: %s chr%s:%d p = %.3g, %d genes in +-%g kb%s", trait, lead.locus, lead.snp,
             lead.chrom, lead.pos, lead.p, lead.n_candidate_genes, params.clump["window_kb"],
             f", known: {lead.known_genes}" if lead.known_genes else "")
log.info("%s: %d loci, %d candidate genes, lambda_GC = %.3f", trait, len(leads), len(candidates),
         record["lambda_gc"])
