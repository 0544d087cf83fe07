# Validation of the tiller traits: against the sheet's manual tiller length and, for simulated
# captures, against their truth (the only rule besides simulation that reads truth/ folders).
from cereal3d.evaluation.tiller import manual_tiller_lengths, truth_files

MANUAL_TILLER_LENGTHS = manual_tiller_lengths(SAMPLES.loc[MEASURED])
TILLER_TRUTH = (
    truth_files(
        MEASURED,
        config["validation"]["truth_root"],
        DEMO_OUTDIR if config["demo"]["enabled"] else None,
    )
    if config["validation"]["against_truth"]
    else {}
)


rule validate_tiller:
    input:
        table="results/tables/tiller_traits.tsv",
        # truth/ folders: simulate_capture declares them as directory outputs
        truth=[os.path.dirname(f) for f in TILLER_TRUTH.values()],
    output:
        pairs="results/validation/tiller_pairs.tsv",
        metrics="results/validation/tiller_metrics.tsv",
        scatter=report(
            "results/validation/tiller_scatter.png",
            caption="../report/validation_tiller.rst",
            category="Validation",
        ),
    params:
        manual=MANUAL_TILLER_LENGTHS,
        truth_files=TILLER_TRUTH,
    log:
        "logs/validation/tiller.log",
    benchmark:
        "benchmarks/validation/tiller.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/tiller.yaml"
    script:
        "../scripts/validate_tiller.py"


if MANUAL_TILLER_LENGTHS or TILLER_TRUTH:
    FINAL_TARGETS.extend(rules.validate_tiller.output)
