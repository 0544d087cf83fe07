$schema: "https://json-schema.org/draft/2020-12/schema"
description: one row per structured-light grain scan (config/grain_scans.tsv)
type: object
additionalProperties: false
required: [scan, ply, species, variety, subspecies]
properties:
  scan:
    type: string
    pattern: "^[A-Za-z0-9][A-Za-z0-9_.-]*$"
  ply:
    type: string
    minLength: 1
    description: the scan's point cloud (PLY, mm)
  species: {type: string, minLength: 1}
  variety: {type: string, minLength: 1}
  subspecies: {type: string, enum: [indica, japonica]}
  labels:
    type: [string, "null"]
    description: optional table of grain position -> filled/unfilled and manual L/W/T
