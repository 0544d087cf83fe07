# Ingest: every input file of a capture accepted or rejected with a reason; usable images staged
# (symlinks, or JPEG for video frames and HEIC) in the folder layout structure from motion reads.


rule ingest:
    input:
        images=get_images,
        depth=get_depth,
        calibration=get_calibration,
    output:
        manifest="results/ingest/{sample}/manifest.json",
        images=directory("results/ingest/{sample}/images"),
    params:
        cfg=config["ingest"],
    log:
        "logs/ingest/{sample}.log",
    benchmark:
        "benchmarks/ingest/{sample}.tsv"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=20,
    conda:
        "../envs/reconstruct.yaml"
    script:
        "../scripts/ingest.py"


FINAL_TARGETS.extend(expand(rules.ingest.output.manifest, sample=RECONSTRUCTED))
