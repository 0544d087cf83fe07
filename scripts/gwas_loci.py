"""Rule gwas_loci: lead SNPs, candidate genes, Manhattan and QQ plots of one trait."""

import pandas as pd

from cereal3d.gwas import clump, plots
from cereal3d.io import read_json, script_logger, write_tsv

log = script_logger(snakemake.log[0], "gwas_loci")  # noqa: F821 (snakemake injects it)
trait = snakemake.wildcards.trait  # noqa: F821
params, inputs, out = snakemake.params, snakemake.input, snakemake.output  # noqa: F821
fit = read_json(inputs.fit)
assoc = pd.read_csv(inputs.assoc, sep="\t")
suggestive_p = 10.0 ** -params.significance["suggestive_log10p"]
threshold = fit["bonferroni_p"] if params.clump["threshold"] == "bonferroni" else suggestive_p

leads = clump.clump(assoc, fit["p_column"], threshold, params.clump["window_kb"])
for hit in clump.unplaced_hits(assoc, fit["p_column"], threshold).itertuples():
    log.warning("%s: %s (p = %.3g) passes the %s threshold but has no position in the .bim: it "
                "joins no locus and has no candidate genes", trait, hit.rs,
                getattr(hit, fit["p_column"]), params.clump["threshold"])
genes = clump.read_gff3_genes(inputs.annotation)
known = clump.read_known_genes(inputs.known_genes[0]) if inputs.known_genes else None
candidates = clump.candidate_genes(leads, genes, known)
leads = clump.annotate_leads(leads, candidates)
write_tsv(out.leads, leads)
write_tsv(out.candidates, candidates)

labels = {locus: clump.lead_label(locus, candidates) for locus in leads["locus"]}
plots.manhattan(out.manhattan, assoc, fit["p_column"], trait, params.significance["suggestive_log10p"],
                fit["bonferroni_p"], leads, labels)
plots.qq(out.qq, assoc[fit["p_column"]].to_numpy(), trait, fit["lambda_gc"])
for lead in leads.itertuples():
    log.info("%s locus %d: %s chr%s:%d p = %.3g, %d genes in +-%g kb%s", trait, lead.locus, lead.snp,
             lead.chrom, lead.pos, lead.p, lead.n_candidate_genes, params.clump["window_kb"],
             f", known: {lead.known_genes}" if lead.known_genes else "")
log.info("%s: %d loci, %d candidate genes, lambda_GC = %.3f", trait, len(leads), len(candidates),
         fit["lambda_gc"])
