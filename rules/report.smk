# Per-sample QC across stages: written at the end of every run, whether it succeeded or not, so a
# batch run with --keep-going still records how far each sample got and where its log is.
from cereal3d.io import write_tsv
from cereal3d.qc import qc_table


def write_qc_table() -> None:
    stages = {sample: STAGES_BY_KIND[kind] for sample, kind in SAMPLE_KINDS.items()}
    table = qc_table(zip(SAMPLES["sample"], SAMPLES["landrace"]), "results", "logs", stages)
    write_tsv("results/tables/qc.tsv", table)
    for row in table[table["status"] == "failed"].itertuples():
        print(f"cereal3d QC: sample {row.sample} failed in {row.failed_stage}; see {row.log}")
    for row in table[table["status"] == "not run"].itertuples():
        print(
            f"cereal3d QC: sample {row.sample} not run past {row.last_stage or 'its inputs'} "
            f"({row.not_run_stage} not targeted or not reached)"
        )


onsuccess:
    write_qc_table()


onerror:
    write_qc_table()
