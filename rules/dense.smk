# Dense reconstruction: COLMAP PatchMatch + fusion on CUDA, else the CPU multi-view plane sweep.


def dense_uses_gpu() -> bool:
    """Whether the dense rule runs COLMAP PatchMatch, so needs a GPU (decided where Snakemake loads:
    `auto` counts only when this machine has a CUDA build and a visible device; on clusters whose
    login nodes have no GPU, set dense.backend to colmap to ask for one)."""
    backend = config["dense"]["backend"]
    if backend != "auto":
        return backend == "colmap"
    try:
        from cereal3d.dense.colmap_backend import choose_backend, detect_cuda
    except ImportError:
        return False
    return choose_backend("auto", detect_cuda()) == "colmap"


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


FINAL_TARGETS.extend(expand(rules.dense.output.json, sample=SAMPLES.index))
