# Loads and validates the config and sample sheets; the only place that knows where inputs live.
import os
import re
from pathlib import Path

import pandas as pd
from snakemake.exceptions import WorkflowError
from snakemake.utils import min_version, validate

min_version("9.0")


validate(config, schema="../config/schemas/config.schema.yaml")


def read_sheet(path: str, schema: str, index: str) -> pd.DataFrame:
    """Read a TSV sheet, validate each row against its schema and index it by `index`."""
    if not os.path.exists(path):
        raise WorkflowError(
            f"sample sheet {path} does not exist; set its path in config/config.yaml"
        )
    sheet = pd.read_csv(path, sep="\t", dtype=str, comment="#")
    sheet = sheet.astype(object).where(sheet.notna(), None)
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


SAMPLES = read_sheet(config["samples"], "../config/schemas/samples.schema.yaml", "sample")
GRAIN_SCANS = read_sheet(config["grain_scans"], "../config/schemas/grain_scans.schema.yaml", "scan")
DEMO_OUTDIR = config["demo"]["outdir"]


def is_demo_path(path: str) -> bool:
    """True for an input that the simulate rules generate (it need not exist yet)."""
    return config["demo"]["enabled"] and Path(path).is_relative_to(DEMO_OUTDIR)


def check_inputs_exist() -> None:
    """Fail at load time, naming the sample and column, for a user input that is missing."""
    for row in SAMPLES.to_dict("records"):
        sample = row["sample"]
        for column in ("images", "depth", "landmarks"):
            path = row.get(column)
            if isinstance(path, str) and not is_demo_path(path) and not os.path.exists(path):
                raise WorkflowError(
                    f"sample {sample}: {column} path '{path}' does not exist; "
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


def get_depth(wildcards) -> str:
    return get_sample(wildcards)["depth"]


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
    """The measured tiller table and/or the external phenotype table, as config switches them."""
    sources = {"fam": f"{config['gwas']['genotypes']}.fam"}
    if config["gwas"]["phenotypes"]["measured"]:
        sources["measured"] = "results/tables/tiller_traits.tsv"
    if config["gwas"]["phenotypes"]["external"]:
        sources["external"] = config["gwas"]["phenotypes"]["external"]
    return sources


def get_known_genes(wildcards) -> list[str]:
    return [config["gwas"]["known_genes"]] if config["gwas"]["known_genes"] else []


def get_grain_scan(wildcards) -> pd.Series:
    return GRAIN_SCANS.loc[wildcards.scan]


def grain_reference(row: pd.Series) -> dict[str, str]:
    """The file a scan's traits are validated against: the demo truth beside a simulated scan
    (when validation.against_truth), else the sheet's manual file; {} when there is neither."""
    if config["validation"]["against_truth"] and is_demo_path(row["ply"]):
        return {"truth": str(Path(row["ply"]).parent / "truth" / f"{row['scan']}.tsv")}
    return {"manual": row["manual"]} if row.get("manual") else {}


GRAIN_REFERENCES = {scan: grain_reference(row) for scan, row in GRAIN_SCANS.iterrows()}
