"""PLINK 1 binary genotypes (.bed/.bim/.fam): read, write and filter.

GEMMA reads these files directly; cereal3d reads them only for genotype QC and writes them for
the simulated population. The .bed layout is PLINK 1.9's: three magic bytes 0x6c 0x1b 0x01
(the last one = SNP-major), then for each SNP ceil(n/4) bytes, four individuals per byte, the
first individual in the two lowest bits. Two-bit codes: 00 = homozygous for the first .bim allele
(A1), 01 = missing, 10 = heterozygous, 11 = homozygous for the second allele (A2).

Dosages here count copies of A1 (0, 1, 2), with -1 for missing, stored as int8.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from cereal3d.errors import InputError
from cereal3d.io import atomic_path

MAGIC = bytes([0x6C, 0x1B, 0x01])
MISSING = -1
BIM_COLUMNS = ["chrom", "snp", "cm", "pos", "a1", "a2"]
FAM_COLUMNS = ["fid", "iid", "father", "mother", "sex", "phenotype"]

#: two-bit code -> A1 dosage, and A1 dosage (index 0, 1, 2, then -1 via index 3) -> code
_CODE_TO_DOSAGE = np.array([2, MISSING, 1, 0], dtype=np.int8)
_DOSAGE_TO_CODE = np.array([3, 2, 0, 1], dtype=np.uint8)  # 0->11, 1->10, 2->00, -1->01


@dataclass(frozen=True)
class Genotypes:
    """Genotypes of n individuals at m SNPs: dosages (m x n, SNP-major as in the .bed)."""

    dosages: np.ndarray
    bim: pd.DataFrame
    fam: pd.DataFrame

    @property
    def n_snps(self) -> int:
        return int(self.dosages.shape[0])

    @property
    def n_individuals(self) -> int:
        return int(self.dosages.shape[1])


def bfile_paths(prefix: str | os.PathLike) -> dict[str, Path]:
    return {ext: Path(f"{prefix}.{ext}") for ext in ("bed", "bim", "fam")}


def encode_bed(dosages: np.ndarray) -> bytes:
    """The bytes of a SNP-major .bed for `dosages` (m x n int8, -1 missing)."""
    m, n = dosages.shape
    n_padded = -(-n // 4) * 4
    codes = np.zeros((m, n_padded), dtype=np.uint8)
    codes[:, :n] = _DOSAGE_TO_CODE[np.asarray(dosages, dtype=np.int64) % 4]
    quads = codes.reshape(m, n_padded // 4, 4)
    packed = quads[..., 0] | (quads[..., 1] << 2) | (quads[..., 2] << 4) | (quads[..., 3] << 6)
    return MAGIC + packed.astype(np.uint8).tobytes()


def decode_bed(data: bytes, n_snps: int, n_individuals: int, source: str = ".bed") -> np.ndarray:
    """Dosages (m x n int8) from the bytes of a SNP-major .bed; checks magic bytes and size."""
    if data[:3] != MAGIC:
        raise InputError(
            source,
            f"starts with bytes {data[:3].hex(' ')}, not the PLINK 1 SNP-major magic 6c 1b 01",
            "write the genotypes with plink --make-bed (PLINK 1.9 format)",
        )
    bytes_per_snp = -(-n_individuals // 4)
    expected = 3 + n_snps * bytes_per_snp
    if len(data) != expected:
        raise InputError(
            source,
            f"holds {len(data)} bytes but {n_snps} SNPs x {n_individuals} individuals need {expected}",
            "the .bed, .bim and .fam must come from the same plink --make-bed run",
        )
    packed = np.frombuffer(data, dtype=np.uint8, offset=3).reshape(n_snps, bytes_per_snp)
    shifts = np.array([0, 2, 4, 6], dtype=np.uint8)
    codes = (packed[..., None] >> shifts) & 0b11
    return _CODE_TO_DOSAGE[codes.reshape(n_snps, -1)[:, :n_individuals]]


def read_bim(path: str | os.PathLike) -> pd.DataFrame:
    return pd.read_csv(path, sep=r"\s+", header=None, names=BIM_COLUMNS,
                       dtype={"chrom": str, "snp": str, "a1": str, "a2": str})


def read_fam(path: str | os.PathLike) -> pd.DataFrame:
    return pd.read_csv(path, sep=r"\s+", header=None, names=FAM_COLUMNS, dtype=str)


def read_plink(prefix: str | os.PathLike) -> Genotypes:
    """Read `prefix`.bed/.bim/.fam."""
    paths = bfile_paths(prefix)
    for path in paths.values():
        if not path.exists():
            raise InputError(str(path), "does not exist", "set gwas.genotypes to a PLINK prefix")
    bim, fam = read_bim(paths["bim"]), read_fam(paths["fam"])
    dosages = decode_bed(paths["bed"].read_bytes(), len(bim), len(fam), str(paths["bed"]))
    return Genotypes(dosages=dosages, bim=bim, fam=fam)


def write_plink(prefix: str | os.PathLike, genotypes: Genotypes) -> None:
    """Write `prefix`.bed/.bim/.fam atomically."""
    paths = bfile_paths(prefix)
    with atomic_path(paths["bed"]) as tmp:
        tmp.write_bytes(encode_bed(genotypes.dosages))
    with atomic_path(paths["bim"]) as tmp:
        genotypes.bim[BIM_COLUMNS].to_csv(tmp, sep="\t", header=False, index=False)
    with atomic_path(paths["fam"]) as tmp:
        genotypes.fam[FAM_COLUMNS].to_csv(tmp, sep=" ", header=False, index=False)


def has_position(chrom: pd.Series, pos: pd.Series) -> np.ndarray:
    """Which SNPs are placed on the genome: PLINK writes an unplaced SNP as chromosome 0 or a
    position of 0 or below (often -9)."""
    chrom_text = chrom.astype(str).str.strip()
    return ((chrom_text != "0") & (pd.to_numeric(pos, errors="coerce") > 0)).to_numpy()


def allele_frequencies(dosages: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(A1 frequency over called genotypes, missing fraction) per SNP."""
    called = dosages != MISSING
    n_called = called.sum(axis=1)
    a1 = np.where(called, dosages, 0).sum(axis=1, dtype=np.int64)
    freq = np.divide(a1, 2 * n_called, out=np.full(len(a1), np.nan), where=n_called > 0)
    return freq, 1.0 - n_called / dosages.shape[1]


def minor_allele_frequency(dosages: np.ndarray) -> np.ndarray:
    freq, _ = allele_frequencies(dosages)
    return np.minimum(freq, 1.0 - freq)
