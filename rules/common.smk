# Loads and validates the config and sample sheets; the only place that knows where inputs live.
import os
import re
from pathlib import Path

import pandas as pd
import yaml
from snakemake.exceptions import WorkflowError
from snakemake.utils import min_version, validate

from cereal3d.errors import InputError
from cereal3d.sheets import check_something_selected, read_sheet_table

min_version("9.0")


validate(config, schema="../config/schemas/config.schema.yaml")


def read_sheet(path: str, schema: str, index: str) -> pd.DataFrame:
    """Read a TSV sheet, validate each row against its schema and index it by `index`."""
    if not os.path.exists(path):
        raise WorkflowError(
            f"sample sheet {path} does not exist; set its path in config/config.yaml"
        )
    required = yaml.safe_load(Path(workflow.basedir, "rules", schema).read_text())["required"]
    try:
        sheet = read_sheet_table(path, required, names=(index, "landrace"))
    except InputError as error:
        raise WorkflowError(str(error)) from None
    numeric = [c for c in sheet.columns if c.endswith(("_cm", "_mm"))]
    for column in numeric:
        values = pd.to_numeric(sheet[column], errors="coerce")
        bad = sheet[column].notna() & values.isna()
        if bad.any():
            row = sheet.index[bad][0] + 2
            raise WorkflowError(
                f"{path} line {row}: column '{column}' holds '{sheet.loc[bad, column].iloc[0]}', "
                "which is not a number; write a number or leave the cell empty"
            )
        sheet[column] = values.astype(object).where(values.notna(), None)
    try:
        validate(sheet, schema=schema)
    except WorkflowError as error:
        raise WorkflowError(f"{path} does not match {schema}:\n{error}") from None
    duplicated = sheet[index][sheet[index].duplicated()].unique().tolist()
    if duplicated:
        raise WorkflowError(
            f"{path}: {index} names must be unique; repeated: {', '.join(duplicated)}"
        )
    return sheet.set_index(index, drop=False)


def read_optional_sheet(key: str, schema: str, required: list[str]) -> pd.DataFrame:
    """The sheet that config key `key` names, indexed by its first required column, or an empty
    one with the required columns when the key is null (a batch without tiller captures, or
    without grain scans)."""
    if config.get(key):
        return read_sheet(config[key], schema, required[0])
    return pd.DataFrame(columns=required).set_index(required[0], drop=False)


SAMPLES = read_optional_sheet(
    "samples", "../config/schemas/samples.schema.yaml", ["sample", "landrace"]
)
GRAIN_SCANS = read_optional_sheet(
    "grain_scans",
    "../config/schemas/grain_scans.schema.yaml",
    ["scan", "ply", "species", "variety", "subspecies"],
)
GIVEN_SHEETS = {
    config[key]: sheet
    for key, sheet in (("samples", SAMPLES), ("grain_scans", GRAIN_SCANS))
    if config.get(key)
}
try:  # sheets that are given but hold only a header would run nothing and report success
    if GIVEN_SHEETS:
        check_something_selected(GIVEN_SHEETS)
except InputError as error:
    raise WorkflowError(str(error)) from None
DEMO_OUTDIR = config["demo"]["outdir"]
# scans whose row names a landrace: their grain traits are averaged per landrace for the GWAS
GRAIN_LANDRACE_SCANS = [
    scan
    for scan, landrace in GRAIN_SCANS.get("landrace", pd.Series(dtype=object)).items()
    if isinstance(landrace, str) and landrace.strip()
]


def is_demo_path(path: str) -> bool:
    """True for an input that the simulate rules generate (it need not exist yet)."""
    return config["demo"]["enabled"] and Path(path).is_relative_to(DEMO_OUTDIR)


def cell(row, column: str) -> str | None:
    """A sheet cell as a path, or None when the cell is empty or the column absent."""
    value = row.get(column)
    return value if isinstance(value, str) and value.strip() else None


def sample_kind(row) -> str:
    """What a sample's row asks for: `capture` (photos and a depth frame: every stage, traits in
    mm), `sfm` (photos alone: ingest, SfM, dense; the model stays in SfM units, so no traits) or
    `model` (an existing cloud in mm: traits alone)."""
    images, depth, model = cell(row, "images"), cell(row, "depth"), cell(row, "model")
    if model and (images or depth):
        raise WorkflowError(
            f"sample {row['sample']}: both a model and images/depth are given in {config['samples']}; "
            "leave images and depth empty to measure the model, or the model empty to reconstruct"
        )
    if not model and not images:
        raise WorkflowError(
            f"sample {row['sample']}: neither images nor model is given in {config['samples']}; "
            "fill the images column (photos or a video) or the model column (a PLY in mm)"
        )
    if model:
        return "model"
    return "capture" if depth else "sfm"


def check_inputs_exist() -> None:
    """Fail at load time, naming the sample and column, for a user input that is missing
    (relative paths resolve against the working directory)."""
    for row in SAMPLES.to_dict("records"):
        sample = row["sample"]
        for column in ("images", "depth", "model", "calibration", "landmarks"):
            path = cell(row, column)
            if path and not is_demo_path(path) and not os.path.exists(path):
                raise WorkflowError(
                    f"sample {sample}: {column} path '{path}' does not exist (relative paths "
                    f"resolve against the working directory {os.getcwd()}); "
                    f"fix the '{column}' column of {config['samples']}"
                )

    for row in GRAIN_SCANS.to_dict("records"):
        for column in ("ply", "labels", "manual"):
            path = row.get(column)
            if isinstance(path, str) and not is_demo_path(path) and not os.path.exists(path):
                raise WorkflowError(
                    f"grain scan {row['scan']}: {column} path '{path}' does not exist; "
                    f"fix the '{column}' column of {config['grain_scans']}"
                )


check_inputs_exist()
SAMPLE_KINDS = {row["sample"]: sample_kind(row) for row in SAMPLES.to_dict("records")}
# Samples by the stages they go through: photos are reconstructed, depth frames give the scale,
# and traits are measured on models in mm (scaled captures and given models).
RECONSTRUCTED = [s for s, kind in SAMPLE_KINDS.items() if kind in ("capture", "sfm")]
SCALED = [s for s, kind in SAMPLE_KINDS.items() if kind == "capture"]
MEASURED = [s for s, kind in SAMPLE_KINDS.items() if kind in ("capture", "model")]
STAGES_BY_KIND = {
    "capture": ("ingest", "sfm", "dense", "scale", "tiller"),
    "sfm": ("ingest", "sfm", "dense", "scale"),
    "model": ("tiller",),
}


wildcard_constraints:
    sample="|".join(map(re.escape, SAMPLES.index)) if len(SAMPLES) else "[^/]+",


# Each stage's .smk appends the files its stage contributes to `all`.
FINAL_TARGETS: list[str] = []


def get_final_targets(wildcards) -> list[str]:
    return FINAL_TARGETS


def get_sample(wildcards) -> pd.Series:
    return SAMPLES.loc[wildcards.sample]


def get_images(wildcards) -> str:
    return get_sample(wildcards)["images"]


def get_depth(wildcards) -> list[str]:
    """The sample's depth folder, or nothing for an SfM-only sample."""
    return list(filter(None, [cell(get_sample(wildcards), "depth")]))


def get_calibration(wildcards) -> list[str]:
    """The sample's phone calibration.json, or nothing (intrinsics from EXIF and the SfM)."""
    return list(filter(None, [cell(get_sample(wildcards), "calibration")]))


def get_model(wildcards) -> str:
    """The model the tiller traits are measured on: the sheet's model (in mm) or the scaled one."""
    return cell(get_sample(wildcards), "model") or f"results/models/{wildcards.sample}.ply"


def dense_uses_gpu() -> bool:
    """Whether dense reconstruction runs COLMAP PatchMatch, so needs a GPU (decided where Snakemake loads;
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


def get_gwas_phenotype_sources(wildcards) -> dict[str, str]:
    """The measured tables (tiller traits, grain traits per landrace: those the batch has) and/or
    the external phenotype table, as config switches them."""
    sources = {"fam": f"{config['gwas']['genotypes']}.fam"}
    if config["gwas"]["phenotypes"]["measured"] and MEASURED:
        sources["measured"] = "results/tables/tiller_traits.tsv"
    if config["gwas"]["phenotypes"]["measured"] and GRAIN_LANDRACE_SCANS:
        sources["grains"] = "results/tables/grain_landrace_traits.tsv"
    if config["gwas"]["phenotypes"]["external"]:
        sources["external"] = config["gwas"]["phenotypes"]["external"]
    return sources


def check_gwas_phenotype_sources() -> None:
    """A GWAS needs phenotypes: measured ones need samples measured in mm or grain scans with a
    landrace, else an external table."""
    gwas = config["gwas"]
    if not gwas["genotypes"]:
        return
    phenotypes = gwas["phenotypes"]
    if phenotypes["measured"] and not MEASURED and not GRAIN_LANDRACE_SCANS:
        raise WorkflowError(
            "gwas.phenotypes.measured is true but no sample is measured in mm (no sample sheet, "
            "or only samples without a depth frame) and no grain scan names a landrace; set "
            "gwas.phenotypes.measured: false to run "
            "the GWAS on gwas.phenotypes.external alone, or gwas.genotypes: null for no GWAS"
        )
    if not phenotypes["measured"] and not phenotypes["external"]:
        raise WorkflowError(
            "the GWAS has no phenotypes: gwas.phenotypes.measured is false and "
            "gwas.phenotypes.external is null; name a phenotype table, or set gwas.genotypes: null"
        )


check_gwas_phenotype_sources()


def get_known_genes(wildcards) -> list[str]:
    return [config["gwas"]["known_genes"]] if config["gwas"]["known_genes"] else []


def get_grain_scan(wildcards) -> pd.Series:
    return GRAIN_SCANS.loc[wildcards.scan]


def get_fixture_depth_mm(wildcards) -> float | None:
    """The scan's fixture depth in mm, or None where the sheet leaves it empty (a column that
    also holds numbers reads such a cell back as NaN)."""
    depth = get_grain_scan(wildcards)["fixture_depth_mm"]
    return None if pd.isna(depth) else float(depth)


# The references the validate_* rules of rules/evaluate.smk compare with.
from cereal3d.evaluation.tiller import truth_files


def truth_of(samples: list[str], name: str) -> dict[str, str]:
    """sample -> its truth file `name`, for the samples that have one (none unless against_truth)."""
    if not config["validation"]["against_truth"]:
        return {}
    demo_outdir = DEMO_OUTDIR if config["demo"]["enabled"] else None
    return truth_files(samples, config["validation"]["truth_root"], demo_outdir, name)


def grain_reference(row: pd.Series) -> dict[str, str]:
    """The file a scan's traits are validated against: the demo truth beside a simulated scan
    (when validation.against_truth), else the sheet's manual file; {} when there is neither."""
    if config["validation"]["against_truth"] and is_demo_path(row["ply"]):
        return {"truth": str(Path(row["ply"]).parent / "truth" / f"{row['scan']}.tsv")}
    return {"manual": row["manual"]} if row.get("manual") else {}


# The GWAS traits that passed the phenotype screen (a checkpoint of rules/gwas.smk).
from cereal3d.gwas.screen import analysed_traits


def get_gwas_analysed_traits(wildcards) -> list[str]:
    """The traits that passed the phenotype rule's screen (known once that rule has run)."""
    return analysed_traits(checkpoints.gwas_phenotypes.get().output.screen)


def get_gwas_phenotype_file(wildcards) -> str:
    """A trait's GEMMA -p file, written by the phenotype rule for the traits that passed its screen."""
    if wildcards.trait not in get_gwas_analysed_traits(wildcards):
        raise WorkflowError(
            f"trait {wildcards.trait} did not pass the screen before GEMMA; its "
            "reason is in results/gwas/traits.tsv"
        )
    return f"results/gwas/gemma_phenotypes/{wildcards.trait}.txt"


def get_gwas_trait_outputs(name: str):
    """An input function: results/gwas/{trait}/<name> for every analysed trait."""
    return lambda wildcards: expand(
        "results/gwas/{trait}/{name}", trait=get_gwas_analysed_traits(wildcards), name=name
    )


# The per-sample QC table (rules/report.smk): qc.tsv after every run, qc.html for the report.
from cereal3d.io import write_tsv
from cereal3d.qc import qc_table, stage_files

QC_SAMPLES = list(zip(SAMPLES["sample"], SAMPLES["landrace"]))
QC_STAGES = {sample: STAGES_BY_KIND[kind] for sample, kind in SAMPLE_KINDS.items()}


def get_qc_stage_files(wildcards) -> list[str]:
    """Every per-sample stage summary the QC table reads."""
    return [
        str(path)
        for sample, stages in QC_STAGES.items()
        for path in stage_files(sample, "results", stages)
    ]


def write_qc_table() -> None:
    """Write results/tables/qc.tsv from what each stage wrote, and print each sample that stopped."""
    table = qc_table(QC_SAMPLES, "results", "logs", QC_STAGES)
    write_tsv("results/tables/qc.tsv", table)
    for row in table[table["status"] == "failed"].itertuples():
        print(f"cereal3d QC: sample {row.sample} failed in {row.failed_stage}; see {row.log}")
    for row in table[table["status"] == "not run"].itertuples():
        print(
            f"cereal3d QC: sample {row.sample} not run past {row.last_stage or 'its inputs'} "
            f"({row.not_run_stage} not targeted or not reached)"
        )
