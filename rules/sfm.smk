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


# Demo only: camera centres against the simulated truth (validation may read truth/).
rule validate_sfm:
    input:
        sparse="results/sfm/{sample}/sparse",
        cameras=f"{config['validation']['truth_root']}/{{sample}}/truth",
    output:
        json="results/validation/sfm/{sample}.json",
    log:
        "logs/validation/sfm_{sample}.log",
    benchmark:
        "benchmarks/validation/sfm_{sample}.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/reconstruct.yaml"
    script:
        "../scripts/validate_sfm.py"


FINAL_TARGETS.extend(expand(rules.sfm.output.json, sample=RECONSTRUCTED))
if config["demo"]["enabled"]:
    FINAL_TARGETS.extend(expand(rules.validate_sfm.output.json, sample=SCALED))
