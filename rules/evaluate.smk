# Every comparison of measurements with a reference: the sheets' manual measurements (tiller
# length, grain files) whenever a lab gives them, and the simulated truth of demo captures and scans
# behind one switch, validation.against_truth. These are the only rules besides simulation that
# read truth/ folders.
from cereal3d.evaluation.tiller import manual_tiller_lengths

MANUAL_TILLER_LENGTHS = manual_tiller_lengths(SAMPLES.loc[MEASURED])
TILLER_TRUTH = truth_of(MEASURED, "truth.json")
# The SfM and the scale of captures with a depth frame, against the simulated cameras.
CAMERA_TRUTH = truth_of(SCALED, "cameras.json")


# Camera centres against the simulated ones, after a similarity transform.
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


# The depth-frame scale against the simulated one.
rule validate_scale:
    input:
        scale="results/scale/{sample}/scale.json",
        sparse="results/sfm/{sample}/sparse",
        truth=f"{config['validation']['truth_root']}/{{sample}}/truth",
    output:
        json="results/validation/scale/{sample}.json",
    log:
        "logs/validation/scale_{sample}.log",
    benchmark:
        "benchmarks/validation/scale_{sample}.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/reconstruct.yaml"
    script:
        "../scripts/validate_scale.py"


rule validate_tiller:
    input:
        table="results/tables/tiller_traits.tsv",
        # truth/ folders: simulate_capture declares them as directory outputs
        truth=[os.path.dirname(f) for f in TILLER_TRUTH.values()],
    output:
        pairs="results/validation/tiller_pairs.tsv",
        metrics="results/validation/tiller_metrics.tsv",
        scatter=report(
            "results/validation/tiller_scatter.png",
            caption="../report/validation_tiller.rst",
            category="Validation",
        ),
    params:
        manual=MANUAL_TILLER_LENGTHS,
        truth_files=TILLER_TRUTH,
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


if MANUAL_TILLER_LENGTHS or TILLER_TRUTH:
    FINAL_TARGETS.extend(rules.validate_tiller.output)


GRAIN_REFERENCES = {scan: grain_reference(row) for scan, row in GRAIN_SCANS.iterrows()}


rule validate_grains:
    input:
        table="results/tables/grain_traits.tsv",
        references=[path for refs in GRAIN_REFERENCES.values() for path in refs.values()],
    output:
        metrics="results/validation/grain_metrics.tsv",
        pairs="results/validation/grain_pairs.tsv",
        sphere="results/validation/grain_sphere.json",
        scatter=report(
            "results/validation/grain_scatter.png",
            caption="../report/validation_grains.rst",
            category="Validation",
        ),
    params:
        references=GRAIN_REFERENCES,
        sphere_radius_mm=config["grains"]["sphere_radius_mm"],
    log:
        "logs/validation/grains.log",
    benchmark:
        "benchmarks/validation/grains.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/tiller.yaml"
    script:
        "../scripts/validate_grains.py"


FINAL_TARGETS.extend(expand(rules.validate_sfm.output.json, sample=CAMERA_TRUTH))
FINAL_TARGETS.extend(expand(rules.validate_scale.output.json, sample=CAMERA_TRUTH))
if any(GRAIN_REFERENCES.values()):
    FINAL_TARGETS.extend(rules.validate_grains.output)


# The GWAS against the demo population's planted QTLs (tiller and grain traits alike).
GWAS_QTL_TRUTH = f"{DEMO_OUTDIR}/population/truth/qtl.tsv"
if (
    config["gwas"]["genotypes"]
    and config["validation"]["against_truth"]
    and is_demo_path(config["gwas"]["genotypes"])
):

    rule validate_gwas:
        input:
            qtl=GWAS_QTL_TRUTH,
            summary="results/tables/gwas_summary.tsv",
            leads=get_gwas_trait_outputs("leads.tsv"),
            assoc=get_gwas_trait_outputs("assoc.tsv"),
        output:
            qtl="results/validation/gwas_qtl.tsv",
            traits="results/validation/gwas_traits.tsv",
        params:
            window_bp=1000 * config["gwas"]["clump"]["window_kb"],
        log:
            "logs/validation/gwas.log",
        benchmark:
            "benchmarks/validation/gwas.tsv"
        threads: 1
        resources:
            mem_mb=2000,
            runtime=5,
        conda:
            "../envs/gwas.yaml"
        script:
            "../scripts/validate_gwas.py"

    FINAL_TARGETS.extend(rules.validate_gwas.output)
