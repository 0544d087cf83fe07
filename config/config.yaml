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
  min_images: 20                  # fewer usable phone images than this fails the sample
  min_side_px: 320                # images with a shorter side are rejected as too small
  sharpness_max_side_px: 1024     # sharpness (variance of Laplacian) is measured at this size
  blur_relative_min: 0.3          # reject images under this fraction of the capture's median sharpness
  depth_min_valid_fraction: 0.2   # depth frames with fewer valid (non-zero) pixels are rejected
  jpeg_quality: 95                # for video frames and HEIC/rotated photos written to staging
  video:
    target_frames: 300            # frames sampled evenly from a video
    candidates_per_window: 3      # the sharpest of this many frames is kept per sampling window
    duplicate_max_difference: 0.004  # frames differing less from the last kept one are duplicates

# ---------------------------------------------------------------- sfm
sfm:
  pairing: sequential_loop        # sequential_loop (scales with n) | exhaustive (n^2 pairs)
  sequential_overlap: 6           # each phone image is matched with the next N in name order
  retrieval_neighbors: 6          # ... and with its N most similar images outside that window
  retrieval_words: 64             # VLAD vocabulary size, clustered from the capture's own SIFT
  retrieval_descriptors_per_image: 300  # SIFT descriptors per image used to build the vocabulary
  depth_pairs: 0                  # phone images each depth colour frame is matched with (0 = all)
  max_image_size_px: 2000         # images are shrunk to this long side for SIFT
  max_num_features: 8192          # SIFT features per image
  phone_camera_model: SIMPLE_RADIAL
  depth_camera_intrinsics: fixed  # fixed | prior: how calibration.json intrinsics are used
  min_registered_fraction: 0.8    # fewer registered images than this fraction fails the sample
  seed: 0                         # RANSAC and mapper seed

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
