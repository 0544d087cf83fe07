# Per-sample QC across stages. qc.tsv is written at the end of every run, whether it succeeded or
# not, so a batch run with --keep-going still records how far each sample got and where its log
# is. The qc_report rule renders the same table for `snakemake --report`: it waits on every stage
# output the table reads, so it runs last in a run where every sample completed (and again only
# when one of them changes); where a sample failed, it does not run and qc.tsv holds the failure.
from cereal3d.io import write_tsv
from cereal3d.qc import qc_table, stage_files

QC_SAMPLES = list(zip(SAMPLES["sample"], SAMPLES["landrace"]))
QC_STAGES = {sample: STAGES_BY_KIND[kind] for sample, kind in SAMPLE_KINDS.items()}


def get_qc_stage_files(wildcards) -> list[str]:
    """Every per-sample stage summary the QC table reads."""
    return [
        str(path)
        for sample, stages in QC_STAGES.items()
        for path in stage_files(sample, "results", stages)
    ]


rule qc_report:
    input:
        stages=get_qc_stage_files,
    output:
        html=report(
            "results/tables/qc.html",
            caption="../report/qc.rst",
            category="QC",
        ),
    params:
        samples=QC_SAMPLES,
        stages=QC_STAGES,
    log:
        "logs/report/qc.log",
    benchmark:
        "benchmarks/report/qc.tsv"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    conda:
        "../envs/report.yaml"
    script:
        "../scripts/qc_report.py"


if QC_SAMPLES:
    FINAL_TARGETS.extend(rules.qc_report.output)


def write_qc_table() -> None:
    table = qc_table(QC_SAMPLES, "results", "logs", QC_STAGES)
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
