"""Bench: the GWAS workflow's wall time against the GEMMA work it wraps.

Simulates the panel at the paper's size (231 landraces x 165,004 SNPs), runs the gwas targets of
the workflow (phenotypes, QC, kinship, the seven traits' LMMs in N SNP chunks each, loci and plots,
summary) with `snakemake --cores N` in a throw-away copy, then times the same GEMMA commands bare (kinship and the
seven LMMs over all SNPs, one after another, on the workflow's own input files), checks that the
workflow's association tables are byte-identical to the bare ones, and prints

    ratio = workflow wall time / (sum of bare GEMMA run times / cores)      (aim <= 1.1)

from one run of each. The machine is shared, so the numbers are noisy; rerun to see the spread.

    .venv/bin/python bench/gwas_workflow.py [--snps 165004] [--cores 2] [--out results/bench/gwas]
"""

from __future__ import annotations

import argparse
import copy
import os
import resource
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from cereal3d.gwas import gemma
from cereal3d.gwas.plink import read_fam, write_plink
from cereal3d.io import write_tsv
from cereal3d.simulate.genome import write_gff3
from cereal3d.simulate.population import GWAS_TRAITS, PopulationConfig, simulate_population
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from fixtures.defaults import default_config  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
WORKFLOW_PARTS = ("Snakefile", "rules", "scripts", "config", "envs", "report")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--snps", type=int, default=165_004)
    parser.add_argument("--cores", type=int, default=2)
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "bench" / "gwas")
    args = parser.parse_args()
    config = default_config()
    out = args.out.resolve()
    shutil.rmtree(out, ignore_errors=True)
    population_dir = out / "population"

    start = time.perf_counter()
    cfg = copy.deepcopy(config["demo"]["population"])
    cfg["n_snps"] = args.snps
    population = simulate_population(PopulationConfig.from_config(cfg), config["demo"]["seed"])
    write_plink(population_dir / "genotypes", population.genotypes)
    write_tsv(population_dir / "phenotypes.tsv", population.measured_traits)
    write_gff3(population_dir / "genes.gff3", population.genes)
    write_tsv(population_dir / "known_genes.tsv", population.known_genes)
    print(f"population: 231 x {args.snps} SNPs simulated in {time.perf_counter() - start:.1f} s")

    work = out / "workflow"
    work.mkdir(parents=True)
    for part in WORKFLOW_PARTS:
        source = ROOT / part
        (shutil.copytree if source.is_dir() else shutil.copy2)(source, work / part)
    override = {
        "gwas": {
            "genotypes": str(population_dir / "genotypes"),
            "annotation": str(population_dir / "genes.gff3"),
            "known_genes": str(population_dir / "known_genes.tsv"),
            "traits": list(GWAS_TRAITS),
            "phenotypes": {"measured": False, "external": str(population_dir / "phenotypes.tsv")},
            "lmm": {"snp_chunks": args.cores},
        }
    }
    snakefile = work / "Snakefile"
    if 'include: "rules/gwas.smk"' not in snakefile.read_text():  # until the integrator adds it
        snakefile.write_text(snakefile.read_text() + '\ninclude: "rules/gwas.smk"\n')
    (work / "bench.yaml").write_text(yaml.safe_dump(override, sort_keys=False))
    targets = ["results/tables/gwas_summary.tsv"] + [
        f"results/gwas/{trait}/{name}" for trait in GWAS_TRAITS
        for name in ("assoc.tsv", "leads.tsv", "candidates.tsv", "manhattan.png", "qq.png")
    ]
    start = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-m", "snakemake", "--cores", str(args.cores), "--configfile",
         "config/config.yaml", "bench.yaml", "--quiet", "--", *targets],
        cwd=work, capture_output=True, text=True, env={**os.environ, "XDG_CACHE_HOME": str(work / ".cache")},
    )
    workflow_s = time.perf_counter() - start
    if done.returncode != 0:
        sys.exit(f"workflow failed:\n{done.stderr[-3000:]}")

    bare_s, bare_cpu_s, differ = bare_gemma_seconds(work, config["gwas"])
    ideal_s = sum(bare_s.values()) / args.cores
    jobs = pd.concat([pd.read_csv(f, sep="\t").assign(job=f.stem)
                      for f in sorted((work / "benchmarks/gwas").glob("*.tsv"))])
    summary = pd.read_csv(work / "results/tables/gwas_summary.tsv", sep="\t")
    print(summary.to_string(index=False))
    print("workflow jobs per rule (wall s and CPU s summed over its jobs):")
    print(per_rule(jobs))
    print("bare GEMMA runs (wall s / CPU s): "
          + ", ".join(f"{k} {v:.1f}/{bare_cpu_s[k]:.1f}" for k, v in bare_s.items()))
    print(f"workflow wall time: {workflow_s:.1f} s with --cores {args.cores}")
    print(f"sum of bare GEMMA runs / cores: {sum(bare_s.values()):.1f} / {args.cores} = {ideal_s:.1f} s")
    print(f"ratio: {workflow_s / ideal_s:.2f}x (aim <= 1.1x)")
    # CPU seconds do not depend on what else the machine runs: the workflow's own overhead
    print(f"CPU: workflow jobs {jobs['cpu_time'].sum():.1f} s vs bare GEMMA {sum(bare_cpu_s.values()):.1f} s")
    print("p-values: " + (f"DIFFER from bare GEMMA for {', '.join(differ)}" if differ
                          else "every trait's assoc.tsv byte-identical to its bare GEMMA run"))


def bare_gemma_seconds(work: Path, gwas: dict) -> tuple[dict[str, float], dict[str, float], list[str]]:
    """Time GEMMA alone (wall and CPU s): kinship and each trait's LMM over all SNPs in one run, on
    the workflow's own input files; also name the traits whose p-values differ from the workflow's."""
    results = work / "results/gwas"
    bfile = results / "genotypes/qc"
    bare = work / "bare"
    bare.mkdir()
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
    filters = gemma.filter_args(gwas["maf"], gwas["max_missing"])
    gemma.write_phenotype(bare / "ones.txt", np.ones(len(read_fam(f"{bfile}.fam"))))
    commands = {"kinship": ["-bfile", str(bfile), "-p", "ones.txt", "-gk", "1", *filters, "-o", "kinship"]}
    for trait in GWAS_TRAITS:
        commands[trait] = ["-bfile", str(bfile), "-p", str(results / "gemma_phenotypes" / f"{trait}.txt"),
                           "-k", str(results / "kinship/kinship.cXX.txt"),
                           "-c", str(results / "kinship/covariates.txt"),
                           "-lmm", str(gemma.LMM_TESTS[gwas["lmm"]["test"]]), *filters, "-o", trait]
    seconds, cpu_seconds = {}, {}
    for name, command in commands.items():
        start, cpu_start = time.perf_counter(), _children_cpu_s()
        subprocess.run([gwas["gemma"], *command], cwd=bare, env=env, check=True, capture_output=True)
        seconds[name] = time.perf_counter() - start
        cpu_seconds[name] = _children_cpu_s() - cpu_start
    differ = [trait for trait in GWAS_TRAITS if (bare / "output" / f"{trait}.assoc.txt").read_text()
              != (results / trait / "assoc.tsv").read_text()]
    return seconds, cpu_seconds, differ


def per_rule(jobs: pd.DataFrame) -> str:
    """Wall and CPU seconds summed per rule, with the number of jobs: where the time goes."""
    rule = jobs["job"].str.replace(r"^lmm_.*_\d+$", "lmm_chunk", regex=True).str.replace(
        r"^results_.*$", "trait_results", regex=True)
    grouped = jobs.assign(rule=rule).groupby("rule", sort=False).agg(
        jobs=("s", "size"), wall_s=("s", "sum"), cpu_s=("cpu_time", "sum"))
    return grouped.to_string(float_format=lambda v: f"{v:.1f}")


def _children_cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


if __name__ == "__main__":
    main()
