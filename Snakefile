# cereal3d: photos and scans of cereal organs -> measured traits -> genes.
# Usage: snakemake --cores 2   (runs the built-in demo batch with the default config)


configfile: "config/config.yaml"


include: "rules/common.smk"
include: "rules/simulate.smk"
include: "rules/ingest.smk"
include: "rules/sfm.smk"
include: "rules/dense.smk"
include: "rules/scale.smk"
include: "rules/tiller.smk"
include: "rules/classify.smk"
include: "rules/validate.smk"
include: "rules/gwas.smk"
include: "rules/report.smk"


rule all:
    input:
        get_final_targets,
    default_target: True
