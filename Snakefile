# cereal3d: photos and scans of cereal organs -> measured traits -> genes.
# Usage: snakemake --cores 2   (runs the built-in demo batch with the default config)


configfile: "config/config.yaml"


include: "rules/common.smk"
include: "rules/simulate.smk"


rule all:
    input:
        get_final_targets,
    default_target: True
