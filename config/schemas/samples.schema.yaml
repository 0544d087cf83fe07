$schema: "https://json-schema.org/draft/2020-12/schema"
description: one row per tiller capture (config/samples.tsv)
type: object
additionalProperties: false
required: [sample, landrace, images, depth]
properties:
  sample:
    type: string
    pattern: "^[A-Za-z0-9][A-Za-z0-9_.-]*$"
    description: unique sample name; letters, digits, '_', '.', '-'
  landrace:
    type: string
    minLength: 1
    description: genotype ID as written in the PLINK .fam (IID)
  images:
    type: string
    minLength: 1
    description: folder of photos, or a video file (MP4/MOV)
  depth:
    type: string
    minLength: 1
    description: folder of depth frames (uint16 PNG, mm) with their paired colour frames
  manual_tiller_length_cm:
    type: [number, "null"]
    exclusiveMinimum: 0
    description: optional hand-measured tiller length, for validation
  landmarks:
    type: [string, "null"]
    description: optional CloudCompare picked-points file; switches the sample to landmark measurement
