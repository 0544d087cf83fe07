# Structure from motion: pycolmap SIFT + matching on chosen pairs + incremental mapping (CPU).


rule sfm:
    input:
        manifest="results/ingest/{sample}/manifest.json",
        images="results/ingest/{sample}/images",
    output:
        sparse=directory("results/sfm/{sample}/sparse"),
        json="results/sfm/{sample}/sfm.json",
    params:
        cfg=config["sfm"],
    log:
        "logs/sfm/{sample}.log",
    benchmark:
        "benchmarks/sfm/{sample}.tsv"
    threads: 2
    resources:
        mem_mb=6000,
        runtime=120,
    conda:
        "../envs/reconstruct.yaml"
    script:
        "../scripts/sfm.py"


FINAL_TARGETS.extend(expand(rules.sfm.output.json, sample=RECONSTRUCTED))
