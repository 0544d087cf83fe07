# Grain scans: the demo batch (simulate), one job per scan (segmentation, completion, 25 traits),
# the table over all scans (its validation: rules/evaluate.smk).
from cereal3d.simulate.grain_batch import GrainDemoConfig
from cereal3d.grains.stage import StageLayout

GRAIN_DEMO_DIR = f"{DEMO_OUTDIR}/grains"
GRAIN_DEMO = GrainDemoConfig.from_config(
    config["demo"]["grains"], StageLayout.from_config(config["grains"]["layout"])
)
GRAIN_DEMO_SPECS = GRAIN_DEMO.scan_specs()
# the landrace panel: scan -> landrace (its grains drawn from the population's truth)
GRAIN_PANEL_SCANS = GRAIN_DEMO.panel.scans() if GRAIN_DEMO.panel else {}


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


rule simulate_panel_grain_scan:
    input:
        truth_traits=f"{DEMO_OUTDIR}/population/truth/traits.tsv",
    output:
        ply=f"{GRAIN_DEMO_DIR}/{{panel_scan}}.ply",
        truth=f"{GRAIN_DEMO_DIR}/truth/{{panel_scan}}.tsv",
        labels=f"{GRAIN_DEMO_DIR}/labels/{{panel_scan}}.tsv",
        manual=f"{GRAIN_DEMO_DIR}/manual/{{panel_scan}}.tsv",
    params:
        demo=GRAIN_DEMO,
        landrace=lambda wildcards: GRAIN_PANEL_SCANS[wildcards.panel_scan],
        traits=config["demo"]["population"]["traits"],
        seed=config["demo"]["seed"],
        outdir=lambda wildcards, output: os.path.dirname(output.ply),
    log:
        "logs/simulate/grains_{panel_scan}.log",
    benchmark:
        "benchmarks/simulate/grains_{panel_scan}.tsv"
    wildcard_constraints:
        panel_scan="|".join(map(re.escape, GRAIN_PANEL_SCANS)) or "^$",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=5,
    conda:
        "../envs/simulate.yaml"
    script:
        "../scripts/simulate_panel_grains.py"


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


rule grain_landrace_table:
    input:
        table="results/tables/grain_traits.tsv",
    output:
        tsv="results/tables/grain_landrace_traits.tsv",
    params:
        cfg=config["grains"]["landrace_means"],
    log:
        "logs/grains/landrace_table.log",
    benchmark:
        "benchmarks/grains/landrace_table.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/tiller.yaml"
    script:
        "../scripts/grain_landrace_table.py"


if len(GRAIN_SCANS):
    FINAL_TARGETS.extend(rules.grain_table.output)
if GRAIN_LANDRACE_SCANS:
    FINAL_TARGETS.extend(rules.grain_landrace_table.output)
