# Per-sample QC across stages. qc.tsv is written at the end of every run, whether it succeeded or
# not, so a batch run with --keep-going still records how far each sample got and where its log
# is. The qc_report rule renders the same table for `snakemake --report`: it waits on every stage
# output the table reads, so it runs last in a run where every sample completed (and again only
# when one of them changes); where a sample failed, it does not run and qc.tsv holds the failure.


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


onsuccess:
    write_qc_table()


onerror:
    write_qc_table()
