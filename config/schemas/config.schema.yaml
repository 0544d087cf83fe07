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
    required: [min_images]
    properties:
      min_images: {type: integer, minimum: 3}

  # ---------------------------------------------------------------- sfm
  sfm:
    type: object
    additionalProperties: false
    required: [pairing]
    properties:
      pairing: {type: string, enum: [sequential_loop, exhaustive]}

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
