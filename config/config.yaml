# cereal3d configuration: every parameter of the workflow lives here.
# Each key is documented in config/README.md and validated by config/schemas/config.schema.yaml.
# The defaults run the built-in demo batch, which the simulate rules generate under resources/demo/.

samples: config/samples.tsv
grain_scans: config/grain_scans.tsv

# ---------------------------------------------------------------- demo (simulate)
demo:
  enabled: true
  outdir: resources/demo
  seed: 20261214
  population:
    n_landraces: 231
    n_snps: 20000
  capture:
    n_images: 40

# ---------------------------------------------------------------- ingest
ingest:
  min_images: 20

# ---------------------------------------------------------------- sfm
sfm:
  pairing: sequential_loop

# ---------------------------------------------------------------- dense
dense:
  backend: auto

# ---------------------------------------------------------------- scale
scale:
  max_reprojection_error_px: 2.0

# ---------------------------------------------------------------- tiller
tiller:
  mode: auto

# ---------------------------------------------------------------- validation
validation:
  # Ground truth of the simulated demo captures; read by validation rules alone.
  truth_root: resources/demo/captures

# ---------------------------------------------------------------- gwas
gwas:
  genotypes: resources/demo/population/genotypes
  maf: 0.05
