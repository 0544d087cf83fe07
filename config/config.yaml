# cereal3d configuration: the keys a lab sets for its batch, with the values that run the built-in
# demo (its generator's settings: config/demo.yaml). Every other parameter of every stage keeps the
# default of its schema entry (config/schemas/config.schema.yaml) unless a config file sets it; all
# of them are listed with their description and default in config/README.md.
# A lab's batch: copy config/batch.example.yaml, then `snakemake --cores 2 --configfile my_batch.yaml`.

# Relative paths (here and in the sheets) resolve against the working directory.
samples: config/samples.tsv       # null: no tiller captures (e.g. a GWAS-only batch)
grain_scans: config/grain_scans.tsv   # null: no grain scans

demo:
  enabled: true                   # generate the demo batch (config/demo.yaml) under resources/demo/

# ---------------------------------------------------------------- ingest
ingest:
  min_images: 20                  # fewer usable phone images than this fails the sample
  depth_range_mm:                 # a depth frame whose median valid depth is outside is rejected
    min: 250                      # (Azure Kinect: WFOV from 0.25 m, NFOV unbinned up to 3.86 m)
    max: 3860

# ---------------------------------------------------------------- sfm
sfm:
  pairing: sequential_loop        # sequential_loop (scales with n) | exhaustive (n^2 pairs)
  phone_camera_model: SIMPLE_RADIAL
  depth_camera_intrinsics: fixed  # fixed | prior: how calibration.json intrinsics are used
  phone_intrinsics: fixed         # fixed | prior: how a sample's phone calibration.json is used
  min_registered_fraction: 0.8    # fewer registered images than this fraction fails the sample

# ---------------------------------------------------------------- dense
dense:
  backend: auto                   # auto (COLMAP PatchMatch if CUDA is usable, else cpu) | colmap | cpu

# ---------------------------------------------------------------- scale
scale:
  flags:
    max_ci_width_rel: 0.01        # flag ci_too_wide above this (CI width / scale)
    scene_extent_mm:              # flag model_size_implausible: the scaled model's size (5-95 % span
      min: 400                    # of its sparse points along the principal axis) outside this range
      max: 4000                   # (a tiller before its marker wall is about a metre across)

# ---------------------------------------------------------------- tiller
tiller:
  mode: auto                    # auto: picks where the sheet's landmarks column has them; landmarks: picks required
  on_error: flag                # fail: a sample with no (or two) tillers stops its job; flag: empty traits, flagged
  auto:                         # the automatic mode, in groups: isolation, skeleton, axis, leaves, panicle, nodes, slicing_check
    axis:
      clamp_grip_mm: 12.0       # stem held inside the clamp jaws (your rig; the demo rig: 12 mm), added at the base
    isolation:
      white_balance: none       # none | wall: colours scaled per channel so that the wall averages grey, for photos with a colour cast

# ---------------------------------------------------------------- grains
grains:
  layout:                       # the scanner stage (stage layout "grid"; "single" is one object at the origin)
    rows: 4                     # grid rows (row 1 at the top seen from above)
    columns: 6                  # grid columns (column 1 on the left)
    pitch_mm: 20.0              # distance between neighbouring positions
    single_row: 0               # the single grain's row: 0 = one pitch above row 1 ...
    single_column: 1            # ... over column 1 (breaks the grid's symmetry)
  sphere_radius_mm: 10.0        # the reference sphere's radius (scans whose species is 'reference'), for validate_grains

# ---------------------------------------------------------------- validation
validation:
  against_truth: true           # compare with the demo's simulated truth where it exists (rules/evaluate.smk)

# ---------------------------------------------------------------- gwas
gwas:
  genotypes: resources/demo/population/genotypes   # PLINK prefix (.bed/.bim/.fam); null: no GWAS
  annotation: resources/demo/population/genes.gff3
  known_genes: resources/demo/population/known_genes.tsv   # null: no known-genes table
  gemma: gemma                  # GEMMA 0.98.5 executable
  traits: [flag_leaf_length_cm, panicle_length_cm, first_internode_length_cm, stem_length_cm,
           flag_leaf_angle_deg, second_leaf_angle_deg, third_leaf_angle_deg, null_trait]
  maf: 0.05                     # keep SNPs with MAF >= this (the paper: MAF > 0.05; GEMMA's default 0.01)
  max_missing: 0.05             # keep SNPs with at most this fraction of missing calls
  phenotypes:
    measured: true              # use results/tables/tiller_traits.tsv (the captured landraces)
    external: resources/demo/population/phenotypes.tsv   # null: measured traits alone
    precedence: measured        # for a landrace in both tables: measured | external wins
    missing_values: ["NA", "NaN", "-9"]   # besides empty cells; numbers compared as numbers (-9.0 is -9)
    physical_ranges: {cm: [0, null], mm: [0, null], deg: [0, 180]}   # by unit suffix; null: no bound
    drop_flagged: true          # drop measured values that carry QC flags
    outliers: {method: sd, threshold: 3}  # none | sd (mean +- k SD) | mad (median +- k robust SD); GEMMA drops none
  lmm:
    test: wald                  # wald | lrt | score
    n_pcs: 3                    # top kinship eigenvectors as covariates (Q+K; 0 = kinship alone, GEMMA's default)
    min_individuals: 30         # a trait with fewer landraces with a value is skipped, not sent to GEMMA
    snp_chunks: 2               # each trait's SNPs in this many GEMMA runs side by side (same p-values); ~ your cores
  significance:
    bonferroni_alpha: 0.05
    suggestive_log10p: 5
  clump:
    threshold: bonferroni       # leads from SNPs at: bonferroni | suggestive
    window_kb: 200              # a locus is lead +- this; candidate genes overlap it

# ---------------------------------------------------------------- classify
classify:
  enabled: true                 # add grain_classify (and grain_predict if predict.enabled) to all
  tasks:                        # each over the grains whose label is known (non-empty)
    filled: {label: filled, kind: binary, positive: unfilled, where: {species: [rice]}}
    subspecies: {label: subspecies, kind: binary, positive: japonica, where: {species: [rice]}}
    variety: {label: variety, kind: multiclass, positive: null, where: {species: [rice]},
              when_few_scans: plain}   # grouped folds need each variety on 3 scans; with fewer (the demo: one), plain folds, flagged
  folds: 10                     # stratified folds, grouped by scan
  models: [cart, rf, svm, nb, mlp, xgboost]
  presets: [paper, tuned]
  predict:
    enabled: false              # label the grains of predict.scans with saved models
