$schema: "https://json-schema.org/draft/2020-12/schema"
description: one row per structured-light grain scan (config/grain_scans.tsv)
type: object
additionalProperties: false
required: [scan, ply, species, variety, layout]
properties:
  scan:
    type: string
    pattern: "^[A-Za-z0-9][A-Za-z0-9_.-]*$"
  ply:
    type: string
    pattern: "(?i)\\.(ply|pcd|xyz|asc|txt)$"
    description: the scan's merged point cloud in mm (PLY, PCD, or XYZ/ASC text with x y z first on each line)
  species:
    type: string
    minLength: 1
    description: rice, wheat, maize ...; 'reference' for the reference sphere
  variety: {type: string, minLength: 1}
  subspecies:
    type: [string, "null"]
    enum: [indica, japonica, null]
    description: rice only (empty for wheat, maize and the sphere)
  layout:
    type: string
    pattern: "^(grid|single|[1-9][0-9]*x[1-9][0-9]*)$"
    description: grid (grains.layout's rows x columns + the single grain), RxC (a grid of R rows and C columns + the single grain, e.g. 2x2 for a few grains of one landrace) or single (one object, the sphere)
  fixture_depth_mm:
    type: [number, "null"]
    minimum: 0
    description: optional depth of each grain's bottom below the top of its holder; empty = placed from the visible shape
  labels:
    type: [string, "null"]
    description: optional TSV of grain position -> filled (filled / unfilled)
  manual:
    type: [string, "null"]
    description: optional TSV of manual measurements per position (position, l_mm, w_mm, h_mm), for validate_grains
  landrace:
    type: [string, "null"]
    description: optional genotype ID (as in the .fam) of the grains' landrace; the grain traits of grains.landrace_means are averaged per landrace (results/tables/grain_landrace_traits.tsv) and enter the GWAS as grain_<trait>
