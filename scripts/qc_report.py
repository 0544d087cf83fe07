"""Rule qc_report: the per-sample QC table (the one onsuccess/onerror write to qc.tsv) as an HTML
page for `snakemake --report`."""

from cereal3d.io import script_logger, write_text
from cereal3d.qc import qc_html, qc_table

smk = snakemake  # noqa: F821 (snakemake injects it)
log = script_logger(smk.log[0], "qc_report")
table = qc_table(smk.params.samples, "results", "logs", smk.params.stages)
write_text(smk.output.html, qc_html(table))
log.info("%d samples in %s: %s", len(table), smk.output.html,
         table["status"].value_counts().to_dict())
