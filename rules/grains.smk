# Grain scans: the demo batch (simulate), one job per scan (segmentation, completion, 25 traits),
# the table over all scans (its validation: rules/evaluate.smk).
from cereal3d.simulate.grain_batch import GrainDemoConfig
from cereal3d.grains.stage import StageLayout

GRAIN_DEMO_DIR = f"{DEMO_OUTDIR}/grains"
GRAIN_DEMO_SPECS = GrainDemoConfig.from_config(
    config["demo"]["grains"], StageLayout.from_config(config["grains"]["layout"])
).scan_specs()


wildcard_constraints:
    scan="|".join(map(re.escape, GRAIN_SCANS.index)) if len(GRAIN_SCANS) else "[^/]+",


rule simulate_grain_scan:
    output:
        ply=f"{GRAIN_DEMO_DIR}/{{demo_scan}}.ply",
        truth=f"{GRAIN_DEMO_DIR}/truth/{{demo_scan}}.tsv",
        labels=f"{GRAIN_DEMO_DIR}/labels/{{demo_scan}}.tsv",
        manual=f"{GRAIN_DEMO_DIR}/manual/{{demo_scan}}.tsv",
    params:
        spec=lambda wildcards: GRAIN_DEMO_SPECS[wildcards.demo_scan],
        seed=config["demo"]["seed"],
        outdir=lambda wildcards, output: os.path.dirname(output.ply),
    log:
        "logs/simulate/grains_{demo_scan}.log",
    benchmark:
        "benchmarks/simulate/grains_{demo_scan}.tsv"
    wildcard_constraints:
        demo_scan="|".join(map(re.escape, GRAIN_DEMO_SPECS)),
    threads: 1
    resources:
        mem_mb=3000,
        runtime=10,
    conda:
        "../envs/simulate.yaml"
    script:
        "../scripts/simulate_grains.py"


rule grains:
    input:
        scan=lambda wildcards: get_grain_scan(wildcards)["ply"],
    output:
        ply="results/grains/{scan}/labelled.ply",
        traits="results/grains/{scan}/traits.tsv",
        qc="results/grains/{scan}/qc.json",
        figure=report(
            "results/grains/{scan}/layout.png",
            caption="../report/grains_layout.rst",
            category="Grains",
        ),
    params:
        cfg=config["grains"],
        layout=lambda wildcards: get_grain_scan(wildcards)["layout"],
        fixture_depth_mm=get_fixture_depth_mm,
    log:
        "logs/grains/{scan}.log",
    benchmark:
        "benchmarks/grains/{scan}.tsv"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=10,
    conda:
        "../envs/tiller.yaml"
    script:
        "../scripts/grains.py"


rule grain_table:
    input:
        traits=expand("results/grains/{scan}/traits.tsv", scan=GRAIN_SCANS.index),
        labels=[row["labels"] for _, row in GRAIN_SCANS.iterrows() if row.get("labels")],
    output:
        tsv="results/tables/grain_traits.tsv",
    params:
        sheet=GRAIN_SCANS.to_dict("records"),
    log:
        "logs/grains/table.log",
    benchmark:
        "benchmarks/grains/table.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/tiller.yaml"
    script:
        "../scripts/grain_table.py"


if len(GRAIN_SCANS):
    FINAL_TARGETS.extend(rules.grain_table.output)
