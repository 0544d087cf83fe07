"""Run GEMMA 0.98.5 and refuse its silent failures.

GEMMA's sharp edges, each handled here rather than trusted:
- it writes into `./output/` under its working directory, and does not create `-outdir`: every run
  gets its own working directory and an `-outdir` created beforehand, emptied of stale outputs;
- it prints `error writing file` yet exits 0: outputs are checked to exist and to be complete
  (the log's closing lines, as many association rows as the log says SNPs were analysed, an n x n
  kinship);
- in a `-p` file only `NA` means missing (`-9` is a value, text silently becomes 0): phenotypes
  reach GEMMA only through `write_phenotype`, which takes floats and writes `NA` itself;
- its default filters are `-miss 0.05 -maf 0.01`: the configured ones are always passed;
- at the REML upper bound (pve ~ 1, lambda = 1e5) se(pve) means nothing: `LmmFit.reml_boundary`
  (also set when GEMMA reports pve as nan, as it does for a kinship exactly equal to I).

OpenBLAS threads change the last digits of GEMMA's per-SNP REML estimates, so every run uses one
BLAS thread: results never depend on how many cores a job got.
"""

from __future__ import annotations

import os
import re
import shutil
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cereal3d.process import run_tied

#: GEMMA's upper bound on the REML variance ratio lambda (its default -lmax).
LAMBDA_UPPER_BOUND = 1e5
LMM_TESTS = {"wald": 1, "lrt": 2, "score": 3}


class GemmaError(RuntimeError):
    """GEMMA failed, or claimed success without writing complete outputs."""


@dataclass(frozen=True)
class GemmaRun:
    command: tuple[str, ...]
    outdir: Path
    prefix: str
    stdout: str
    log: dict[str, str]  # the `## key = value` lines of <prefix>.log.txt

    def output(self, suffix: str) -> Path:
        return self.outdir / f"{self.prefix}.{suffix}"


@dataclass(frozen=True)
class LmmFit:
    """The null-model fit and the association file of one `gemma -lmm` run."""

    assoc: Path
    log: Path
    test: str
    n_individuals: int
    n_snps: int
    pve: float
    se_pve: float
    reml_boundary: bool


def run_gemma(
    args: Sequence[str], workdir: str | os.PathLike, prefix: str, executable: str = "gemma"
) -> GemmaRun:
    """Run GEMMA with `args` in `workdir`, writing `workdir/output/<prefix>.*`; check it finished."""
    workdir = Path(workdir).resolve()
    outdir = workdir / "output"
    outdir.mkdir(parents=True, exist_ok=True)
    for stale in outdir.glob(f"{prefix}.*"):
        stale.unlink()
    command = (executable, *args, "-outdir", str(outdir), "-o", prefix)
    if shutil.which(executable) is None:
        raise GemmaError(f"'{executable}' is not on PATH; install GEMMA 0.98.5 (apt-get install gemma)")
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
    done = run_tied(command, cwd=workdir, env=env, capture_output=True, text=True)
    stdout = done.stdout + done.stderr
    said_error = [line.strip() for line in stdout.splitlines() if "error" in line.lower()]
    if done.returncode != 0 or said_error:
        raise GemmaError(
            f"{' '.join(command)} (in {workdir}) exited {done.returncode}"
            + (f" and printed: {'; '.join(said_error[:5])}" if said_error else "")
            + f"; last output: {stdout.strip()[-500:]}"
        )
    log_path = outdir / f"{prefix}.log.txt"
    log = read_log(log_path) if log_path.exists() else {}
    if "total computation time" not in log:
        raise GemmaError(
            f"{' '.join(command)} exited 0 but {log_path} is missing or incomplete; GEMMA could not "
            f"write to {outdir} (check free space and permissions there)"
        )
    return GemmaRun(command, outdir, prefix, stdout, log)


def read_log(path: Path) -> dict[str, str]:
    """The `## key = value` lines of a GEMMA log, keyed by the text before `=`."""
    entries = {}
    for line in path.read_text().splitlines():
        match = re.match(r"##\s*(.+?)\s*=\s*(.*?)\s*$", line)
        if match:
            entries[match.group(1)] = match.group(2)
    return entries


def write_phenotype(path: str | os.PathLike, values: Sequence[float]) -> None:
    """A GEMMA `-p` file: one value per .fam row, `NA` for missing; refuses anything not a float."""
    array = np.asarray(values)
    if not np.issubdtype(array.dtype, np.floating) or array.ndim != 1:
        raise GemmaError(f"phenotype for {path} must be a 1-D float array, got {array.dtype} {array.shape}")
    if np.isinf(array).any():
        raise GemmaError(f"phenotype for {path} holds infinite values")
    Path(path).write_text("".join("NA\n" if np.isnan(v) else f"{v!r}\n" for v in array.tolist()))


def filter_args(maf: float, max_missing: float) -> list[str]:
    """GEMMA's SNP filters, always given (its defaults are -miss 0.05 -maf 0.01)."""
    return ["-maf", repr(float(maf)), "-miss", repr(float(max_missing))]


def kinship(
    bfile: str | os.PathLike, n_individuals: int, workdir: str | os.PathLike, maf: float,
    max_missing: float, prefix: str = "kinship", executable: str = "gemma",
) -> GemmaRun:
    """Centred relatedness matrix (`gemma -gk 1`) over every individual of the .fam.

    GEMMA drops individuals whose phenotype is missing from -gk; a phenotype of ones for all keeps
    every genotyped landrace in the matrix, so one kinship serves every trait.
    """
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    ones = workdir / "all_individuals.txt"
    write_phenotype(ones, np.ones(n_individuals))
    run = run_gemma(["-bfile", str(Path(bfile).resolve()), "-p", str(ones.resolve()), "-gk", "1",
                     *filter_args(maf, max_missing)], workdir, prefix, executable)
    matrix = run.output("cXX.txt")
    rows = matrix.read_text().splitlines() if matrix.exists() else []
    if len(rows) != n_individuals or any(len(r.split()) != n_individuals for r in rows):
        raise GemmaError(
            f"{matrix} is not a complete {n_individuals} x {n_individuals} kinship matrix; GEMMA "
            f"could not write to {run.outdir} (check free space and permissions there)"
        )
    return run


def write_covariates(path: str | os.PathLike, covariates: np.ndarray) -> None:
    """A GEMMA `-c` file: one row per .fam row, the intercept column included by the caller."""
    np.savetxt(path, covariates, fmt="%.10g", delimiter="\t")


def lmm(
    bfile: str | os.PathLike, kinship_matrix: str | os.PathLike, phenotype: str | os.PathLike,
    workdir: str | os.PathLike, test: str, maf: float, max_missing: float,
    covariates: str | os.PathLike | None = None, snps: str | os.PathLike | None = None,
    prefix: str = "lmm", executable: str = "gemma",
) -> LmmFit:
    """One trait's linear mixed model (`gemma -lmm`) from a `-p` file (`write_phenotype`), a `-c`
    file (`write_covariates`) if any, and, with `snps`, only the SNPs that file lists (`-snps`)."""
    if test not in LMM_TESTS:
        raise GemmaError(f"unknown LMM test '{test}'; use one of {', '.join(LMM_TESTS)}")
    args = ["-bfile", str(Path(bfile).resolve()), "-p", str(Path(phenotype).resolve()),
            "-k", str(Path(kinship_matrix).resolve()), "-lmm", str(LMM_TESTS[test]),
            *filter_args(maf, max_missing)]
    if covariates is not None:
        args += ["-c", str(Path(covariates).resolve())]
    if snps is not None:
        args += ["-snps", str(Path(snps).resolve())]
    run = run_gemma(args, workdir, prefix, executable)
    return read_lmm(run.output("assoc.txt"), run.output("log.txt"), test)


def read_lmm(assoc: Path, log: Path, test: str) -> LmmFit:
    """The fit of a finished `gemma -lmm` run, checked: a complete log, and as many association
    rows as the log says SNPs were analysed."""
    entries = read_log(log) if log.exists() else {}
    if "total computation time" not in entries:
        raise GemmaError(f"{log} is missing or incomplete; the GEMMA run did not finish")
    n_snps = int(entries.get("number of analyzed SNPs/var", "-1"))
    lines = assoc.read_text().splitlines() if assoc.exists() else []
    header = lines[0].split("\t") if lines else []
    if len(lines) - 1 != n_snps or f"p_{test}" not in header:
        raise GemmaError(
            f"{assoc} holds {max(len(lines) - 1, 0)} association rows but the GEMMA log says "
            f"{n_snps} SNPs were analysed; GEMMA could not write to {assoc.parent} (check free "
            "space and permissions there)"
        )
    pve = float(entries["pve estimate in the null model"])
    se_pve = float(entries["se(pve) in the null model"])
    return LmmFit(assoc=assoc, log=log, test=test,
                  n_individuals=int(entries["number of analyzed individuals"]), n_snps=n_snps,
                  pve=pve, se_pve=se_pve, reml_boundary=_at_reml_boundary(pve, assoc, header))


#: log entries that describe the null model; every SNP chunk of a trait must report the same
NULL_MODEL_ENTRIES = ("number of analyzed individuals", "number of covariates",
                      "REMLE log-likelihood in the null model", "pve estimate in the null model",
                      "se(pve) in the null model")


def concatenate_chunks(chunks: Sequence[LmmFit], assoc: Path, log: Path) -> LmmFit:
    """One trait's fit from its SNP chunks: their association rows in chunk order into `assoc`,
    their logs one after another into `log`.

    Each chunk fits the same null model (same phenotype, covariates and kinship; checked on the
    logs) and GEMMA tests each SNP on its own, so the rows are those of one run over all SNPs.
    """
    if not chunks:
        raise GemmaError(f"no GEMMA chunk to concatenate into {assoc}")
    logs = [read_log(chunk.log) for chunk in chunks]
    for chunk, entries in zip(chunks[1:], logs[1:]):
        differ = [k for k in NULL_MODEL_ENTRIES if entries.get(k) != logs[0].get(k)]
        if differ:
            raise GemmaError(f"{chunk.log} reports another null model than {chunks[0].log} "
                             f"({', '.join(differ)}); rerun the trait's GEMMA chunks")
    with open(assoc, "w") as out:
        for i, chunk in enumerate(chunks):
            with open(chunk.assoc) as part:
                header = part.readline()
                if i == 0:
                    out.write(header)
                shutil.copyfileobj(part, out)
    log.write_text("".join(chunk.log.read_text() for chunk in chunks))
    first = chunks[0]
    return LmmFit(assoc=assoc, log=log, test=first.test, n_individuals=first.n_individuals,
                  n_snps=sum(chunk.n_snps for chunk in chunks), pve=first.pve, se_pve=first.se_pve,
                  reml_boundary=_at_reml_boundary(first.pve, assoc, header.rstrip("\n").split("\t")))


def _at_reml_boundary(pve: float, assoc: Path, header: list[str]) -> bool:
    """pve at 1 (or not a number), or the per-SNP REML lambdas at GEMMA's upper bound."""
    if not np.isfinite(pve) or pve > 1 - 1e-4:
        return True
    if "l_remle" not in header:  # the LRT and score tests report no REML lambda
        return False
    l_remle = np.loadtxt(assoc, skiprows=1, usecols=header.index("l_remle"), ndmin=1)
    return bool(np.median(l_remle) >= 0.99 * LAMBDA_UPPER_BOUND)
