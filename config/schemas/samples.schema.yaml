$schema: "https://json-schema.org/draft/2020-12/schema"
description: >-
  one row per tiller sample (config/samples.tsv). A row gives photos (images) with a depth frame
  (every stage, traits in mm), photos alone (SfM only: the model stays in SfM units, no traits),
  or an existing model in mm (traits alone). Relative paths resolve against the working directory.
type: object
additionalProperties: false
required: [sample, landrace]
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
    type: [string, "null"]
    minLength: 1
    description: folder of photos, or a video file (MP4/MOV); empty when the model column is given
  depth:
    type: [string, "null"]
    minLength: 1
    description: >-
      optional folder of depth frames (uint16 PNG, mm) with their paired colour frames; empty:
      SfM only, the scale is skipped and the model stays in SfM units (no traits in mm)
  model:
    type: [string, "null"]
    minLength: 1
    description: >-
      optional existing point cloud (PLY) in mm: the sample skips ingest, SfM, dense and scale,
      and its tiller traits are measured on this cloud; leave images and depth empty
  calibration:
    type: [string, "null"]
    minLength: 1
    description: >-
      optional calibration.json with the phone's intrinsics for these photos: width, height, fx,
      fy, cx, cy (pixels, as the photos are stored, before EXIF rotation) and distortion (0, 4 or
      5 OpenCV coefficients k1, k2, p1, p2, k3); held fixed or used as a prior by
      sfm.phone_intrinsics
  manual_tiller_length_cm:
    type: [number, "null"]
    exclusiveMinimum: 0
    description: optional hand-measured tiller length, for validation
  landmarks:
    type: [string, "null"]
    description: optional CloudCompare picked-points file; switches the sample to landmark measurement
