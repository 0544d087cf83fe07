# cereal3d: photos and scans of cereal organs -> measured traits -> genes.
# Usage: snakemake --cores 2   (runs the built-in demo batch with the default config)


import os

from cereal3d.config_file import check_config_yaml
from cereal3d.errors import InputError
from snakemake.exceptions import WorkflowError

try:  # Snakemake's own message for a YAML slip names no line
    if os.path.exists("config/config.yaml"):
        check_config_yaml("config/config.yaml")
except InputError as error:
    raise WorkflowError(str(error)) from None


configfile: "config/config.yaml"


include: "rules/common.smk"
include: "rules/simulate.smk"
include: "rules/ingest.smk"
include: "rules/sfm.smk"
include: "rules/dense.smk"
include: "rules/scale.smk"
include: "rules/tiller.smk"
include: "rules/validate.smk"
include: "rules/gwas.smk"
include: "rules/report.smk"


rule all:
    input:
        get_final_targets,
    default_target: True
