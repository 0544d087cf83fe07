$schema: "https://json-schema.org/draft/2020-12/schema"
description: cereal3d workflow configuration (config/config.yaml). Every key is documented in config/README.md.
type: object
additionalProperties: false
required: [samples, grain_scans, demo, ingest, sfm, dense, scale, tiller, validation, gwas]
properties:
  samples:
    type: string
    description: path of the tiller-capture sample sheet (TSV)
  grain_scans:
    type: string
    description: path of the grain-scan sheet (TSV)

  # ---------------------------------------------------------------- demo (simulate)
  demo:
    type: object
    additionalProperties: false
    required: [enabled, outdir, seed, population, capture]
    properties:
      enabled:
        type: boolean
        description: generate the built-in demo batch with the simulate rules
      outdir:
        type: string
      seed:
        type: integer
        minimum: 0
      population:
        type: object
        additionalProperties: false
        required: [n_landraces, n_snps]
        properties:
          n_landraces: {type: integer, minimum: 10}
          n_snps: {type: integer, minimum: 100}
      capture:
        type: object
        additionalProperties: false
        required: [n_images]
        properties:
          n_images: {type: integer, minimum: 8}

  # ---------------------------------------------------------------- ingest
  ingest:
    type: object
    additionalProperties: false
    required: [min_images, min_side_px, sharpness_max_side_px, blur_relative_min,
               depth_min_valid_fraction, jpeg_quality, video]
    properties:
      min_images: {type: integer, minimum: 3}
      min_side_px: {type: integer, minimum: 16}
      sharpness_max_side_px: {type: integer, minimum: 64}
      blur_relative_min: {type: number, minimum: 0, maximum: 1}
      depth_min_valid_fraction: {type: number, minimum: 0, maximum: 1}
      jpeg_quality: {type: integer, minimum: 50, maximum: 100}
      video:
        type: object
        additionalProperties: false
        required: [target_frames, candidates_per_window, duplicate_max_difference]
        properties:
          target_frames: {type: integer, minimum: 3}
          candidates_per_window: {type: integer, minimum: 1}
          duplicate_max_difference: {type: number, minimum: 0, maximum: 1}

  # ---------------------------------------------------------------- sfm
  sfm:
    type: object
    additionalProperties: false
    required: [pairing, sequential_overlap, retrieval_neighbors, retrieval_words,
               retrieval_descriptors_per_image, depth_pairs, max_image_size_px, max_num_features,
               phone_camera_model, depth_camera_intrinsics, min_registered_fraction, seed]
    properties:
      pairing: {type: string, enum: [sequential_loop, exhaustive]}
      sequential_overlap: {type: integer, minimum: 1}
      retrieval_neighbors: {type: integer, minimum: 0}
      retrieval_words: {type: integer, minimum: 2}
      retrieval_descriptors_per_image: {type: integer, minimum: 10}
      depth_pairs: {type: integer, minimum: 0, description: 0 means every phone image}
      max_image_size_px: {type: integer, minimum: 200}
      max_num_features: {type: integer, minimum: 100}
      phone_camera_model:
        type: string
        enum: [SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV]
      depth_camera_intrinsics: {type: string, enum: [fixed, prior]}
      min_registered_fraction: {type: number, exclusiveMinimum: 0, maximum: 1}
      seed: {type: integer, minimum: 0}

  # ---------------------------------------------------------------- dense
  dense:
    type: object
    additionalProperties: false
    required: [backend]
    properties:
      backend: {type: string, enum: [auto, colmap, cpu]}

  # ---------------------------------------------------------------- scale
  scale:
    type: object
    additionalProperties: false
    required: [max_reprojection_error_px]
    properties:
      max_reprojection_error_px: {type: number, exclusiveMinimum: 0}

  # ---------------------------------------------------------------- tiller
  tiller:
    type: object
    additionalProperties: false
    required: [mode]
    properties:
      mode: {type: string, enum: [auto, landmarks]}

  # ---------------------------------------------------------------- validation
  validation:
    type: object
    additionalProperties: false
    required: [truth_root]
    properties:
      truth_root: {type: string}

  # ---------------------------------------------------------------- gwas
  gwas:
    type: object
    additionalProperties: false
    required: [genotypes, maf]
    properties:
      genotypes: {type: string, description: PLINK prefix (.bed/.bim/.fam)}
      maf: {type: number, exclusiveMinimum: 0, maximum: 0.5}
      sequential_overlap: {type: integer, minimum: 1}
      retrieval_neighbors: {type: integer, minimum: 0}
      retrieval_words: {type: integer, minimum: 2}
      retrieval_descriptors_per_image: {type: integer, minimum: 10}
      depth_pairs: {type: integer, minimum: 0, description: 0 means every phone image}
      max_image_size_px: {type: integer, minimum: 200}
      max_num_features: {type: integer, minimum: 100}
      phone_camera_model:
        type: string
        enum: [SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV]
      depth_camera_intrinsics: {type: string, enum: [fixed, prior]}
      min_registered_fraction: {type: number, exclusiveMinimum: 0, maximum: 1}
      seed: {type: integer, minimum: 0}
