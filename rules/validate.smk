# Validation of the tiller traits: against the sheet's manual tiller length and, for simulated
# captures, against their truth (the only rule besides simulation that reads truth/ folders).


def get_truth_files(wildcards=None) -> dict[str, str]:
    """truth.json of each sample whose capture has one (demo captures), when validation asks for it."""
    if not config["validation"]["against_truth"]:
        return {}
    root = config["validation"]["truth_root"]
    files = {s: f"{root}/{s}/truth/truth.json" for s in SAMPLES.index}
    return {s: f for s, f in files.items() if is_demo_path(f) or os.path.exists(f)}


def get_manual_lengths() -> dict[str, float]:
    column = "manual_tiller_length_cm"
    if column not in SAMPLES:
        return {}
    return {s: float(v) for s, v in SAMPLES[column].items() if v is not None}


rule validate_tiller:
    input:
        table="results/tables/tiller_traits.tsv",
        # the truth/ folders (directory outputs of simulate_capture); the script reads truth.json
        truth=lambda wildcards: [os.path.dirname(f) for f in get_truth_files().values()],
    output:
        pairs="results/validation/tiller_pairs.tsv",
        metrics="results/validation/tiller_metrics.tsv",
        scatter=report(
            "results/validation/tiller_scatter.png",
            caption="../report/validation_tiller.rst",
            category="Validation",
        ),
    params:
        manual=get_manual_lengths(),
        truth_files=get_truth_files(),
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


if get_manual_lengths() or get_truth_files():
    FINAL_TARGETS.extend(rules.validate_tiller.output)
