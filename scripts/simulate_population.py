"""Rule simulate_population: the synthetic landrace panel (PLINK genotypes, traits, genes, truth)."""

from cereal3d.gwas.plink import write_plink
from cereal3d.io import script_logger, write_tsv
from cereal3d.simulate.genome import write_gff3
from cereal3d.simulate.population import GWAS_TRAITS, PopulationConfig, simulate_population

log = script_logger(snakemake.log[0], "simulate_population")  # noqa: F821 (snakemake injects it)
out = snakemake.output  # noqa: F821
cfg = PopulationConfig.from_config(snakemake.params.cfg)  # noqa: F821

population = simulate_population(cfg, snakemake.params.seed)  # noqa: F821
write_plink(out.bed.removesuffix(".bed"), population.genotypes)
write_tsv(out.phenotypes, population.measured_traits)
write_gff3(out.gff3, population.genes)
write_tsv(out.known_genes, population.known_genes)
grain_traits = [t.name for t in cfg.grain_traits]  # scanned (simulate_panel_grain_scan), not field-measured
write_tsv(out.truth_traits, population.true_traits[["landrace", *GWAS_TRAITS, *grain_traits]])
write_tsv(out.truth_qtl, population.qtl)

counts = population.subpopulation["subpopulation"].value_counts().to_dict()
log.info(
    "%d landraces (%s) x %d SNPs; %d planted QTLs; %d genes",
    population.genotypes.n_individuals,
    ", ".join(f"{name} {n}" for name, n in counts.items()),
    population.genotypes.n_snps,
    len(population.qtl),
    len(population.genes),
)
