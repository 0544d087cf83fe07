# Dense reconstruction: COLMAP PatchMatch + fusion on CUDA, else the CPU multi-view plane sweep.


DENSE_GPUS = int(dense_uses_gpu())


rule dense:
    input:
        sparse="results/sfm/{sample}/sparse",
        images="results/ingest/{sample}/images",
    output:
        ply="results/dense/{sample}/fused.ply",
        json="results/dense/{sample}/dense.json",
    params:
        cfg=config["dense"],
    log:
        "logs/dense/{sample}.log",
    benchmark:
        "benchmarks/dense/{sample}.tsv"
    threads: 2
    resources:
        mem_mb=8000,
        runtime=240,
        gpu=DENSE_GPUS,
    conda:
        "../envs/reconstruct.yaml"
    script:
        "../scripts/dense.py"


FINAL_TARGETS.extend(expand(rules.dense.output.json, sample=RECONSTRUCTED))
