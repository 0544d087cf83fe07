# A lab's own batch: copy this file next to your data, edit it, and run from that folder:
#   snakemake -s /path/to/cereal3d/Snakefile --cores 8 --configfile my_batch.yaml -n   (dry run first)
# Every key not set here keeps its default (config/config.yaml, documented in config/README.md).
# Relative paths, here and in the sheets, resolve against the working directory: the folder you
# run snakemake from, or --directory DIR.

samples: samples.tsv            # tiller sheet: sample, landrace, images, depth, model, calibration, ... (null: none)
grain_scans: null               # grain-scan sheet: scan, ply, species, variety, subspecies (null: none)

demo:
  enabled: false                # never generate the built-in demo batch in a lab's run

ingest:
  min_images: 20                # fewer usable photos than this fails a sample
sfm:
  phone_intrinsics: fixed       # a sample's phone calibration.json: fixed (held) | prior (refined)
dense:
  backend: auto                 # auto (GPU COLMAP if CUDA works, else cpu) | colmap | cpu
tiller:
  mode: auto                    # auto: picks where the landmarks column has them | landmarks: picks required
  on_error: flag                # flag: a sample without a tiller gets empty, flagged traits | fail
validation:
  against_truth: false          # a lab has no simulated truth; the sheet's manual lengths still count

gwas:                           # gwas.genotypes: null runs no GWAS
  genotypes: genotypes/panel    # PLINK prefix: panel.bed, panel.bim, panel.fam (IIDs = landraces)
  annotation: genotypes/genes.gff3   # GFF3 gene annotation, for candidate genes near lead SNPs
  known_genes: null             # optional TSV of known genes (gene_id, symbol)
  traits: [flag_leaf_length_cm, panicle_length_cm, stem_length_cm, flag_leaf_angle_deg]  # to test
  maf: 0.05                     # keep SNPs with minor allele frequency >= this
  phenotypes:
    measured: true              # the traits measured in this batch (results/tables/tiller_traits.tsv)
    external: field_traits.tsv  # a phenotype table: landrace + one column per trait (null: none)
    precedence: measured        # a landrace in both tables: measured | external wins
  lmm:
    n_pcs: 3                    # kinship principal components as covariates (0: kinship alone)
