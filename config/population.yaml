# Overrides for the full synthetic population: all 231 landraces captured, for cluster runs.
#   snakemake --profile profiles/slurm --configfile config/config.yaml config/population.yaml
# Keys not given here keep their values from config/config.yaml.
samples: config/samples_population.tsv
