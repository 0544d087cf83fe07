# Scale from the depth frame (KDE peak of SfM depth / sensor depth) and the actual-size models.


rule scale:
    input:
        sparse="results/sfm/{sample}/sparse",
        manifest="results/ingest/{sample}/manifest.json",
    output:
        json="results/scale/{sample}/scale.json",
        plot=report(
            "results/scale/{sample}/kde.png",
            caption="../report/scale.rst",
            category="Scale",
        ),
    params:
        cfg=config["scale"],
    log:
        "logs/scale/{sample}.log",
    benchmark:
        "benchmarks/scale/{sample}.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    conda:
        "../envs/reconstruct.yaml"
    script:
        "../scripts/scale.py"


rule model:
    input:
        scale="results/scale/{sample}/scale.json",
        dense="results/dense/{sample}/fused.ply",
        sparse="results/sfm/{sample}/sparse",
    output:
        ply="results/models/{sample}.ply",
        sparse=directory("results/models/{sample}_sparse"),
    log:
        "logs/model/{sample}.log",
    benchmark:
        "benchmarks/model/{sample}.tsv"
    threads: 1
    resources:
        mem_mb=4000,
        runtime=10,
    conda:
        "../envs/reconstruct.yaml"
    script:
        "../scripts/model.py"


# Every reconstructed sample gets a scale.json (one without depth frames: a note that its model
# stays in SfM units); only those with a scale get a model in mm.
FINAL_TARGETS.extend(expand(rules.scale.output.json, sample=RECONSTRUCTED))
FINAL_TARGETS.extend(expand(rules.model.output.ply, sample=SCALED))
