# cereal3d: photos and scans of cereal organs -> measured traits -> genes.
# Usage: snakemake --cores 2   (runs the built-in demo batch with the default config)
#        snakemake --cores 2 --configfile my_batch.yaml   (a lab's batch: config/batch.example.yaml)
# The defaults load from this workflow's folder, so it runs from any working directory
# (snakemake -s path/to/Snakefile, or --directory DIR); relative paths in config files and
# sheets resolve against the working directory.


import os

from cereal3d.config_file import check_config_yaml
from cereal3d.errors import InputError
from snakemake.exceptions import WorkflowError

DEFAULT_CONFIG = os.path.join(workflow.basedir, "config", "config.yaml")
DEMO_CONFIG = os.path.join(workflow.basedir, "config", "demo.yaml")  # the demo generator
# The default configs, and every --configfile file (Snakemake has read those already; one it
# cannot parse stopped it with its own message, and `python -m cereal3d.config_file FILE` names
# the line): a tab or a tag is refused with the file and line, as Snakemake's message is not.
CONFIG_FILES = [DEFAULT_CONFIG, DEMO_CONFIG, *map(str, workflow.overwrite_configfiles)]

try:
    for path in CONFIG_FILES:
        if os.path.exists(path):
            check_config_yaml(path)
except InputError as error:
    raise WorkflowError(str(error)) from None


configfile: DEFAULT_CONFIG
configfile: DEMO_CONFIG


include: "rules/common.smk"
include: "rules/simulate.smk"
include: "rules/ingest.smk"
include: "rules/sfm.smk"
include: "rules/dense.smk"
include: "rules/scale.smk"
include: "rules/tiller.smk"
include: "rules/grains.smk"
include: "rules/classify.smk"
include: "rules/evaluate.smk"


if config["gwas"]["genotypes"]:  # null: a batch without GWAS

    include: "rules/gwas.smk"


include: "rules/report.smk"


rule all:
    input:
        get_final_targets,
    default_target: True
