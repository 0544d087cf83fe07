# Grain classification from the 25 grain traits (filled/unfilled, indica/japonica, variety): six
# models under two presets, stratified folds grouped by scan; grain_predict labels new scans.
CLASSIFY = config["classify"]
CLASSIFY_DIR = "results/grains/classify"
# the demo's landrace panel stays out of the tasks unless demo.grains.panel.classify
CLASSIFY_SKIP_SCANS = (
    list(GRAIN_PANEL_SCANS)
    if config["demo"]["enabled"] and not config["demo"]["grains"]["panel"]["classify"]
    else []
)


wildcard_constraints:
    task="|".join(map(re.escape, CLASSIFY["tasks"])),


rule grain_classify:
    input:
        table=CLASSIFY["table"],
    output:
        metrics=f"{CLASSIFY_DIR}/{{task}}/cv_metrics.tsv",
        importance=f"{CLASSIFY_DIR}/{{task}}/importance.tsv",
        confusion=report(
            expand(
                "results/grains/classify/{{task}}/confusion_{preset}.png",
                preset=CLASSIFY["presets"],
            ),
            caption="../report/classify_confusion.rst",
            category="Grain classification",
            subcategory="{task}",
        ),
        roc=report(
            expand(
                "results/grains/classify/{{task}}/roc_{preset}.png", preset=CLASSIFY["presets"]
            ),
            caption="../report/classify_roc.rst",
            category="Grain classification",
            subcategory="{task}",
        ),
        models=directory(f"{CLASSIFY_DIR}/{{task}}/model"),
    params:
        cfg=CLASSIFY,
        skip_scans=CLASSIFY_SKIP_SCANS,
    log:
        "logs/classify/{task}.log",
    benchmark:
        "benchmarks/classify/{task}.tsv"
    threads: 2
    resources:
        mem_mb=3000,
        runtime=30,
    conda:
        "../envs/classify.yaml"
    script:
        "../scripts/grain_classify.py"


rule grain_trait_figures:
    input:
        table=CLASSIFY["table"],
    output:
        correlation=report(
            f"{CLASSIFY_DIR}/trait_correlation.png",
            caption="../report/classify_correlation.rst",
            category="Grain classification",
        ),
        filled=report(
            f"{CLASSIFY_DIR}/filled_by_variety.png",
            caption="../report/classify_filled.rst",
            category="Grain classification",
        ),
    params:
        cfg=CLASSIFY,
        skip_scans=CLASSIFY_SKIP_SCANS,
    log:
        "logs/classify/trait_figures.log",
    benchmark:
        "benchmarks/classify/trait_figures.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/classify.yaml"
    script:
        "../scripts/grain_trait_figures.py"


rule grain_predict:
    input:
        table=CLASSIFY["predict"]["table"],
        models=f"{CLASSIFY_DIR}/{{task}}/model",
    output:
        predictions=f"{CLASSIFY_DIR}/{{task}}/predictions.tsv",
    params:
        cfg=CLASSIFY,
    log:
        "logs/classify/{task}_predict.log",
    benchmark:
        "benchmarks/classify/{task}_predict.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/classify.yaml"
    script:
        "../scripts/grain_predict.py"


if CLASSIFY["enabled"] and len(GRAIN_SCANS):
    FINAL_TARGETS.extend(
        expand(f"{CLASSIFY_DIR}/{{task}}/cv_metrics.tsv", task=CLASSIFY["tasks"])
        + rules.grain_trait_figures.output
    )
    if CLASSIFY["predict"]["enabled"]:
        FINAL_TARGETS.extend(
            expand(f"{CLASSIFY_DIR}/{{task}}/predictions.tsv", task=CLASSIFY["predict"]["tasks"])
        )
