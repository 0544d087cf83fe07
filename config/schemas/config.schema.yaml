$schema: "https://json-schema.org/draft/2020-12/schema"
description: cereal3d workflow configuration (config/config.yaml). Every key is documented in 
  config/README.md.
type: object
additionalProperties: false
properties:
  samples:
    type: [string, "null"]
    default: config/samples.tsv
    description: >-
      path of the tiller-capture sample sheet (TSV); null for a batch without captures (GWAS on
      an external phenotype table alone). Relative paths, here and in every path key and sheet
      cell, resolve against the working directory (where snakemake runs, or --directory DIR),
      not against the config file's folder
  grain_scans:
    type: [string, "null"]
    default: config/grain_scans.tsv
    description: path of the grain-scan sheet (TSV); null for a batch without grain scans

  # ---------------------------------------------------------------- demo (simulate)
  demo:
    type: object
    default: {}
    description: the built-in demo batch that the simulate rules generate (population, tiller 
      captures, grain scans); only read when demo.enabled
    additionalProperties: false
    properties:
      enabled:
        type: boolean
        default: true
        description: generate the built-in demo batch (population and captures) under `demo.outdir`
      outdir:
        type: string
        default: resources/demo
        description: where the simulate rules write
      seed:
        type: integer
        default: 20261214
        description: one seed for all of the demo; the same seed gives the same files
        minimum: 0
      population:
        type: object
        default: {}
        description: "231 inbred landraces (L001..L231, FID = IID) on the 12 IRGSP-1.0 chromosomes. Genotypes
          are a haplotype mosaic: each chromosome is cut into LD blocks; in each block every subpopulation
          has a few founder haplotypes (allele frequencies Balding–Nichols around an ancestral one), part
          of the SNPs follow shared haplotype patterns (high r² between neighbours), and each landrace
          copies one founder per block, from its cluster's founder frequencies, from its own subpopulation
          or, if admixed, from one of two. SNPs are then filtered at MAF > `maf_min` and thinned to exactly
          `n_snps`. Each trait is mean + SD × (planted QTLs, each with its fraction of variance, + a polygenic
          background + noise), clipped to [min, max]; the field-measured `phenotypes.tsv` adds measurement
          noise and a few missing values. `null_trait` has the background but no QTL. **The paper had
          165,004 SNPs**; the demo uses 20,000 so that `make run` stays fast (`bench/gwas_workflow.py`
          uses 165,004)."
        additionalProperties: false
        properties:
          n_landraces:
            type: integer
            default: 231
            description: landraces (L001 ..)
            minimum: 10
          n_snps:
            type: integer
            default: 20000
            description: SNPs after the MAF filter (exactly)
            minimum: 100
          subpopulation_fractions:
            type: object
            default:
              indica: 0.4
              aus: 0.12
              temperate_japonica: 0.26
              tropical_japonica: 0.22
            description: shares of the non-admixed landraces
            minProperties: 1
            additionalProperties: {type: number, exclusiveMinimum: 0}
          admixed_fraction:
            type: number
            default: 0.1
            description: share of landraces that mix two subpopulations (proportion U(0.25, 0.75))
            minimum: 0
            maximum: 1
          fst:
            type: number
            default: 0.25
            description: Balding–Nichols F_ST of subpopulation allele frequencies
            exclusiveMinimum: 0
            exclusiveMaximum: 1
          ld_block_kb:
            type: number
            default: 150
            description: mean LD block length (exponential)
            exclusiveMinimum: 0
          founders_per_block:
            type: integer
            default: 6
            description: founder haplotypes per subpopulation and block
            minimum: 2
          patterns_per_block:
            type: integer
            default: 3
            description: shared haplotype patterns per block
            minimum: 1
          ld_shared_fraction:
            type: number
            default: 0.6
            description: 'share of SNPs that follow a shared pattern (the rest: independent alleles per
              founder)'
            minimum: 0
            maximum: 1
          clusters_per_subpopulation:
            type: integer
            default: 4
            description: local groups within a subpopulation with their own founder frequencies 
              (relatedness within subpopulations)
            minimum: 1
          cluster_concentration:
            type: number
            default: 1.0
            description: "Dirichlet concentration of cluster founder frequencies around the subpopulation's
              (smaller: more distinct clusters)"
            exclusiveMinimum: 0
          heterozygous_block_rate:
            type: number
            default: 0.02
            description: share of (landrace, block) pairs carrying two founders (landraces are 
              inbred)
            minimum: 0
            maximum: 1
          genotype_error_rate:
            type: number
            default: 0.002
            description: genotype calls replaced by a random one
            minimum: 0
            maximum: 1
          missing_rate:
            type: number
            default: 0.005
            description: missing genotype calls
            minimum: 0
            exclusiveMaximum: 1
          maf_min:
            type: number
            default: 0.05
            description: SNPs kept have MAF > this (the paper's filter)
            minimum: 0
            exclusiveMaximum: 0.5
          qtl_min_maf:
            type: number
            default: 0.2
            description: QTL SNPs have at least this MAF
            minimum: 0
            maximum: 0.5
          qtl_max_structure_r2:
            type: number
            default: 0.1
            description: QTL SNPs have at most this share of their variance explained by ancestry 
              (segregating within subpopulations, so that the closed loop can find them)
            exclusiveMinimum: 0
            maximum: 1
          qtl_min_distance_mb:
            type: number
            default: 5
            description: minimum distance between any two QTLs
            minimum: 0
          polygenic_n_snps:
            type: integer
            default: 300
            description: SNPs carrying the polygenic background (random normal effects)
            minimum: 1
          polygenic_variance_fraction:
            type: number
            default: 0.3
            description: share of each trait's variance from the background
            minimum: 0
            exclusiveMaximum: 1
          phenotype_missing_fraction:
            type: number
            default: 0.02
            description: values left empty in the field-measured table
            minimum: 0
            exclusiveMaximum: 1
          intergenic_gap_kb:
            type: number
            default: 7
            description: mean gap between synthetic genes (~35,000 genes, like rice)
            exclusiveMinimum: 0
          gene_length_kb:
            type: array
            default:
              - 1
              - 6
            description: gene length range
            items: {type: number, exclusiveMinimum: 0}
            minItems: 2
            maxItems: 2
          n_known_genes_elsewhere:
            type: integer
            default: 10
            description: known genes away from any QTL in `known_genes.tsv` (besides one per QTL)
            minimum: 0
          traits:
            type: object
            default:
              flag_leaf_length_cm:
                mean: 29.0
                sd: 6.8
                min: 10
                max: 47
                measurement_sd: 0.5
                qtl_variance_fractions:
                  - 0.25
                  - 0.08
              panicle_length_cm:
                mean: 20.0
                sd: 3.2
                min: 11
                max: 30
                measurement_sd: 0.3
                qtl_variance_fractions:
                  - 0.3
              first_internode_length_cm:
                mean: 32.0
                sd: 4.5
                min: 18
                max: 46
                measurement_sd: 0.4
                qtl_variance_fractions:
                  - 0.22
                  - 0.06
              stem_length_cm:
                mean: 100.0
                sd: 16.0
                min: 55
                max: 150
                measurement_sd: 1.0
                qtl_variance_fractions:
                  - 0.35
                  - 0.1
              flag_leaf_angle_deg:
                mean: 30.0
                sd: 9.0
                min: 10
                max: 60
                measurement_sd: 2.0
                qtl_variance_fractions:
                  - 0.25
              second_leaf_angle_deg:
                mean: 40.0
                sd: 10.0
                min: 15
                max: 75
                measurement_sd: 2.0
                qtl_variance_fractions:
                  - 0.2
                  - 0.05
              third_leaf_angle_deg:
                mean: 48.0
                sd: 11.0
                min: 20
                max: 85
                measurement_sd: 2.0
                qtl_variance_fractions:
                  - 0.28
              null_trait:
                mean: 0.0
                sd: 1.0
                min: -5
                max: 5
                measurement_sd: 0.1
                qtl_variance_fractions: []
              grain_l_mm:
                mean: 6.4
                sd: 0.6
                min: 4.8
                max: 8.2
                measurement_sd: 0.3
                qtl_variance_fractions:
                  - 0.6
              grain_w_mm:
                mean: 2.5
                sd: 0.3
                min: 1.8
                max: 3.3
                measurement_sd: 0.12
                qtl_variance_fractions:
                  - 0.6
            description: 'one entry per simulated trait: `mean`, `sd`, `min`, `max` (cm or deg), `measurement_sd`
              (field-measurement noise), `qtl_variance_fractions` (one QTL per entry; they plus the polygenic
              fraction must sum to < 1). Defaults: flag leaf length 29 ± 6.8 cm in 10–47; panicle 20 ±
              3.2 cm in 11–30; first internode 32 ± 4.5 cm in 18–46; stem 100 ± 16 cm in 55–150 (plant
              height = stem + panicle ≈ 80–170 cm); leaf angles 30 ± 9°, 40 ± 10°, 48 ± 11°; `null_trait`
              0 ± 1 with no QTL. Grain traits, named `grain_` + a grain-table column (mm): a landrace''s
              mean filled-grain value, not field-measured but scanned (`demo.grains.panel`), each grain
              drawn around it with `measurement_sd` as the spread between grains; they draw from a random
              stream of their own, so adding them changes none of the other traits. Defaults: grain length
              6.4 ± 0.6 mm (grains ± 0.3), width 2.5 ± 0.3 mm (± 0.12), one QTL of 60 % each'
            additionalProperties:
              type: object
              additionalProperties: false
              required: [mean, sd, min, max, measurement_sd, qtl_variance_fractions]
              properties:
                mean: {type: number}
                sd: {type: number, exclusiveMinimum: 0}
                min: {type: number}
                max: {type: number}
                measurement_sd: {type: number, minimum: 0}
                qtl_variance_fractions:
                  type: array
                  items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
      capture:
        type: object
        default: {}
        description: "Each demo sample's tiller is built from its landrace's true trait values (`population/truth/traits.tsv`),
          hung panicle-down from a T-frame clamp in front of a wall of colourful 20×20 cm markers, and
          rendered on the CPU. The demo uses a modest image count so that `make run` stays within ~20
          minutes on 2 cores for 3 samples; **the paper took ~300 phone images** per tiller (set `n_images:
          300` and `phone.image_size: [3000, 4000]` for paper-like captures, at about 1 s per megapixel
          per image). Pairs `[a, b]` are ranges drawn once per capture."
        additionalProperties: false
        properties:
          n_images:
            type: integer
            default: 48
            minimum: 8
            description: phone photos per capture (`images/IMG_0001.jpg` ...)
          phone:
            type: object
            default: {}
            description: the simulated phone camera
            additionalProperties: false
            properties:
              image_size:
                type: array
                default:
                  - 900
                  - 1200
                items: {type: integer, minimum: 16}
                minItems: 2
                maxItems: 2
                description: "width, height in px; must be 4:3 (either orientation)"
              focal_length_35mm:
                type: number
                default: 26.0
                description: 35 mm-equivalent focal length; sets the intrinsics (diagonal rule) and 
                  EXIF `FocalLengthIn35mmFilm`
                exclusiveMinimum: 0
              focal_length_mm:
                type: number
                default: 4.7
                description: actual focal length, EXIF `FocalLength`
                exclusiveMinimum: 0
              make:
                type: string
                default: cereal3d
                description: EXIF `Make` / `Model`
                minLength: 1
              model:
                type: string
                default: SimPhone 26mm
                description: EXIF `Make` / `Model`
                minLength: 1
              jpeg_quality:
                type: integer
                default: 92
                description: JPEG quality of the phone photos
                minimum: 50
                maximum: 100
          path:
            type: object
            default: {}
            description: where the simulated phone stands for each photo
            additionalProperties: false
            properties:
              sweep_deg:
                type: number
                default: 160
                description: arc of the half circle in front of the wall that the phone walks
                minimum: 10
                maximum: 180
              full_fraction:
                type: number
                default: 0.4
                description: share of full-coverage views (whole tiller in frame)
                exclusiveMinimum: 0
                exclusiveMaximum: 1
              stem_fraction:
                type: number
                default: 0.35
                description: share of slow stem-sweep views; the rest are close panicle views
                exclusiveMinimum: 0
                exclusiveMaximum: 1
              full_distance_margin:
                type: number
                default: 1.15
                description: full views stand this much farther back than the tiller needs
                minimum: 1
              stem_distance_mm:
                type: number
                default: 420
                description: camera-to-stem distance of the stem sweep (a 4 mm stem spans several 
                  px)
                minimum: 100
              panicle_distance_mm:
                type: number
                default: 340
                description: camera-to-panicle distance of the close views
                minimum: 100
              jitter_deg:
                type: number
                default: 1.5
                description: hand-held aim and roll jitter (sigma)
                minimum: 0
          rig:
            type: object
            default: {}
            description: 'the simulated capture rig: marker wall, T-frame, floor'
            additionalProperties: false
            properties:
              wall_width_mm:
                type: number
                default: 3200
                description: width of the marker wall (plane y = 0); it reaches from the floor to 
                  above the clamp
                minimum: 500
              marker_mm:
                type: number
                default: 200
                description: marker size (20 × 20 cm, every one a different colourful pattern)
                exclusiveMinimum: 0
              marker_pitch_mm:
                type: number
                default: 260
                description: marker grid spacing; the gaps are plain painted wall
                exclusiveMinimum: 0
              texels_per_marker:
                type: integer
                default: 256
                description: texture resolution of a marker (0.8 mm per texel at 200 mm)
                minimum: 16
              tiller_wall_distance_mm: &range_positive
                type: array
                default:
                  - 100
                  - 300
                description: distance of the tiller from the wall
                items: {type: number, exclusiveMinimum: 0}
                minItems: 2
                maxItems: 2
              panicle_floor_clearance_mm:
                type: number
                default: 250
                description: height of the panicle tip above the floor
                minimum: 0
              leaf_plane_jitter_deg:
                type: number
                default: 20
                description: leaves spread roughly parallel to the wall, within this angle
                minimum: 0
                maximum: 90
              min_wall_clearance_mm:
                type: number
                default: 30
                description: 'no organ comes nearer the wall than this: where the drawn wall distance
                  would put a leaf or the curved panicle into the wall (as a rig never does), the tiller
                  is hung farther out'
                minimum: 0
          render:
            type: object
            default: {}
            description: the CPU renderer's sensor model
            additionalProperties: false
            properties:
              supersampling:
                type: integer
                default: 3
                description: pixels at silhouettes and depth edges average s × s rays 
                  (anti-aliasing); textures are mip-mapped
                minimum: 1
                maximum: 8
              depth_edge_fraction:
                type: number
                default: 0.02
                description: relative depth jump between neighbours that marks an edge to 
                  supersample
                exclusiveMinimum: 0
              blur_px:
                type: number
                default: 0.5
                description: optics blur, Gaussian sigma in px
                minimum: 0
              read_noise_dn:
                type: number
                default: 1.5
                description: 'sensor noise in 8-bit levels: sigma² = read² + shot² · level'
                minimum: 0
              shot_noise_dn:
                type: number
                default: 0.35
                description: 'sensor noise in 8-bit levels: sigma² = read² + shot² · level'
                minimum: 0
              exposure_jitter:
                type: number
                default: 0.04
                description: shot-to-shot auto-exposure gain and per-channel white-balance 
                  differences (relative sigma)
                minimum: 0
                maximum: 0.5
              white_balance_jitter:
                type: number
                default: 0.015
                description: shot-to-shot auto-exposure gain and per-channel white-balance 
                  differences (relative sigma)
                minimum: 0
                maximum: 0.5
          depth_camera:
            type: object
            default: {}
            description: the simulated Azure Kinect colour camera (depth aligned to it)
            additionalProperties: false
            properties:
              n_frames:
                type: integer
                default: 1
                description: RGB-D frames (`depth/frame_000.color.jpg` + `.depth.png`)
                minimum: 1
              width:
                type: integer
                default: 1280
                description: Azure Kinect 720p colour-camera intrinsics, written to 
                  `depth/calibration.json`
                minimum: 16
              height:
                type: integer
                default: 720
                description: Azure Kinect 720p colour-camera intrinsics, written to 
                  `depth/calibration.json`
                minimum: 16
              fx:
                type: number
                default: 605.3
                description: Azure Kinect 720p colour-camera intrinsics, written to 
                  `depth/calibration.json`
                exclusiveMinimum: 0
              fy:
                type: number
                default: 605.1
                description: Azure Kinect 720p colour-camera intrinsics, written to 
                  `depth/calibration.json`
                exclusiveMinimum: 0
              cx:
                type: number
                default: 638.2
                description: Azure Kinect 720p colour-camera intrinsics, written to 
                  `depth/calibration.json`
              cy:
                type: number
                default: 366.9
                description: Azure Kinect 720p colour-camera intrinsics, written to 
                  `depth/calibration.json`
              distance_margin:
                type: number
                default: 1.1
                description: the depth camera stands this much farther back than needed to see the 
                  whole tiller (at least 1.2 × `min_range_mm`)
                minimum: 1
              spread_deg:
                type: number
                default: 30
                description: angle between the first and last frame when `n_frames` > 1
                minimum: 0
                maximum: 120
              jpeg_quality:
                type: integer
                default: 90
                description: JPEG quality of the colour frames
                minimum: 50
                maximum: 100
          depth_model:
            type: object
            default: {}
            description: the simulated depth sensor's range and noise
            additionalProperties: false
            properties:
              min_range_mm:
                type: number
                default: 500
                description: depth outside this range is invalid (0), as on the Kinect NFOV unbinned
                  mode
                minimum: 0
              max_range_mm:
                type: number
                default: 3860
                description: depth outside this range is invalid (0), as on the Kinect NFOV unbinned
                  mode
                exclusiveMinimum: 0
                maximum: 65535
              noise_mm_at_1m:
                type: number
                default: 1.5
                description: depth noise sigma = `noise_mm_at_1m` · (z / 1 m)^`noise_exponent`
                minimum: 0
              noise_exponent:
                type: number
                default: 1.5
                description: depth noise sigma = `noise_mm_at_1m` · (z / 1 m)^`noise_exponent`
                minimum: 0
              bias_mm:
                type: number
                default: 0.0
                description: "systematic error: z' = z · (1 + `bias_fraction`) + `bias_mm`"
              bias_fraction:
                type: number
                default: 0.0
                description: "systematic error: z' = z · (1 + `bias_fraction`) + `bias_mm`"
                minimum: -0.5
                maximum: 0.5
              edge_jump_fraction:
                type: number
                default: 0.03
                description: relative depth jump between neighbours that is a depth edge
                exclusiveMinimum: 0
              edge_band_px:
                type: integer
                default: 2
                description: pixels within this distance of a depth edge are invalid (0); structures
                  thinner than ~2 bands (the stem) vanish
                minimum: 0
              flying_pixel_fraction:
                type: number
                default: 0.05
                description: share of edge-band pixels kept with a depth between the two sides 
                  (flying pixels)
                minimum: 0
                maximum: 1
              dropout_fraction:
                type: number
                default: 0.002
                description: random invalid pixels
                minimum: 0
                maximum: 1
          video:
            type: object
            default: {}
            description: the demo's video capture (frames taken by ingest)
            additionalProperties: false
            properties:
              enabled:
                type: boolean
                default: false
                description: also write `video.mp4` (for the video ingestion path)
              n_frames:
                type: integer
                default: 120
                description: frames of the continuous path, frame rate, frame size (4:3)
                minimum: 2
              fps:
                type: number
                default: 15
                description: frames of the continuous path, frame rate, frame size (4:3)
                exclusiveMinimum: 0
              image_size:
                type: array
                default:
                  - 720
                  - 960
                description: frames of the continuous path, frame rate, frame size (4:3)
                items: {type: integer, minimum: 16}
                minItems: 2
                maxItems: 2
          tiller:
            type: object
            default: {}
            description: the simulated tiller's shape ranges (each pair a range drawn per capture)
            additionalProperties: false
            properties:
              n_nodes:
                type: integer
                default: 4
                minimum: 3
                description: "nodes below the panicle (node_1 .. node_4; five internodes); at least 3"
              internode_decay:
                type: number
                default: 0.7
                description: each internode below the first is this fraction of the one above
                exclusiveMinimum: 0
                maximum: 1
              stem_diameter_mm:
                type: array
                default:
                  - 4.4
                  - 3.4
                description: stem diameter at the base and at the panicle base
                items: {type: number, exclusiveMinimum: 0}
                minItems: 2
                maxItems: 2
              node_swelling:
                type: number
                default: 1.35
                description: node diameter / stem diameter (nodes are also a darker band)
                minimum: 1
              node_bend_deg:
                type: number
                default: 4.0
                description: largest bend of the stem at a node
                minimum: 0
                maximum: 30
              sheath_fraction:
                type: array
                default:
                  - 0.55
                  - 0.8
                description: sheath length / length of the internode above its node
                items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
                minItems: 2
                maxItems: 2
              blade_width_mm:
                type: array
                default:
                  - 14
                  - 18
                description: flag-leaf blade width; each lower leaf is 10 % wider
                items: {type: number, exclusiveMinimum: 0}
                minItems: 2
                maxItems: 2
              lower_leaf_length_ratio:
                type: array
                default:
                  - 1.05
                  - 1.35
                description: 2nd and 3rd leaf blade length / flag leaf length
                items: {type: number, exclusiveMinimum: 0}
                minItems: 2
                maxItems: 2
              blade_straight_mm:
                type: number
                default: 40
                description: straight first part of every blade (where the collar angle is defined)
                exclusiveMinimum: 0
              blade_droop_deg:
                type: array
                default:
                  - 20
                  - 60
                description: total bending and twist of a blade beyond its straight part
                items: {type: number}
                minItems: 2
                maxItems: 2
              blade_twist_deg:
                type: array
                default:
                  - -40
                  - 40
                description: total bending and twist of a blade beyond its straight part
                items: {type: number}
                minItems: 2
                maxItems: 2
              panicle_curvature_deg:
                type: array
                default:
                  - 5
                  - 25
                description: bending of the rachis
                items: {type: number}
                minItems: 2
                maxItems: 2
              primary_branches:
                type: array
                default:
                  - 9
                  - 13
                description: panicle structure
                items: {type: integer, minimum: 1}
                minItems: 2
                maxItems: 2
              spikelets_per_branch:
                type: array
                default:
                  - 7
                  - 11
                description: panicle structure
                items: {type: integer, minimum: 1}
                minItems: 2
                maxItems: 2
              spikelet_size_mm:
                type: array
                default:
                  - 7.5
                  - 3.2
                  - 2.3
                description: dough-stage spikelet length, width, thickness
                items: {type: number, exclusiveMinimum: 0}
                minItems: 3
                maxItems: 3

      grains:
        type: object
        default: {}
        additionalProperties: false
        description: the demo batch of grain scans (cereal3d/simulate/grain_batch.py)
        properties:
          plates_per_variety:
            type: integer
            minimum: 1
            default: 1
            description: scans (`{variety}_{k}`, 25 grains each) per variety
          size_correlation: {type: number, minimum: 0, maximum: 1, default: 0.6, description: "correlation
              of a grain's length, width and thickness within its variety (a bigger grain is bigger every
              way)"}
          varieties:
            type: object
            default:
              R01:
                species: rice
                subspecies: indica
                unfilled_fraction: 0.3
                length_mm:
                  - 6.6
                  - 0.44
                width_mm:
                  - 2.05
                  - 0.15
                thickness_mm:
                  - 1.75
                  - 0.14
                tip_exponent: 0.55
                squareness: 2.2
                shape:
                  taper: 0.05
              R02:
                species: rice
                subspecies: indica
                unfilled_fraction: 0.3
                length_mm:
                  - 6.85
                  - 0.44
                width_mm:
                  - 2.15
                  - 0.15
                thickness_mm:
                  - 1.8
                  - 0.14
                tip_exponent: 0.6
                squareness: 2.2
                shape:
                  taper: 0.04
              R03:
                species: rice
                subspecies: indica
                unfilled_fraction: 0.3
                length_mm:
                  - 7.05
                  - 0.44
                width_mm:
                  - 2.08
                  - 0.15
                thickness_mm:
                  - 1.86
                  - 0.14
                tip_exponent: 0.5
                squareness: 2.3
                shape:
                  taper: 0.06
              R04:
                species: rice
                subspecies: indica
                unfilled_fraction: 0.3
                length_mm:
                  - 7.25
                  - 0.44
                width_mm:
                  - 2.25
                  - 0.15
                thickness_mm:
                  - 1.8
                  - 0.14
                tip_exponent: 0.55
                squareness: 2.1
                shape:
                  taper: 0.05
              R05:
                species: rice
                subspecies: indica
                unfilled_fraction: 0.3
                length_mm:
                  - 7.45
                  - 0.44
                width_mm:
                  - 2.12
                  - 0.15
                thickness_mm:
                  - 1.76
                  - 0.14
                tip_exponent: 0.58
                squareness: 2.2
                shape:
                  taper: 0.03
              R06:
                species: rice
                subspecies: japonica
                unfilled_fraction: 0.3
                length_mm:
                  - 5.0
                  - 0.35
                width_mm:
                  - 2.85
                  - 0.18
                thickness_mm:
                  - 2.05
                  - 0.14
                tip_exponent: 0.45
                squareness: 2.1
                shape:
                  taper: 0.08
              R07:
                species: rice
                subspecies: japonica
                unfilled_fraction: 0.3
                length_mm:
                  - 5.15
                  - 0.35
                width_mm:
                  - 2.95
                  - 0.18
                thickness_mm:
                  - 2.12
                  - 0.14
                tip_exponent: 0.48
                squareness: 2.1
                shape:
                  taper: 0.07
              R08:
                species: rice
                subspecies: japonica
                unfilled_fraction: 0.3
                length_mm:
                  - 5.3
                  - 0.35
                width_mm:
                  - 2.82
                  - 0.18
                thickness_mm:
                  - 2.16
                  - 0.14
                tip_exponent: 0.45
                squareness: 2.2
                shape:
                  taper: 0.08
              R09:
                species: rice
                subspecies: japonica
                unfilled_fraction: 0.3
                length_mm:
                  - 5.45
                  - 0.35
                width_mm:
                  - 3.05
                  - 0.18
                thickness_mm:
                  - 2.06
                  - 0.14
                tip_exponent: 0.5
                squareness: 2.1
                shape:
                  taper: 0.06
              R10:
                species: rice
                subspecies: japonica
                unfilled_fraction: 0.3
                length_mm:
                  - 5.1
                  - 0.35
                width_mm:
                  - 3.08
                  - 0.18
                thickness_mm:
                  - 2.2
                  - 0.14
                tip_exponent: 0.47
                squareness: 2.1
                shape:
                  taper: 0.07
              W01:
                species: wheat
                subspecies:
                unfilled_fraction: 0.0
                length_mm:
                  - 6.5
                  - 0.3
                width_mm:
                  - 3.4
                  - 0.15
                thickness_mm:
                  - 3.0
                  - 0.13
                tip_exponent: 0.6
                squareness: 2.2
                shape:
                  taper: 0.1
                  crease_depth: 0.45
                  crease_width_rad: 0.25
              M01:
                species: maize
                subspecies:
                unfilled_fraction: 0.0
                length_mm:
                  - 10.0
                  - 0.5
                width_mm:
                  - 8.0
                  - 0.4
                thickness_mm:
                  - 4.5
                  - 0.3
                tip_exponent: 0.4
                squareness: 3.0
                shape:
                  taper: 0.3
                  wedge: 0.6
            minProperties: 1
            description: "per variety: `species`, `subspecies` (null for wheat, maize), `unfilled_fraction`,
              `length_mm`, `width_mm`, `thickness_mm` as [mean, sd], `tip_exponent` (section size = sin(phi)^this
              along the length), `squareness` (superellipse exponent of the sections), `shape` (`taper`,
              `wedge`, `crease_depth` with `crease_width_rad`; each absent unless given)"
            additionalProperties:
              type: object
              additionalProperties: false
              required: [species, subspecies, unfilled_fraction, length_mm, width_mm, thickness_mm, 
                    tip_exponent, squareness, shape]
              properties:
                species: {type: string, minLength: 1, description: rice, wheat: null, maize ...: 
                    null}
                subspecies: {type: [string, "null"], description: "indica or japonica for rice; null otherwise"}
                unfilled_fraction: {type: number, minimum: 0, maximum: 1, description: share of 
                    unfilled grains}
                length_mm: &mean_sd {type: array, items: {type: number, exclusiveMinimum: 0}, 
                    minItems: 2, maxItems: 2, description: "[mean, sd] over the variety's filled grains"}
                width_mm: *mean_sd
                thickness_mm: *mean_sd
                tip_exponent: {type: number, exclusiveMinimum: 0, maximum: 2, description: "section size
                    = sin(phi)^this along the length (below 1: blunt tips)"}
                squareness: {type: number, minimum: 1, description: "superellipse exponent of the cross
                    sections (2: ellipse)"}
                shape:
                  type: object
                  additionalProperties: false
                  description: "further GrainShape features shared by the variety's grains, each absent
                    (0) unless given"
                  dependentRequired: {crease_depth: [crease_width_rad]}
                  properties:
                    taper: {type: number, minimum: -0.5, maximum: 0.5, description: "one end fuller than
                        the other"}
                    wedge: {type: number, minimum: 0, maximum: 0.9, description: "thickness falls towards
                        the tip (maize)"}
                    crease_depth: {type: number, minimum: 0, maximum: 0.8, description: "wheat crease
                        depth, fraction of the half thickness"}
                    crease_width_rad: {type: number, exclusiveMinimum: 0, description: crease width 
                        around the section (Gaussian sigma)}
          unfilled:
            type: object
            default: {}
            additionalProperties: false
            description: an unfilled grain against a filled one of its variety, ranges drawn per 
              grain
            properties:
              thickness_factor:
                <<: *range_positive
                default: [0.70, 0.92]
                description: an unfilled grain's thickness and width against a filled one's
              width_factor:
                <<: *range_positive
                default: [0.93, 1.0]
                description: an unfilled grain's thickness and width against a filled one's
              dent_depth:
                <<: *range_positive
                default: [0.25, 0.5]
                description: "its dent, in a broad face: depth (fraction of the half thickness), centre
                  and extent along the grain (fractions of the half length; a long dent flattens a side)"
              dent_length:
                <<: *range_positive
                default: [0.2, 0.5]
                description: "its dent, in a broad face: depth (fraction of the half thickness), centre
                  and extent along the grain (fractions of the half length; a long dent flattens a side)"
              dent_position:
                type: array
                items: {type: number, minimum: -1, maximum: 1}
                minItems: 2
                maxItems: 2
                default: [-0.4, 0.4]
                description: "its dent, in a broad face: depth (fraction of the half thickness), centre
                  and extent along the grain (fractions of the half length; a long dent flattens a side)"
              dent_width_rad:
                type: number
                exclusiveMinimum: 0
                default: 0.5
                description: "the dent's extent around the grain's section (Gaussian sigma; not drawn)"
          scanner:
            type: object
            default: {}
            description: 'the simulated structured-light scanner: point spacing, noise, views, registration
              error'
            additionalProperties: false
            properties:
              point_spacing_mm:
                type: number
                exclusiveMinimum: 0
                default: 0.17
                description: "merged cloud's point spacing (one point per voxel of this size; also each
                  view's ray spacing)"
              noise_mm:
                type: number
                minimum: 0
                default: 0.05
                description: "sd of each point's distance from the true surface (noise along the normal)"
              n_views:
                type: integer
                minimum: 1
                default: 8
                description: "turntable views 360 / n_views apart, looking down at this elevation"
              elevation_deg:
                type: number
                exclusiveMinimum: 0
                maximum: 90
                default: 45.0
                description: turntable views 360 / n_views apart, looking down at this elevation
              registration_error_mm:
                type: number
                minimum: 0
                default: 0.02
                description: sd of each view's shift and rotation when the views are merged
              registration_error_deg: {type: number, minimum: 0, default: 0.01, description: sd of 
                  each view's rotation when views are merged}
              outlier_fraction:
                type: number
                minimum: 0
                maximum: 0.1
                default: 0.001
                description: "stray points in the scanned box and points flung 0.5-3 mm along their rays"
              field_margin_mm: {type: number, minimum: 0, default: 8.0, description: the plate is 
                  scanned this far beyond the outermost objects}
          fixture:
            type: object
            default: {}
            description: how the simulated grains stand in their holders (hidden depth, holder 
              shape, tilt)
            additionalProperties: false
            properties:
              hidden_depth_mm: {<<: *range_positive, default: [0.85, 0.95], description: "each grain's bottom
                  is hidden this deep in its holder, drawn per grain around the holes' nominal depth (the
                  range's middle), which the demo sheet gives as fixture_depth_mm"}
              holder_height_mm:
                type: number
                exclusiveMinimum: 0
                default: 1.5
                description: 'the plasticine mound: flat top this high, this far beyond the grain, falling
                  to the plate over this'
              holder_margin_mm:
                type: number
                minimum: 0
                default: 0.4
                description: "the plasticine mound: flat top this high, this far beyond the grain, falling
                  to the plate over this"
              holder_slope_mm:
                type: number
                exclusiveMinimum: 0
                default: 2.0
                description: 'the plasticine mound: flat top this high, this far beyond the grain, falling
                  to the plate over this'
              tilt_max_deg:
                type: number
                minimum: 0
                maximum: 30
                default: 4.0
                description: grains stand tilted from vertical by up to this (uniform), turned at 
                  random about their axis
          touching:
            type: object
            default: {}
            additionalProperties: false
            description: one extra plate where pairs of grains touch
            properties:
              enabled:
                type: boolean
                default: true
                description: one extra plate `{variety}_touching` in which pairs of grains touch
              variety:
                type: string
                default: R03
                description: one extra plate `{variety}_touching` in which pairs of grains touch
              pairs:
                type: array
                default: [[8, 9], [17, 16]]
                description: "[moved, neighbour] positions: the first grain is moved towards the second
                  until their surfaces are this far apart"
                items: {type: array, items: {type: integer, minimum: 1}, minItems: 2, maxItems: 2}
              gap_mm:
                type: number
                minimum: 0
                default: 0.02
                description: '[moved, neighbour] positions: the first grain is moved towards the second
                  until their surfaces are this far apart'
          sphere:
            type: object
            default: {}
            additionalProperties: false
            description: the reference sphere in a ring holder (layout single)
            properties:
              enabled:
                type: boolean
                default: true
                description: the reference sphere scan `sphere` (layout `single`)
              radius_mm:
                type: number
                exclusiveMinimum: 0
                default: 10.0
                description: the reference sphere scan `sphere` (layout `single`)
              ring_inner_radius_mm:
                type: number
                exclusiveMinimum: 0
                default: 6.0
                description: "its ring holder; the sphere rests on the inner edge (2 mm of it hidden)"
              ring_height_mm:
                type: number
                exclusiveMinimum: 0
                default: 4.0
                description: its ring holder; the sphere rests on the inner edge (2 mm of it hidden)
              ring_wall_mm:
                type: number
                exclusiveMinimum: 0
                default: 3.0
                description: its ring holder; the sphere rests on the inner edge (2 mm of it hidden)
          panel:
            type: object
            default: {}
            additionalProperties: false
            description: "the landrace panel: one small plate per landrace (scans `panel_L001` ..,
              sheet column `landrace`) whose grains are drawn around the landrace's true grain length
              and width (`population/truth/traits.tsv`, `demo.population.traits.grain_*`), so that the
              GWAS on the scanned grain traits can find the grain QTLs. A subset of landraces on small
              plates keeps `make run` fast (scanning all 231 on 25-grain plates would take about an hour)"
            properties:
              enabled:
                type: boolean
                default: true
                description: scan the landrace panel (needs the population)
              n_landraces:
                type: integer
                minimum: 1
                default: 40
                description: the first landraces (L001 ..; their numbers are a random draw across the
                  subpopulations)
              layout:
                type: string
                pattern: "^[1-9][0-9]*x[1-9][0-9]*$"
                default: 2x2
                description: each plate's grid (`RxC` plus the single grain; 2x2 = 5 grains)
              variety:
                type: string
                default: R01
                description: "the variety (of `demo.grains.varieties`) whose shape, thickness and spread the
                  plates' grains take; length and width come from the landrace"
              unfilled_fraction:
                type: number
                minimum: 0
                maximum: 1
                default: 0.2
                description: share of unfilled grains (labelled; left out of the landrace means)
              classify:
                type: boolean
                default: false
                description: "whether the panel's plates join the classification tasks (`classify`); they
                  do not by default, so that those keep to the variety plates (a variety task over 40
                  landraces of 5 grains each could not run)"

  # ---------------------------------------------------------------- ingest
  ingest:
    type: object
    default: {}
    description: checking and staging each capture's photos, video frames and depth frames
    additionalProperties: false
    properties:
      min_images:
        type: integer
        default: 20
        description: a sample with fewer usable phone images fails, with the counts per rejection 
          reason
        minimum: 3
      min_side_px:
        type: integer
        default: 320
        description: images whose shorter side is smaller are rejected (`too_small`)
        minimum: 16
      sharpness_max_side_px:
        type: integer
        default: 1024
        description: sharpness (variance of the Laplacian) is measured on a copy shrunk to this long
          side, so it compares across resolutions
        minimum: 64
      blur_relative_min:
        type: number
        default: 0.3
        description: an image under this fraction of its capture's median sharpness is rejected 
          (`blurred`); relative, so it adapts to the scene; 0 turns it off
        minimum: 0
        maximum: 1
      depth_min_valid_fraction:
        type: number
        default: 0.2
        description: a depth frame with fewer valid (non-zero) pixels is rejected 
          (`too_few_valid_pixels`)
        minimum: 0
        maximum: 1
      depth_range_mm:
        type: object
        additionalProperties: false
        description: >-
          the depth sensor's working range; a depth frame whose median valid depth lies outside it
          is rejected (implausible_depth), since depth in other units than mm gives a wrong scale
        default: {min: 250, max: 3860}
        properties:
          min: {type: number, exclusiveMinimum: 0, default: 250, description: "nearest plausible median
              depth, mm (Azure Kinect WFOV: 250)"}
          max: {type: number, exclusiveMinimum: 0, default: 3860, description: "farthest plausible median
              depth, mm (Azure Kinect NFOV unbinned: 3860)"}
      max_image_pixels:
        type: integer
        minimum: 1000000
        default: 200000000
        description: >-
          an image with more pixels, read from its header before decoding, is rejected (`too_large`),
          so a decompression bomb is one rejected file
      jpeg_quality:
        type: integer
        default: 95
        description: JPEG quality of the images ingest writes (video frames, HEIC and EXIF-rotated 
          photos); other photos are linked, not copied
        minimum: 50
        maximum: 100
      video:
        type: object
        default: {}
        description: taking frames from a video capture
        additionalProperties: false
        properties:
          target_frames:
            type: integer
            default: 300
            description: frames sampled evenly from a video (before blur and duplicate rejection)
            minimum: 3
          candidates_per_window:
            type: integer
            default: 3
            description: per sampling window, the sharpest of this many evenly spaced frames is kept
            minimum: 1
          duplicate_max_difference:
            type: number
            default: 0.004
            description: a frame whose 64-px thumbnail differs from the last kept frame by less 
              (mean absolute difference, 0-1) is a `duplicate` (the phone was held still)
            minimum: 0
            maximum: 1

  # ---------------------------------------------------------------- sfm
  sfm:
    type: object
    default: {}
    description: 'structure from motion with pycolmap: features, pairs, matching, incremental mapping'
    additionalProperties: false
    properties:
      pairing:
        type: string
        default: sequential_loop
        description: 'which image pairs are matched: `sequential_loop` (neighbours in capture order +
          retrieved look-alikes + the depth frames; grows linearly with the number of images) or `exhaustive`
          (every pair, n(n-1)/2)'
        enum: [sequential_loop, exhaustive]
      sequential_overlap:
        type: integer
        default: 6
        description: each phone image is matched with the next N in file-name (capture) order
        minimum: 1
      retrieval_neighbors:
        type: integer
        default: 6
        description: '... and with its N most similar images outside that window (loop closure: revisited
          viewpoints, later passes)'
        minimum: 0
      retrieval_words:
        type: integer
        default: 64
        description: vocabulary size of the VLAD image descriptor, clustered from the capture's own 
          SIFT features
        minimum: 2
      retrieval_descriptors_per_image:
        type: integer
        default: 300
        description: SIFT descriptors drawn (seeded) from each image to build that vocabulary
        minimum: 10
      depth_pairs:
        type: integer
        default: 0
        minimum: 0
        description: phone images each depth-camera colour frame is matched with, most similar 
          first; `0` = all of them
      max_image_size_px:
        type: integer
        default: 2000
        description: images are shrunk to this long side for SIFT (keypoints are scaled back)
        minimum: 200
      max_num_features:
        type: integer
        default: 8192
        description: SIFT features kept per image
        minimum: 100
      phone_camera_model:
        type: string
        default: SIMPLE_RADIAL
        description: COLMAP camera model of the phone (one camera per image size and EXIF focal 
          length; the EXIF focal length is the prior)
        enum: [SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV]
      depth_camera_intrinsics:
        type: string
        default: fixed
        description: 'the depth-camera colour camera uses calibration.json as a PINHOLE camera: `fixed`
          (held constant) or `prior` (refined)'
        enum: [fixed, prior]
      phone_intrinsics:
        type: string
        enum: [fixed, prior]
        default: fixed
        description: >-
          how a sample's phone `calibration.json` (the sheet's `calibration` column) is used: `fixed`
          (held constant in bundle adjustment) or `prior` (the start value, refined); samples without
          one start from the EXIF focal length with `sfm.phone_camera_model`
      min_registered_fraction:
        type: number
        default: 0.8
        description: a sample whose largest model registers a smaller fraction of its images fails
        exclusiveMinimum: 0
        maximum: 1
      seed:
        type: integer
        default: 0
        description: seed of RANSAC, the mapper and the retrieval vocabulary
        minimum: 0
      deterministic_mapping:
        type: boolean
        default: true
        description: "run incremental mapping on one thread (extraction and matching still use the rule's
          threads): Ceres bundle adjustment on several threads sums in thread order, so the model would
          otherwise differ in the last digits with the thread count"
      final_ba_cauchy_scale_px:
        type: number
        default: 0.5
        description: 'after mapping, one more global bundle adjustment with a Cauchy (robust) loss of
          this scale in pixels, so a tail of slightly wrong matches does not pull on the poses (on the
          test capture: camera-centre error 0.107 % -> 0.088 % of the capture radius); `0` skips it'
        minimum: 0

  # ---------------------------------------------------------------- dense
  dense:
    type: object
    default: {}
    description: 'Dense reconstruction of each capture from its SfM model: COLMAP PatchMatch on CUDA,
      or the CPU multi-view stereo of `cereal3d.dense` (fronto-parallel NCC plane sweep, geometric consistency,
      fusion). Distances are in SfM units or pixels, never mm, because the scale is only known later.'
    additionalProperties: false
    properties:
      backend:
        type: string
        default: auto
        description: '`auto`: COLMAP PatchMatch when pycolmap or a `colmap` binary has CUDA *and* an NVIDIA
          device is visible, else `cpu`; `colmap`: PatchMatch or fail; `cpu`: always the CPU backend.
          The rule asks the cluster for `gpu=1` only when this resolves to `colmap` where the workflow
          loads'
        enum: [auto, colmap, cpu]
      colmap:
        type: object
        default: {}
        description: COLMAP PatchMatch stereo and fusion (the CUDA backend)
        additionalProperties: false
        properties:
          max_image_size_px:
            type: integer
            default: 2000
            description: undistorted images are shrunk to this long side
            minimum: 100
          patch_match:
            type: object
            default:
              window_radius: 5
              num_iterations: 5
              geom_consistency: true
              filter_min_ncc: 0.1
              filter_min_num_consistent: 2
            description: any `pycolmap.PatchMatchOptions` field (the same as 
              `--PatchMatchStereo.<field>` of the binary)
            propertyNames:
              enum: [max_image_size, depth_min, depth_max, window_radius, window_step, sigma_spatial,
                sigma_color, num_samples, ncc_sigma, min_triangulation_angle, incident_angle_sigma, 
                    num_iterations, geom_consistency, geom_consistency_regularizer, 
                    geom_consistency_max_cost, filter, filter_min_ncc, 
                    filter_min_triangulation_angle, filter_min_num_consistent, 
                    filter_geom_consistency_max_cost, cache_size, gpu_index]
          fusion:
            type: object
            default:
              min_num_pixels: 3
              max_reproj_error: 2.0
              max_depth_error: 0.01
              max_normal_error: 10.0
            description: any `pycolmap.StereoFusionOptions` field (`--StereoFusion.<field>`)
            propertyNames:
              enum: [max_image_size, min_num_pixels, max_num_pixels, max_traversal_depth, 
                    max_reproj_error, max_depth_error, max_normal_error, check_num_images, 
                    cache_size, use_cache]
      cpu:
        type: object
        default: {}
        description: the CPU multi-view stereo backend
        additionalProperties: false
        properties:
          max_image_size_px:
            type: integer
            default: 1200
            description: "images are shrunk to this long side for the CPU backend (`0` = full size): the
              demo's 1200 px photos at full size (median error 0.82–0.93 mm, 366–390 s a capture on 2
              idle cores); 800 takes about two thirds of the time, median error 1.07–1.11 mm; a phone's
              4000 px photos at full size would take ~10× as long"
            minimum: 0
          neighbours:
            type: object
            default: {}
            description: which source views each reference view is compared with
            additionalProperties: false
            properties:
              n_source_views:
                type: integer
                default: 6
                description: source views matched against each reference view
                minimum: 1
              min_shared_points:
                type: integer
                default: 15
                description: 'fewer shared sparse points: not a neighbour'
                minimum: 1
              min_angle_deg:
                type: number
                default: 2.0
                description: a shared point votes with weight min(angle/good, 1)², zero outside 
                  [min, max]
                minimum: 0
              good_angle_deg:
                type: number
                default: 10.0
                description: a shared point votes with weight min(angle/good_angle_deg, 1)^2 
                  (triangulation angle, deg)
                exclusiveMinimum: 0
              max_angle_deg:
                type: number
                default: 50.0
                description: a shared point seen at a larger triangulation angle (deg) does not vote
                exclusiveMinimum: 0
                maximum: 180
          region:
            type: object
            default: {}
            description: the box of the scene swept for depth (around the tiller's sparse points)
            additionalProperties: false
            properties:
              enabled:
                type: boolean
                default: true
                description: 'sweep only the tiller region (see below); `false`: the robust box of all
                  sparse points'
              ransac_iterations:
                type: integer
                default: 300
                description: RANSAC iterations for the wall plane (fixed seed)
                minimum: 1
              wall_inlier_distance:
                type: number
                default: 0.005
                description: wall-plane tolerance, as a fraction of the robust scene size (twice the
                  median distance of the sparse points from their median)
                exclusiveMinimum: 0
              min_wall_inlier_fraction:
                type: number
                default: 0.3
                description: below this share of sparse points on the plane there is no wall, and 
                  the box of all points is used
                minimum: 0
                maximum: 1
              foreground_min_distance:
                type: number
                default: 0.06
                description: sparse points farther than this (× scene size) in front of the wall are
                  the tiller
                minimum: 0
              min_foreground_points:
                type: integer
                default: 10
                description: 'fewer foreground points: the box of all points is used'
                minimum: 1
              min_view_fraction:
                type: number
                default: 0.4
                description: foreground points must fall inside the image of this share of the views
                  (the photographer aims at the tiller; stray points are seen by few)
                minimum: 0
                maximum: 1
              foreground_percentile:
                type: number
                default: 1.0
                description: "percent of stray foreground points trimmed at each end of each axis (and
                  of the views' aim points along the tiller: the box reaches along the tiller as far as
                  the views aim, where each view's optical axis meets the foreground's mid-height plane,
                  since the thin lower stem often gives no sparse point)"
                minimum: 0
                maximum: 49
              lateral_margin:
                type: number
                default: 0.15
                description: wall kept on each side of the tiller, × the tiller's largest extent 
                  (later stages fit the wall plane to it)
                minimum: 0
              front_margin:
                type: number
                default: 0.15
                description: room in front of the nearest foreground point, × the foreground height 
                  above the wall
                minimum: 0
              behind_wall:
                type: number
                default: 0.05
                description: room behind the wall plane, × the foreground height
                minimum: 0
              max_floor_planes:
                type: integer
                default: 2
                description: up to this many further planes that meet the wall at more than 60° (the
                  floor, side walls) are taken out of the foreground ...
                minimum: 0
              min_floor_fraction:
                type: number
                default: 0.3
                description: '... when each holds at least this share of the foreground points (the tiller
                  hangs clear of the wall, so such a plane is never the tiller)'
                minimum: 0
                maximum: 1
              depth_percentile:
                type: number
                default: 1.0
                description: each view sweeps only the depths between these percentiles of the 
                  region's sparse points it sees ...
                minimum: 0
                maximum: 49
              depth_margin:
                type: number
                default: 0.25
                description: '... widened by this fraction (close-up views sit inside the box, so the
                  box alone would start the sweep at the camera)'
                minimum: 0
                maximum: 0.99
              foreground_depth_percentile:
                type: number
                default: 10.0
                description: "... and no nearer than this percentile of the depths of the region's foreground
                  sparse points in the image, seen by the view or not (a thin stem yields few, and a view
                  that matched none must still sweep where the tiller is)"
                minimum: 0
                maximum: 100
              wall_far_factor:
                type: number
                default: 2.5
                description: rays that leave the box sideways sweep on to the wall, up to this × the
                  farthest sparse depth; otherwise the wall beyond the box is matched at a wrong 
                  depth inside it (a phantom sheet in front of the wall)
                minimum: 1
          references:
            type: object
            default: {}
            description: "the reference views, the views that get a depth map (the others serve as
              source views only): chosen greedily so that every part of the tiller is seen from every
              side it was photographed from by enough of them, at close to the finest resolution"
            additionalProperties: false
            properties:
              enabled:
                type: boolean
                default: false
                description: "choose reference views (`false`: every view gets a depth map, as many
                  depth maps as photos). Off by default: on demo capture D01 the 29 references of 49
                  views kept the stem (99.5 % of its surface within 2 mm, median 0.72 mm) in 0.59 of
                  the sweep time, but the tiller traits measured on that cloud were worse (flag leaf
                  -11.7 cm, first internode -15.5 cm, second leaf angle -35 deg; every view: within
                  1.7 cm and 1.5 deg), so the leaves lose more than the stem measure shows"
              views_per_direction:
                type: integer
                default: 3
                description: "each coverage point is seen by at least this many references from each
                  direction bin that any view sees it from (or by all the views there, if fewer);
                  fusion keeps a depth only where `fusion.min_consistent_views` other references agree
                  with it, so keep it above that: on demo capture D01 (48 photos) `3` chose 29 views
                  (stem surface within 2 mm 99.5 %, median 0.72 mm; every view: 99.4 %, 0.91 mm), `2`
                  chose 21 but each close-up lacked a second partner (96.1 %, 0.69 mm)"
                minimum: 1
              direction_bin_deg:
                type: number
                default: 90.0
                description: width of the bins of viewing direction about the tiller's axis
                exclusiveMinimum: 0
                maximum: 360
              max_footprint_ratio:
                type: number
                default: 2.0
                description: "a view counts for a point and direction only if its pixel there is at
                  most this many times the finest view's of that direction (distant overviews do not
                  stand in for close-ups)"
                minimum: 1
              axis_samples:
                type: integer
                default: 50
                description: "coverage points along the region's long axis, added to the foreground
                  sparse points (the thin lower stem often has none)"
                minimum: 0
              max_coverage_points:
                type: integer
                default: 2000
                description: foreground sparse points used as coverage points at most (evenly subsampled)
                minimum: 1
          sweep:
            type: object
            default: {}
            description: the plane sweep's depth planes and matching window
            additionalProperties: false
            properties:
              window_radius_px:
                type: integer
                default: 2
                description: NCC window half-size (2 = 5 × 5 px); small, so 4 mm stems are not 
                  fattened
                minimum: 1
              plane_step_px:
                type: number
                default: 1.0
                description: depth planes are spaced so that the image moves at most this much 
                  between planes in the widest-baseline source
                exclusiveMinimum: 0
              max_planes:
                type: integer
                default: 96
                description: cap on depth planes per view (the sub-plane parabola refines between 
                  them)
                minimum: 3
              top_k_sources:
                type: integer
                default: 3
                description: score = mean of the best k source NCCs, so occluded sources do not 
                  count
                minimum: 1
              min_ncc:
                type: number
                default: 0.5
                description: pixels with a lower best score get no depth
                minimum: -1
                maximum: 1
              min_texture_std:
                type: number
                default: 0.02
                description: windows with less grey-level spread (0-1 scale) get no depth
                minimum: 0
              refine_steps:
                type: integer
                default: 0
                description: "after the sweep, this many hypotheses each side of every pixel's depth,
                  a quarter plane apart, are scored with the source sampled at per-pixel depths, and a
                  parabola refines the best (`0`: sweep only). On the small test capture `4` lowered the
                  median distance to the tiller from 1.43 to 1.27 mm but the stem coverage from 96 to
                  88 %, so it is off by default"
                minimum: 0
          fusion:
            type: object
            default: {}
            description: fusing the depth maps into one cloud
            additionalProperties: false
            properties:
              min_consistent_views:
                type: integer
                default: 2
                description: a depth is kept when this many source views confirm it
                minimum: 0
              max_relative_depth:
                type: number
                default: 0.005
                description: depth agreement for that check, relative to depth
                exclusiveMinimum: 0
              max_reprojection_px:
                type: number
                default: 1.0
                description: forward-backward reprojection agreement for that check
                exclusiveMinimum: 0
              voxel_px:
                type: number
                default: 1.0
                description: points of all views are averaged on a grid of this many median pixel 
                  footprints
                exclusiveMinimum: 0
              edge_erosion_px:
                type: integer
                default: 0
                description: pixels this close to a farther surface are dropped (window matching 
                  fattens the nearer side of a depth edge, and neighbouring views fatten it alike; 
                  `0` keeps them)
                minimum: 0
              edge_depth_jump:
                type: number
                default: 0.02
                description: what counts as a depth edge for that, relative to depth
                exclusiveMinimum: 0
              max_footprint_ratio:
                type: number
                default: 2.0
                description: "in each cell, only points from views whose pixel footprint is at most this
                  × the finest there are kept: where close-ups see the stem, the halo that a distant view's
                  matching window leaves round it (its colour is the wall's) is dropped; median point-to-mesh
                  distance, from `100` (off) to `2.0`: demo capture D01 1.68 → 0.74 mm, small test capture
                  1.22 → 0.93 mm"
                minimum: 1
              footprint_cell_px:
                type: number
                default: 16.0
                description: "the cell for that, in median pixel footprints: wider than that halo, so
                  the halo shares a cell with the close-ups' stem points"
                exclusiveMinimum: 0
              footprint_min_points:
                type: integer
                default: 60
                description: "a view sets the finest footprint of a cell only with at least this many
                  points there: a close-up that caught a few points of a stem the distant views reconstructed
                  does not drop them. On the small test capture's depth maps, from `1` to `60`: the top
                  150 mm of the stem, by the clamp, went from a median of 9 to 42 points within 5 mm of
                  its axis (it no longer falls apart into stray pieces), stem axis within 2 mm of a point
                  82.6 → 91.5 %, median point-to-mesh 0.95 → 1.13 mm; `100` gives 93.4 % and 1.24 mm.
                  Demo captures D01 / D02: axis 79.7 → 85.5 % / 82.0 → 88.0 %, stem surface 96.8 → 99.5
                  % / 97.9 → 99.1 %, median 0.74 → 1.11 / 0.84 → 1.07 mm: more complete, less tight"
                minimum: 1

  # ---------------------------------------------------------------- scale
  scale:
    type: object
    default: {}
    description: The scale is the peak of a Gaussian KDE of the ratios k = SfM depth / sensor depth 
      of the sparse points seen by the depth frames (SfM units per mm; the model is scaled by 
      mm_per_sfm_unit = 1 / k).
    additionalProperties: false
    properties:
      max_reprojection_error_px:
        type: number
        default: 2.0
        description: a point whose observation in the depth frame's colour image is farther than 
          this from its projection is rejected (`reprojection_error`)
        exclusiveMinimum: 0
      edge_window_px:
        type: integer
        default: 2
        description: half-size of the window, beyond the four bilinear neighbours, in which a 
          pixel's depth is tested for edges and holes
        minimum: 0
      max_depth_step_rel:
        type: number
        default: 0.02
        description: a step between adjacent pixels in that window larger than this fraction of the 
          depth is a depth edge or flying pixel (`depth_edge`); a smooth surface steps by under 0.5 
          % per pixel up to 70° incidence (f ≈ 600 px), sensor noise adds about 1 % at most
        exclusiveMinimum: 0
      max_invalid_fraction:
        type: number
        default: 0.2
        description: 'more pixels without depth than this share of the window: the point is next to a
          hole, where ToF sensors drop or corrupt returns (`near_invalid_depth`)'
        minimum: 0
        maximum: 1
      min_points:
        type: integer
        default: 30
        description: fewer usable points in a sample is an error (a depth frame with fewer gets no 
          scale of its own but joins the pool)
        minimum: 10
      bandwidth_grid:
        type: object
        default: {}
        description: the grid of KDE bandwidths tried by cross-validation, as factors of Silverman's
        additionalProperties: false
        properties:
          min_factor:
            type: number
            default: 0.02
            description: "the CV bandwidth grid: n factors spaced geometrically, times the ratios' robust
              spread (normalised MAD), so the grid follows the data whatever its units"
            exclusiveMinimum: 0
          max_factor:
            type: number
            default: 3.0
            description: "the CV bandwidth grid: n factors spaced geometrically, times the ratios' robust
              spread (normalised MAD), so the grid follows the data whatever its units"
            exclusiveMinimum: 0
          n:
            type: integer
            default: 24
            description: "the CV bandwidth grid: n factors spaced geometrically, times the ratios' robust
              spread (normalised MAD), so the grid follows the data whatever its units"
            minimum: 3
      cv_folds:
        type: integer
        default: 5
        description: folds of the likelihood cross-validation that picks the bandwidth
        minimum: 2
      cv_background_weight:
        type: number
        default: 0.01
        description: share of a uniform background in the CV likelihood, so isolated gross outliers 
          (which no bandwidth explains) cannot drag the bandwidth up
        exclusiveMinimum: 0
        exclusiveMaximum: 1
      bootstrap:
        type: object
        default: {}
        description: the bootstrap confidence interval of the scale
        additionalProperties: false
        properties:
          n:
            type: integer
            default: 300
            description: bootstrap resamples for the CI of the peak (bandwidth fixed at the 
              sample's)
            minimum: 20
          ci_level:
            type: number
            default: 0.95
            description: level of the percentile CI
            exclusiveMinimum: 0
            exclusiveMaximum: 1
          seed:
            type: integer
            default: 0
            description: seed of the bootstrap and the CV folds (results are deterministic)
            minimum: 0
      flags:
        type: object
        default: {}
        description: when scale.json flags a sample's scale as doubtful
        additionalProperties: false
        properties:
          max_ci_width_rel:
            type: number
            default: 0.01
            description: flag `ci_too_wide` when (CI high - CI low) / scale exceeds this
            exclusiveMinimum: 0
          bimodal_min_prominence_rel:
            type: number
            default: 0.1
            description: flag `bimodal` when the KDE has a second peak at least this prominent, 
              relative to the main peak's height
            exclusiveMinimum: 0
            maximum: 1
          max_frame_disagreement_rel:
            type: number
            default: 0.01
            description: flag `frames_disagree` when a depth frame's own scale differs from the 
              pooled one by more than this fraction
            exclusiveMinimum: 0
          scene_extent_mm:
            type: object
            additionalProperties: false
            description: >-
              plausible size of the scaled model (5-95 % span of its sparse points along the
              principal axis, mm); outside it scale.json and qc.tsv carry model_size_implausible
              (e.g. depth in other units than mm)
            default: {min: 400, max: 4000}
            properties:
              min: {type: number, exclusiveMinimum: 0, default: 400, description: smallest plausible
                  scene size, mm: null}
              max: {type: number, exclusiveMinimum: 0, default: 4000, description: largest plausible
                  scene size, mm: null}

  # ---------------------------------------------------------------- tiller
  tiller:
    type: object
    default: {}
    description: 'tiller traits from the actual-size model: automatic, or from CloudCompare picks'
    additionalProperties: false
    properties:
      mode:
        type: string
        default: auto
        description: '`auto`: every sample is measured automatically, and a sample whose sheet row names
          a `landmarks` file takes the traits in `landmark_traits` from its picks; `landmarks`: every
          sample must have picks (an error names the sample otherwise)'
        enum: [auto, landmarks]
      landmark_traits:
        type: array
        default:
          - flag_leaf_length_cm
          - panicle_length_cm
          - first_internode_length_cm
          - stem_length_cm
          - flag_leaf_angle_deg
          - second_leaf_angle_deg
          - third_leaf_angle_deg
          - tiller_length_cm
        description: traits taken from the picks for samples that have them; the others stay 
          automatic (per-trait switching)
        uniqueItems: true
        items: {type: string, enum: [flag_leaf_length_cm, panicle_length_cm, 
                first_internode_length_cm, stem_length_cm, flag_leaf_angle_deg, 
                second_leaf_angle_deg, third_leaf_angle_deg, tiller_length_cm]}
      skeleton_step_mm:
        type: number
        default: 1.0
        description: point spacing along the skeleton written to `skeleton.ply`
        exclusiveMinimum: 0
      on_error:
        type: string
        default: flag
        description: "`fail`: a model with no tiller, or two, stops that sample's job with the error (other
          samples go on under `--keep-going`, but the table waits for all); `flag`: the sample's traits
          are written empty with the flag `error: <message>`, so the table and the GWAS go on without
          it (for large batches)"
        enum: [fail, flag]
      auto:
        type: object
        default: {}
        description: "`tiller.auto` holds the automatic mode's parameters (lengths in mm of the actual-size
          model; docs/methods/tiller.md says what each step does): `clamp_grip_mm`
          is a property of the capture rig, not of the plant: the length of stem held inside the clamp's
          jaws, which no camera sees; measure it once for a rig (the demo rig holds 12 mm)."
        additionalProperties: false
        properties:
          isolation:
            type: object
            default: {}
            description: "the tiller cut out of the model: the wall and further planes removed, the
              pieces in front of it, the support and clamp told apart by colour and bulk"
            additionalProperties: false
            properties:
              voxel_mm:
                type: number
                default: 1.0
                description: the model is thinned to this voxel first
                exclusiveMinimum: 0
              wall_distance_mm:
                type: number
                default: 4.0
                description: RANSAC inlier distance of the wall plane
                exclusiveMinimum: 0
              wall_iterations:
                type: integer
                default: 1000
                description: RANSAC iterations (wall and further planes)
                minimum: 1
              wall_min_fraction:
                type: number
                default: 0.05
                description: a plane with fewer inliers is not the wall (flag wall_not_found)
                exclusiveMinimum: 0
                maximum: 1
              front_min_mm:
                type: number
                default: 12.0
                description: keep points this far in front of the wall ...
                exclusiveMinimum: 0
              front_max_mm:
                type: number
                default: 600.0
                description: '... and no farther'
                exclusiveMinimum: 0
              extra_planes:
                type: integer
                default: 2
                description: further large planes (floor, table) removed with what lies beyond them
                minimum: 0
              plane_min_extent_mm:
                type: number
                default: 200.0
                description: '... when at least this wide both ways'
                exclusiveMinimum: 0
              plane_min_fill:
                type: number
                default: 0.5
                description: '... and its points cover this share of its extent (not a flat tiller)'
                exclusiveMinimum: 0
                maximum: 1
              plane_fill_cell_mm:
                type: number
                default: 25.0
                description: '... counted on a grid of this cell (a real wall is reconstructed in patches)'
                exclusiveMinimum: 0
              min_tiller_mm:
                type: number
                default: 250.0
                description: a tiller's thin skeleton is at least this long
                exclusiveMinimum: 0
              second_tiller_fraction:
                type: number
                default: 0.5
                description: another separate structure this long (x the tiller) is a second tiller
                exclusiveMinimum: 0
                maximum: 1
              fragment_gap_mm:
                type: number
                default: 40.0
                description: large pieces this close are one broken tiller (flag tiller_fragmented)
                exclusiveMinimum: 0
              support_max_chroma:
                type: number
                default: 0.08
                description: grey/black parts (max - min of RGB in [0, 1] below this) are support
                minimum: 0
                maximum: 1
              support_max_colour_share:
                type: number
                default: 0.1
                description: "... a skeleton slice is support when fewer than this share of its points are
                  clearly coloured (chroma at least twice `support_max_chroma`): a stem's halo of wall-coloured
                  points can make half a stem slice grey, yet many of its points are plainly green; a metal
                  support has hardly any"
                exclusiveMinimum: 0
                maximum: 1
              colour_white_level:
                type: number
                default: 1.0
                description: "a model whose brightest colours (the 99th percentile of its points' brightest
                  channel) are dimmer than this is brightened to it before isolation, so that the exposure
                  of the photos does not matter: the grey and plant tests compare absolute chroma, which a
                  dim exposure shrinks (at half exposure D02 lost its panicle and all its leaves before; the
                  demo models, at 0.94–0.95, give the same traits brightened, and the simulated clouds are
                  at 1.0)"
                exclusiveMinimum: 0
                maximum: 1
              white_balance:
                default: none
                description: "`wall`: after brightening, each colour channel is scaled so that the wall's
                  points (within `wall_distance_mm` of its plane) average grey, undoing a colour cast of the
                  photos, which makes the grey support look coloured to the grey and plant tests (a cool cast
                  of 3 % was enough, on a simulated rig, for the bluish grey frame bar to pass for stem).
                  For a wall of many colourful markers, which averages about grey (the demo's within 5 %);
                  `qc.colour_gains` gives the gains whether they are applied or not. `none`: colours as they
                  are; a wall of one colour, or of a few large patches, would be \"corrected\" to grey"
                enum: [wall, none]
              white_balance_flag_above:
                type: number
                default: 0.1
                description: 'with `white_balance: wall`, a gain farther than this from 1 flags the stem and
                  tiller lengths `colour_cast`: a strong cast clipped at white leaves a residue (about 5 %
                  of blue with blue × 1.2), enough on a simulated rig for the frame bar to pass for stem'
                minimum: 0
              grey_stretch_fraction:
                type: number
                default: 0.2
                description: "a grey part with at least this much thin structure beyond it (x the tiller's
                  thin length) is a shaded stretch of the tiller, not its support: a clamp holds the tiller
                  at its end, with little beyond it (on demo capture D02 a wall-coloured 40 mm of the peduncle
                  otherwise cut off the panicle)"
                exclusiveMinimum: 0
              seed:
                type: integer
                default: 1
                description: RANSAC seed
                minimum: 0
          skeleton:
            type: object
            default: {}
            description: "the geodesic graph over the tiller's points and its level-set slices (the
              skeleton), with holes bridged and thick parts (clamp, pole) set apart"
            additionalProperties: false
            properties:
              knn:
                type: integer
                default: 10
                description: neighbours in the geodesic graph
                minimum: 1
              link_mm:
                type: number
                default: 4.0
                description: longest graph edge; a flag leaf this close to the panicle touches it (flag 
                  `leaf_touches_panicle`)
                exclusiveMinimum: 0
              min_component_points:
                type: integer
                default: 200
                description: smaller pieces are stray points
                minimum: 1
              bridge_mm:
                type: number
                default: 12.0
                description: holes up to this size are bridged
                exclusiveMinimum: 0
              bridge_min_points:
                type: integer
                default: 20
                description: pieces smaller than this are not bridged
                minimum: 1
              slice_mm:
                type: number
                default: 3.0
                description: level-set slice thickness of the skeleton
                exclusiveMinimum: 0
              thick_mm:
                type: number
                default: 11.0
                description: a slice wider than this (2nd width) is not stem, sheath or blade
                exclusiveMinimum: 0
              thin_gap_mm:
                type: number
                default: 35.0
                description: a run of slices that fail the thin test but span at most this is closed 
                  into the thin structure (on a multi-view stereo cloud single slices of a stem fail it;
                  a leaf junction is bulky over some 30 mm; a clamp, pole or bushy panicle is larger)
                exclusiveMinimum: 0
              thick_radius_mm:
                type: number
                default: 15.0
                description: neighbourhood radius of the bulkiness test
                exclusiveMinimum: 0
              thick_depth_mm:
                type: number
                default: 7.0
                description: 'bulky: 3rd width at least this ...'
                exclusiveMinimum: 0
              bulky_width_mm:
                type: number
                default: 20.0
                description: '... and 2nd width at least this (pole, clamp)'
                exclusiveMinimum: 0
              end_radius_mm:
                type: number
                default: 40.0
                description: thick parts this close to an end of the stem are the clamp
                exclusiveMinimum: 0
          axis:
            type: object
            default: {}
            description: "the main axis (stem to panicle tip) and the stem's base at the clamp"
            additionalProperties: false
            properties:
              axis_wide_ratio:
                type: number
                default: 1.6
                description: axis slices this much wider than typical are interpolated over
                minimum: 1
              axis_round_ratio:
                type: number
                default: 1.5
                description: '... as are slices this much flatter than round'
                minimum: 1
              axis_tie_cos:
                type: number
                default: 0.05
                description: 'at a fork, branches this close in straightness (cosine): the one carrying more
                  points is the stem (past a collar the stem carries the panicle, a blade only itself)'
                minimum: 0
                maximum: 2
              max_blade_like_axis_mm:
                type: number
                default: 100.0
                description: 'the main axis looking like a blade (its slices, over `collar_fit_mm`, flat and
                  wide: `blade_flatness`, `blade_min_width_mm`) for longer than this before the panicle base:
                  it followed the flag blade, not the peduncle (a blade touching the panicle can carry the
                  geodesics to it); the panicle, stem, first internode and flag leaf are flagged `axis_along_blade`.
                  A blade not yet split off the stem past its collar makes the axis look flat for a few centimetres'
                exclusiveMinimum: 0
              max_organ_to_stem:
                type: number
                default: 1.0
                description: 'a panicle or flag leaf longer than this times the stem is implausible: every
                  length flagged `implausible_proportions`'
                exclusiveMinimum: 0
              clamp_grip_mm:
                type: number
                default: 12.0
                description: 'stem held inside the clamp jaws (rig protocol; the demo rig: 12 mm), added at
                  the base'
                minimum: 0
              base_search_mm:
                type: number
                default: 150.0
                description: "the axis's skeleton is rooted next to the clamp, and the clamp's edges and the
                  frame's bar (reconstructed as thin lines) can carry it round the clamp first: the stem's
                  straight run is sought this far along the axis from its root (longer than that detour) ..."
                minimum: 0
              base_line_tol_mm:
                type: number
                default: 7.0
                description: "... and followed back towards the root while each next axis point stays within
                  this distance of the line through the stem from ½ to 3 × `collar_fit_mm` below it: where
                  the axis leaves that line the stem comes out of the clamp. Above the skeleton's wobble (about
                  3 mm each way on a CPU dense cloud), below the clamp's half-width (11 mm on the demo rig).
                  On demo captures D01–D03 the stem base moved from 30–58 mm off the truth, up the clamp or
                  along the bar, to 2–9 mm; D02's stem length from 139.95 to 131.96 cm, truth 131.93. Isolation
                  gives the tiller back the plant-coloured points of the dropped clamp within this distance
                  of the stem's line, in a run from the stem base with no gap over `link_mm` (the stem's last
                  millimetres, in the slices that hold stem and clamp): on the bench's clouds the stem base
                  went from 5–9 mm short to within 1 mm"
                exclusiveMinimum: 0
              base_wobble_mm:
                type: number
                default: 15.0
                description: "... or leaves that line for at most this long and comes back onto it: a stereo
                  stem's axis wobbles by more than `base_line_tol_mm` over a hole (on one run of demo capture
                  D01 by 9 mm for 11–14 mm, 9 and 15 cm below the clamp; stopping there cut 10.7 cm off the
                  stem, −9.6 %, now +1.1 %), while the turn onto the clamp stays off the line (18 mm and more
                  on the demo captures)"
                minimum: 0
          leaves:
            type: object
            default: {}
            description: "the leaves branching off the axis: blades, collars, their lengths and
              angles"
            additionalProperties: false
            properties:
              min_leaf_mm:
                type: number
                default: 60.0
                description: a side branch at least this long and flat is a leaf
                exclusiveMinimum: 0
              long_leaf_mm:
                type: number
                default: 150.0
                description: '... as is any side branch this long, flat or not (multi-view stereo may keep
                  only a strip of a smooth blade; no spikelet or panicle branch is that long)'
                exclusiveMinimum: 0
              blade_flatness:
                type: number
                default: 2.5
                description: 1st / 2nd width of a blade slice
                minimum: 1
              blade_min_width_mm:
                type: number
                default: 8.0
                description: '... and its 1st width at least this (a spikelet is flat but narrow)'
                exclusiveMinimum: 0
              collar_fit_mm:
                type: number
                default: 30.0
                description: first stretch of a branch fitted to place its collar (halfway between where
                  that stretch's line crosses the stem axis and where the branch's level sets split from
                  the stem's)
                exclusiveMinimum: 0
              junction_slices_mm:
                type: number
                default: 6.0
                description: the skeleton slices this close past a leaf's junction may hold part of its 
                  section only (the part nearest the stem is still in the stem's slice), which pulls 
                  their centroids off the midline ...
                minimum: 0
              junction_offline_mm:
                type: number
                default: 2.0
                description: "... and such a slice, when its centroid lies this far off the line through the
                  rest of the first stretch, is left out of the line that places the collar (not out of the
                  blade's direction). At 9 degrees a first centroid 5 mm off put a hand-built flag leaf's
                  collar 12 mm late and its length 5.4 % short, unflagged"
                exclusiveMinimum: 0
              angle_arm_mm:
                type: number
                default: 25.0
                description: blade and stem points this far from the collar define the leaf angle; the 
                  stem's direction there is the line fitted to the axis within this either side of the 
                  collar
                exclusiveMinimum: 0
              trace_step_mm:
                type: number
                default: 25.0
                description: "a flag blade that touches the panicle is followed along its own course, node
                  to node of the skeleton, in steps of at most this: it bridges the crossings where a level
                  set holds blade and panicle together (on demo D01 the blade crosses the rachis over about
                  2 cm). The course's points, within the blade's breadth, are the flag leaf; what the skeleton's
                  flag leaf ran on into off that course is panicle. Taken when it reaches farther from the
                  collar than the skeleton's flag leaf"
                exclusiveMinimum: 0
              trace_max_turn_deg:
                type: number
                default: 20.0
                description: "... each step within this of the direction of the course's last `collar_fit_mm`:
                  a blade is a smooth curve, and the panicle's branches leave its course at larger angles"
                exclusiveMinimum: 0
                maximum: 90
              max_leaf_angle_deg:
                type: number
                default: 90.0
                description: a leaf angle above this (the blade's first stretch pointing back towards 
                  the stem base) is flagged `implausible_angle`
                exclusiveMinimum: 0
                maximum: 180
              tip_fragment_min_points:
                type: integer
                default: 5
                description: "a leaf is flagged `leaf_broken` (its tip, and so its length, may lie farther)
                  when the pieces dropped as strays within `fragment_gap_mm` past its tip hold `bridge_min_points`,
                  or this many points on the blade's course (within `trace_max_turn_deg` of the direction
                  of its last `collar_fit_mm`, or `link_mm` across it): the last centimetres of a thin tip
                  come out of multi-view stereo as a sparse strip. On the hand-built scenes such a strip of
                  11 points left a flag leaf 7 % short with no flag; stray points scattered round the blades
                  of the bench's clouds and the demo models are never on that course"
                minimum: 1
          panicle:
            type: object
            default: {}
            description: "the panicle: its branches, tip and base"
            additionalProperties: false
            properties:
              panicle_width_mm:
                type: number
                default: 10.0
                description: the axis this wide beyond the last leaf is the panicle
                exclusiveMinimum: 0
              min_panicle_branches:
                type: integer
                default: 2
                description: branches within collar_fit_mm that mark the panicle base
                minimum: 1
              min_panicle_branch_mm:
                type: number
                default: 30.0
                description: "... each of them at least this long: a primary branch of a rice panicle is several
                  centimetres, while multi-view stereo leaves short spurs along the peduncle (taken for the
                  panicle's first branches, they put its base 5–9 cm too high on demo captures D01 and D03;
                  D03's panicle length went from 27.5 to 21.7 cm, truth 20.3)"
                minimum: 0
              panicle_tip_percentile:
                type: number
                default: 99.0
                description: the panicle's tip is this percentile of its points' distances from its base
                  (an apical branch curving past the apex, or a stray point, does not set it)
                exclusiveMinimum: 0
                maximum: 100
              panicle_cover_percentile:
                type: number
                default: 90.0
                description: a leaf within the panicle's breadth (this percentile of its points' 
                  distances from the base-tip line) that hangs on past its tip ...
                exclusiveMinimum: 0
                maximum: 100
              panicle_cover_min_points:
                type: integer
                default: 20
                description: '... with this many points there may hide the tip (flag `panicle_tip_uncertain`)'
                minimum: 1
              panicle_base_cues_mm:
                type: number
                default: 15.0
                description: the panicle base is where the peduncle's colour changes to the panicle's; 
                  where its narrowing to the rachis is found too, farther than this from the colour 
                  change, the base is flagged `panicle_base_ambiguous` (on the simulated clouds and the 
                  demo the two agree within 4.3 mm; on a 70 % thinned demo cloud they were 37 mm apart, 
                  and the colour change 33 mm off)
                exclusiveMinimum: 0
              max_exsertion_mm:
                type: number
                default: 250.0
                description: "the flag leaf's collar farther than this below the panicle base (farther than
                  any panicle is exserted): the leaf found may be leaf 2, the flag leaf lost; the leaves are
                  flagged `leaf_numbering_uncertain`"
                exclusiveMinimum: 0
          nodes:
            type: object
            default: {}
            description: "the nodes below the panicle (the first internode's ends), by swelling and
              darkness, and the leaf sheaths that hide them"
            additionalProperties: false
            properties:
              node_window_mm:
                type: number
                default: 20.0
                description: stem on each side a node is compared with
                exclusiveMinimum: 0
              node_min_internode_mm:
                type: number
                default: 30.0
                description: nodes closer than this are one node
                exclusiveMinimum: 0
              node_band_mm:
                type: number
                default: 4.0
                description: width of a node band
                exclusiveMinimum: 0
              node_darkness:
                type: number
                default: 0.12
                description: a node is this much darker than the stem either side ...
                exclusiveMinimum: 0
                maximum: 1
              node_swelling:
                type: number
                default: 0.2
                description: "... or this much wider. A band both darker and wider (a node's ring) between
                  a collar and the next collar down is that leaf's node, before the colour change and the
                  widening are asked: on one run of demo captures D01 and D02, where the widening was ambiguous
                  and a culm tinted by the wall passed the colour test, the first internode went from −23
                  % and −20 % to +1.3 % and +0.1 %"
                exclusiveMinimum: 0
                maximum: 1
              max_sheath_mm:
                type: number
                default: 300.0
                description: 'the longest sheath: each node is sought this far below its collar, with two
                  `node_window_mm` of stem below that to compare with; node_1 farther below the flag collar
                  than this is flagged'
                exclusiveMinimum: 0
              sheath_min_widening:
                type: number
                default: 0.1
                description: where no colour change marks a node, the sheath's start is the split of the
                  stem below the collar into a narrower and a wider stretch (least absolute deviations 
                  over the whole stretch); the wider one is at least this much wider (relative), else 
                  the highest node band is taken, flagged `sheath_start_not_found`
                exclusiveMinimum: 0
              sheath_fit_margin:
                type: number
                default: 0.05
                description: when a split more than 2 × `node_window_mm` away from node 1's fits within 
                  this (relative cost) as well, the first internode is flagged `sheath_start_ambiguous` 
                  (a stem too noisy to say where the sheath starts; clean clouds give margins above 
                  0.15, the demo's stereo stems below 0.04)
                minimum: 0
              sheath_colour_contrast:
                type: number
                default: 1.5
                description: a node (and the panicle base) is where the stem's colour changes, when the 
                  two colours differ by this many times the points' spread about them (the median 
                  absolute residual of each chromaticity channel); otherwise the widening (the neck) is 
                  used. On the demo clouds the clear changes score 1.5 or more, D02's stem, which does 
                  not change colour, 1.23
                exclusiveMinimum: 0
              sheath_colour_sharpness:
                type: number
                default: 0.5
                description: "... and at least this share of the change happens within `node_window_mm` of
                  the node (a culm that yellows gradually along its length is no sheath's start)"
                minimum: 0
                maximum: 1
              bladeless_sheath_min_mm:
                type: number
                default: 40.0
                description: 'a leaf whose blade is lost (broken off, or not reconstructed) leaves its sheath.
                  One is sought between each node and the next collar down, and between the flag collar and
                  the panicle base: a stretch at least this long, `sheath_min_widening` wider than the stem
                  on both sides of it (each side at least `node_window_mm`). Found, it counts as a leaf, flagged
                  `blade_lost` (no length or angle), and the leaves below keep their numbers, flagged `renumbered_past_lost_blade`'
                exclusiveMinimum: 0
              bladeless_sheath_min_fit:
                type: number
                default: 0.5
                description: "... when one width for that stretch and one for the stem around it explain at
                  least this share of the variance of the stem's radius profile (bin medians). Sheaths whose
                  blade was taken out of simulated clouds score 0.79–0.94; the exposed stem between two leaves
                  less than 0.05 (3 demo models, 9 simulated clouds)"
                exclusiveMinimum: 0
                maximum: 1
              bladeless_sheath_doubt_fit:
                type: number
                default: 0.2
                description: "... a stretch explaining at least this share, but less than `bladeless_sheath_min_fit`,
                  may be such a sheath on a noisy stem: the leaves from there on (and node 1, when it lies
                  above the flag collar) are flagged `leaf_numbering_uncertain`, not renumbered. With the
                  stems' points scattered by 1.5–2 mm, lost blades' sheaths on simulated clouds fit 0.2–0.5,
                  and bare stretches of the demo models 0.2–0.3"
                exclusiveMinimum: 0
                maximum: 1
          slicing_check:
            type: object
            default: {}
            description: "every length and angle measured again with the skeleton's slices shifted,
              to flag values the slicing decided"
            additionalProperties: false
            properties:
              slicing_check_phases_mm:
                type: array
                default:
                  - 0.6
                  - 1.2
                  - 1.8
                  - 2.4
                items: {type: number, exclusiveMinimum: 0}
                description: "the skeleton is built again with its slices cut this much later (each between
                  0 and `slice_mm`; `[]`: the first slicing alone, no spread), and the organs and traits
                  found again on each: one reading per slicing, phase 0 included, all in `traits.json`'s
                  `qc.values_per_slicing_phase_mm`. Where a third of a slice decides a value, the cloud, not
                  the tiller, made it; several slicings show it, and their median does not hang on any one
                  of them. Costs one skeleton and organ search per phase. With an even number of phases the
                  slicings are odd in number, and the median is one of their readings"
              slicing_tolerance_rel:
                type: number
                default: 0.03
                description: "... each trait is the median of its readings, its `spread` their range; where
                  any reading lies farther than this from the median (lengths, relative; 3 %, the
                  tolerance the tiller lengths are held to), or no more than half the slicings give
                  one, it is flagged `slicing_unstable`"
                exclusiveMinimum: 0
              slicing_tolerance_deg:
                type: number
                default: 5.0
                description: "... and for angles, within this many degrees of the median (5°, the angles' tolerance)"
                exclusiveMinimum: 0

  # ---------------------------------------------------------------- grains
  grains:
    type: object
    default: {}
    description: 'the grain stage: structured-light scans of grains on a stage to the 25 traits per grain'
    additionalProperties: false
    properties:
      sphere_radius_mm:
        type: number
        exclusiveMinimum: 0
        default: 10.0
        description: "the reference sphere's radius (scans whose sheet species is `reference`); `validate_grains`
          reports its area and volume error"
      landrace_means:
        type: object
        default: {}
        additionalProperties: false
        description: "grain traits averaged per landrace (scans whose sheet row names a `landrace`) into
          `results/tables/grain_landrace_traits.tsv`, which join the GWAS as traits `grain_<trait>`
          beside the tiller traits (with `gwas.phenotypes.measured`); a batch whose scans name no
          landrace has no grain traits in the GWAS"
        properties:
          traits:
            type: array
            minItems: 1
            uniqueItems: true
            items: {type: string, pattern: "^[A-Za-z0-9_]+$"}
            default: [l_mm, w_mm, h_mm, V_mm3, S_mm2, l_w]
            description: "grain-table columns averaged (default: length, width, thickness, volume, surface
              area, length/width ratio); each is the GWAS trait `grain_<column>`"
          min_grains:
            type: integer
            minimum: 1
            default: 3
            description: "a landrace with fewer counted grains gets NA (no value), not a noisy mean; the
              table's `n_grains` says how many counted"
          fill:
            type: string
            enum: [filled, any]
            default: filled
            description: "which unflagged grains count: `filled` (labelled filled in the scan's labels
              file; an unfilled grain is thinner, one without a label could be either) or `any`
              (every unflagged grain, for scans without labels). Flagged grains never count"
      layout:
        type: object
        default: {}
        additionalProperties: false
        description: the scanner stage's grid of grain positions plus the single grain outside it
        properties:
          rows:
            type: integer
            minimum: 1
            default: 4
            description: grid rows (row 1 at the top seen from above) and columns (column 1 on the 
              left)
          columns:
            type: integer
            minimum: 1
            default: 6
            description: grid rows (row 1 at the top seen from above) and columns (column 1 on the 
              left)
          pitch_mm: {type: number, exclusiveMinimum: 0, default: 20.0, description: distance between
              neighbouring positions in mm}
          single_row:
            type: integer
            default: 0
            description: "where the single grain sits: row 0 is one pitch above row 1; one of the two
              must lie outside the grid"
          single_column:
            type: integer
            default: 1
            description: 'where the single grain sits: row 0 is one pitch above row 1; one of the two
              must lie outside the grid'
      measure:
        type: object
        default: {}
        additionalProperties: false
        description: segmentation of a scan into grains and completion of each grain's surface
        properties:
          min_scan_points: {type: integer, minimum: 1, default: 1000, description: "a scan with fewer
              points is refused (not a full merged cloud)"}
          voxel_mm: {type: number, exclusiveMinimum: 0, default: 0.15, description: "the cloud is thinned
              to one centroid per voxel of this side first"}
          outlier_neighbours: {type: integer, minimum: 1, default: 20, description: "statistical outlier
              removal: neighbours of each point"}
          outlier_std: {type: number, exclusiveMinimum: 0, default: 3.0, description: "... a point farther
              than this many SDs above its neighbours' mean distance is removed"}
          plane_distance_mm: {type: number, exclusiveMinimum: 0, default: 0.15, description: "RANSAC inlier
              distance of the stage plane (about 3 x the scanner's noise)"}
          plane_iterations: {type: integer, minimum: 1, default: 1000, description: "RANSAC iterations
              for the stage plane"}
          plane_min_fraction: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.2, 
              description: "a largest plane holding a smaller share of the thinned cloud is no stage:
              the scan is refused"}
          above_plane_mm: {type: number, exclusiveMinimum: 0, default: 0.25, description: "points this
              far above the plane belong to grains; below, to the stage (the gap is completed as hidden)"}
          cluster_eps_mm: {type: number, exclusiveMinimum: 0, default: 0.5, description: "raster cell
              (seen from above) whose 8-connected islands are the standing objects"}
          min_grain_points: {type: integer, minimum: 1, default: 200, description: "islands with fewer
              thinned points are stray points, not objects"}
          min_grain_height_mm: {type: number, exclusiveMinimum: 0, default: 1.0, description: "an object
              lower than this above the plane is not a grain (flag not_a_grain)"}
          max_grain_height_mm: {type: number, exclusiveMinimum: 0, default: 30.0, description: "... nor
              one taller than this"}
          max_grain_width_mm: {type: number, exclusiveMinimum: 0, default: 25.0, description: "... nor
              one wider than this seen from above"}
          match_tolerance_mm:
            type: number
            exclusiveMinimum: 0
            default: 9.0
            description: "an object farther than this from every fitted layout position matches none (extra
              object) (under half the pitch; touching grains stand up to ~9 mm off theirs)"
          merged_area_ratio: {type: number, exclusiveMinimum: 1, default: 1.45, description: "an island
              this many times the typical footprint holds round(ratio) touching grains, split apart"}
          edge_margin_mm: {type: number, minimum: 0, default: 0.5, description: "a grain this close to
              the scan's edge is cut by it (flag cut_by_edge, traits empty)"}
          fit_neighbours: {type: integer, minimum: 4, default: 20, description: "points in each surface
              vertex's robust local quadratic fit at the tips, three times as many elsewhere (fewer:
              sharper creases, more noise)"}
          smooth_passes: {type: integer, minimum: 0, default: 10, description: "Taubin smoothing passes
              of the surface's radii (noise would widen extents and add area)"}
          mesh_azimuth: {type: integer, minimum: 8, default: 96, description: "vertices around each ring
              of the completed surface"}
          mesh_polar: {type: integer, minimum: 4, default: 64, description: "rings from pole to pole of
              the completed surface (even: mirror-symmetric)"}
          min_coverage: {type: number, minimum: 0, maximum: 1, default: 0.8, description: "a grain whose
              visible part is seen over a smaller share of its surface is flagged low_coverage"}
          seed: {type: integer, minimum: 0, default: 1, description: "seed of RANSAC and of the split
              of touching grains"}

  # ---------------------------------------------------------------- validation
  validation:
    type: object
    default: {}
    description: comparison of measured values with the demo truth or the sheet's manual values
    additionalProperties: false
    properties:
      truth_root:
        type: string
        default: resources/demo/captures
        description: ground truth of simulated captures; read only by validation
      against_truth:
        type: boolean
        default: true
        description: the one switch for every comparison with simulated truth (rules/evaluate.smk)
          where it exists (demo captures and scans) - camera centres, scale, tiller traits against
          `{truth_root}/{sample}/truth/`, grain traits against the demo scan's truth; the sheets'
          manual measurements (`manual_tiller_length_cm`, a grain scan's `manual` file) are
          compared whenever given

  # ---------------------------------------------------------------- gwas
  gwas:
    type: object
    default: {}
    description: GEMMA 0.98.5 does the statistics (`gemma -gk 1` once, `gemma -lmm` per trait in SNP
      chunks); cereal3d prepares its inputs, passes every filter explicitly and checks its outputs 
      (see `cereal3d/gwas/gemma.py`). Where cereal3d's defaults differ from GEMMA's (3 PCs, ±3 SD 
      outliers, MAF 0.05, kinship over all genotyped landraces) the rows below say so, and each 
      rule's log prints the setting it used. SNPs without a position (chromosome 0, or position 0 or
      −9 in the `.bim`) are tested and counted (`snps_without_position` in the summary, the QC log) 
      but join no locus and are not drawn on the Manhattan plot.
    additionalProperties: false
    properties:
      genotypes:
        type: [string, "null"]
        default: resources/demo/population/genotypes
        description: PLINK prefix (`.bed/.bim/.fam`); landrace IDs are the `.fam` IIDs; `null` for a
          batch without GWAS (no gwas rules)
      annotation:
        type: string
        default: resources/demo/population/genes.gff3
        description: GFF3 whose `gene` features are the candidate genes (`chr01`/`Chr1`/`1` all 
          match PLINK chromosome 1)
      known_genes:
        type: [string, "null"]
        default: resources/demo/population/known_genes.tsv
        description: optional TSV (`gene_id`, `symbol`, ...) of genes to mark among the candidates; 
          `null` for none
      gemma: {type: string, default: gemma, description: GEMMA 0.98.5 executable}
      traits:
        type: array
        default:
          - flag_leaf_length_cm
          - panicle_length_cm
          - first_internode_length_cm
          - stem_length_cm
          - flag_leaf_angle_deg
          - second_leaf_angle_deg
          - third_leaf_angle_deg
          - null_trait
        minItems: 1
        uniqueItems: true
        items: {type: string, pattern: "^[A-Za-z0-9_]+$"}
        description: traits analysed, one LMM job each (`null_trait` is the demo's calibration 
          check)
      maf:
        type: number
        exclusiveMinimum: 0
        maximum: 0.5
        default: 0.05
        description: >-
          keep SNPs with minor-allele frequency >= this, in the QC rule and as GEMMA's -maf
          (the paper's MAF > 0.05; GEMMA's own default is 0.01)
      max_missing:
        type: number
        minimum: 0
        maximum: 1
        default: 0.05
        description: SNPs may miss at most this share of calls (QC rule and GEMMA's `-miss`, whose 
          default is also 0.05)
      phenotypes:
        type: object
        default: {}
        description: 'the phenotype table GEMMA reads: which traits, which sources, outliers'
        additionalProperties: false
        properties:
          measured:
            type: boolean
            default: true
            description: 'use the measured tables: `results/tables/tiller_traits.tsv` (mean per landrace over
              its captures) and, where grain scans name landraces, `results/tables/grain_landrace_traits.tsv`
              (`grains.landrace_means`); `false`: the external table alone'
          external:
            type: [string, "null"]
            default: resources/demo/population/phenotypes.tsv
            description: optional per-landrace table (`landrace` + trait columns); `null` for none
            or null:
          precedence:
            type: string
            enum: [measured, external]
            default: measured
            description: 'for a landrace in both: `measured` values replace external ones, or `external`
              wins'
          missing_values:
            type: array
            items: {type: string}
            default: ["NA", "NaN", "-9"]
            description: >-
              cell values meaning missing (besides empty cells): text codes in any case, numeric codes
              compared as numbers (`-9` also matches `-9.0`, `-9e0`); any other non-number is an error
              naming file, line and column
          physical_ranges:
            type: object
            additionalProperties:
              type: array
              minItems: 2
              maxItems: 2
              items: {type: [number, "null"]}
            default: {cm: [0, null], mm: [0, null], deg: [0, 180]}
            description: >-
              `[low, high]` (`null`: unbounded) that a trait's values must lie in, by the unit suffix
              of its name (`flag_leaf_angle_deg` → `deg`); a value outside is an error naming file, line
              and column; traits without a listed suffix are not checked
          drop_flagged:
            type: boolean
            default: true
            description: drop measured values whose `<trait>_flags` is not empty
          outliers:
            type: object
            additionalProperties: false
            default: {method: sd, threshold: 3}
            description: >-
              per trait, values beyond mean +- threshold SD (sd) or median +- threshold robust SD
              (mad) are dropped and listed; none keeps all (GEMMA itself drops no outlier)
            properties:
              method: {type: string, enum: [none, sd, mad], default: sd}
              threshold: {type: number, exclusiveMinimum: 0, default: 3}
      lmm:
        type: object
        default: {}
        description: GEMMA's univariate linear mixed model
        additionalProperties: false
        properties:
          test:
            type: string
            enum: [wald, lrt, score]
            default: wald
            description: "GEMMA's test: `wald` (`-lmm 1`), `lrt` (2) or `score` (3)"
          n_pcs:
            type: integer
            minimum: 0
            default: 3
            description: >-
              top kinship eigenvectors as covariates with an intercept (Q + K model); 0 = intercept and
              kinship alone, GEMMA's default. With four subpopulations, 3 PCs keep λGC near 1 on the demo.
              The kinship itself is computed over every genotyped landrace (GEMMA's `-gk` alone would
              use only those with a phenotype), once for all traits
          min_individuals:
            type: integer
            minimum: 10
            default: 30
            description: >-
              a trait with fewer genotyped landraces with a value, or with no variance, is skipped before
              GEMMA: `status` `skipped` and its `reason` in `results/tables/gwas_summary.tsv` and the
              logs, no per-trait outputs; the other traits go on
          snp_chunks:
            type: integer
            minimum: 1
            default: 2
            description: >-
              each trait's SNPs are cut into this many contiguous chunks, one GEMMA job each, so
              that the jobs fill the cores; GEMMA tests each SNP on its own, so the p-values are
              those of one run over all SNPs (set it to about the cores you run on, or more on a
              cluster; above 1 every SNP ID must be unique)
      significance:
        type: object
        default: {}
        description: the significance lines of the Manhattan plot and the lead-SNP threshold
        additionalProperties: false
        properties:
          bonferroni_alpha:
            type: number
            exclusiveMinimum: 0
            maximum: 1
            default: 0.05
            description: Bonferroni line at alpha / number of SNPs tested
          suggestive_log10p: {type: number, exclusiveMinimum: 0, default: 5, description: suggestive
              line (-log10 p)}
      clump:
        type: object
        default: {}
        description: grouping significant SNPs into loci around lead SNPs
        additionalProperties: false
        properties:
          threshold:
            type: string
            enum: [bonferroni, suggestive]
            default: bonferroni
            description: leads come from SNPs above `bonferroni` or `suggestive`
          window_kb:
            type: number
            exclusiveMinimum: 0
            default: 200
            description: a locus is lead ± this; candidate genes overlap that window

  # ---------------------------------------------------------------- classify
  classify:
    type: object
    default: {}
    additionalProperties: false
    description: grain classification from the grain traits (grain_classify, grain_predict)
    properties:
      enabled:
        type: boolean
        default: true
        description: add the classification outputs to `all` when the batch has grain scans (the
          grains stage writes `classify.table`)
      table:
        type: string
        default: results/tables/grain_traits.tsv
        description: 'the grain-traits table: one row per grain with `scan`, labels, `flags` and the traits'
      traits:
        type: [array, "null"]
        minItems: 1
        uniqueItems: true
        items: {type: string}
        default:
        description: "trait columns the models learn from, in order; `null`: the grains stage's 25 traits
          (`cereal3d.grains.traits.TRAIT_COLUMNS`, `l_mm` ... `c_xy`); a saved model refuses another list"
      exclude_flagged:
        type: boolean
        default: true
        description: grains with a non-empty `flags` cell are left out of training and CV (and of 
          the trait figures)
      tasks:
        type: object
        default:
          filled:
            label: filled
            kind: binary
            positive: unfilled
            where:
              species:
                - rice
          subspecies:
            label: subspecies
            kind: binary
            positive: japonica
            where:
              species:
                - rice
          variety:
            label: variety
            kind: multiclass
            positive: null
            where:
              species:
                - rice
            when_few_scans: plain
        minProperties: 1
        description: "classification tasks by name (default: filled, subspecies, variety), each with
          `label` (the table column holding the class), `kind` (binary, multiclass), `positive` (a
          binary task's positive class), `where` (column -> allowed values: the grains that count)
          and `when_few_scans` (default refuse). Folds are grouped by scan, which needs every class
          on at least 3 scans (2 with the paper preset alone); where a class has fewer, `refuse`
          stops with an error naming it and `plain` runs plain stratified folds instead, every row of
          cv_metrics.tsv flagged `not_grouped: <why>`, a warning logged. The variety task says
          `plain` because the demo has one plate per variety"
        additionalProperties:
          type: object
          additionalProperties: false
          required: [label, kind, positive, where]
          properties:
            label: {type: string, description: the table column holding the class}
            kind: {type: string, enum: [binary, multiclass]}
            positive: {type: [string, "null"], description: "a binary task's positive class (F1, AUC)"}
            where:
              type: object
              description: "column -> allowed values: the grains that count"
              additionalProperties: {type: array, items: {type: string}, minItems: 1}
            when_few_scans:
              type: string
              enum: [refuse, plain]
              default: refuse
              description: "when a class lies on too few scans for folds grouped by scan (or the task
                has fewer scans than folds): `refuse` (an error naming the class), or `plain`:
                stratified folds not grouped by scan, for every preset and the inner folds too, with
                every row of cv_metrics.tsv flagged `not_grouped: <why>`, a warning in the log and
                the figures' titles saying so. With one plate per class, class and plate cannot be
                told apart, so such figures may hold plate effects (an upper bound); a batch with
                enough plates per class is grouped whatever this says"
      folds:
        type: integer
        minimum: 2
        default: 10
        description: stratified folds grouped by scan; needs as many scans and at least this many 
          grains per class
      inner_folds:
        type: integer
        minimum: 2
        default: 3
        description: the tuned preset's grouped inner folds; every class must then lie on at least 3
          scans (2 with the paper preset alone)
      seed:
        type: integer
        minimum: 0
        default: 20261221
        description: 'one seed for the folds, the shuffles and every model: the same seed gives the same
          files'
      controls:
        type: array
        uniqueItems: true
        items: {type: string, enum: [plain, shuffled]}
        default: [plain]
        description: 'the paper preset again on `plain` stratified folds (not grouped: shows what grouping
          changes) and/or with labels `shuffled` across grains (must come out at chance)'
      permutation_repeats:
        type: integer
        minimum: 0
        default: 3
        description: 'shuffles per trait and test fold for permutation importance (0: none)'
      models:
        type: array
        description: '`cart`, `rf`, `svm`, `nb`, `mlp`, `xgboost`'
        minItems: 1
        uniqueItems: true
        items: {type: string, enum: [cart, rf, svm, nb, mlp, xgboost]}
        default: [cart, rf, svm, nb, mlp, xgboost]
      presets:
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: string, enum: [paper, tuned]}
        default: [paper, tuned]
        description: "paper: the paper's settings; tuned: grid search inside each training fold"
      paper:
        type: object
        default: {}
        additionalProperties: false
        description: the paper's settings, as scikit-learn / XGBoost parameters
        properties:
          cart:
            type: object
            description: 'CART (scikit-learn DecisionTreeClassifier) parameters: entropy, depth 4, random
              splitter'
            additionalProperties: false
            default: {criterion: entropy, max_depth: 4, splitter: random}
            properties:
              criterion: {type: string, enum: [gini, entropy, log_loss]}
              max_depth: {type: [integer, "null"], minimum: 1}
              splitter: {type: string, enum: [best, random]}
              min_samples_leaf: {type: integer, minimum: 1}
          rf:
            type: object
            description: 'random forest (RandomForestClassifier) parameters: 24 trees of depth 2, gini'
            additionalProperties: false
            default: {n_estimators: 24, max_depth: 2, criterion: gini}
            properties:
              n_estimators: {type: integer, minimum: 1}
              max_depth: {type: [integer, "null"], minimum: 1}
              criterion: {type: string, enum: [gini, entropy, log_loss]}
          svm:
            type: object
            description: 'SVM (SVC on standardised traits) parameters: RBF kernel, C = 6'
            additionalProperties: false
            default: {kernel: rbf, C: 6.0}
            properties:
              kernel: {type: string, enum: [rbf, linear, poly, sigmoid]}
              C: {type: number, exclusiveMinimum: 0}
              gamma: {type: [string, number]}
          nb:
            type: object
            description: 'Gaussian naive Bayes (GaussianNB) parameters: the paper used the defaults'
            additionalProperties: false
            default: {}
            properties:
              var_smoothing:
                type: number
                default: 1.0e-9
                description: share of the largest trait variance added to every variance 
                  (scikit-learn's default)
                exclusiveMinimum: 0
          mlp:
            type: object
            description: "MLP (MLPClassifier on standardised traits) parameters: layers (100, 50), 2,000
              iterations, learning rate 0.0003237; tol is not the paper's (it stops training whose loss
              no longer improves)"
            additionalProperties: false
            default: {hidden_layer_sizes: [100, 50], max_iter: 2000, learning_rate_init: 0.0003237, 
                tol: 0.001}
            properties:
              hidden_layer_sizes: {type: array, items: {type: integer, minimum: 1}, minItems: 1}
              max_iter: {type: integer, minimum: 1}
              learning_rate_init: {type: number, exclusiveMinimum: 0}
              tol: {type: number, exclusiveMinimum: 0, description: "training stops when the loss improves
                  by less than this for 10 epochs"}
              early_stopping: {type: boolean}
              alpha: {type: number, minimum: 0}
          xgboost:
            type: object
            description: 'XGBoost (XGBClassifier) parameters: 20 trees of depth 5, learning rate 0.3;
              logistic (binary) or softprob (multi-class) loss from the task'
            additionalProperties: false
            default: {n_estimators: 20, max_depth: 5, learning_rate: 0.3}
            properties:
              n_estimators: {type: integer, minimum: 1}
              max_depth: {type: integer, minimum: 1}
              learning_rate: {type: number, exclusiveMinimum: 0}
      grids:
        type: object
        additionalProperties: false
        required: [cart, rf, svm, nb, mlp, xgboost]
        description: "the tuned preset: per model, parameter -> values tried (a parameter not named keeps
          its paper value; a parameter with one value is a setting of the tuned preset alone). The
          defaults try 17 candidates in all (CART 6, SVM 3, the others 2), each on the inner folds
          of every training fold, small enough for all six models, three tasks and both presets on
          2,000 grains in under 2 minutes on 2 cores (bench/classify.py). The tuned MLP stops when
          its training loss has improved by less than 0.01 for 10 epochs (`tol` [0.01]; the paper
          preset keeps 0.001), which ends a fit on 2,000 grains in 15 to 30 epochs instead of 50 to
          230 at the same accuracy. Early stopping on held-out grains (`early_stopping`) was as
          fast there but lost 15 points on the demo's variety task, whose 24 held-out grains are
          too few to say when to stop"
        default:
          cart: {max_depth: [3, 5, 8], min_samples_leaf: [1, 10]}
          rf: {max_depth: [4, 8]}
          svm: {C: [1.0, 6.0, 30.0]}
          nb: {var_smoothing: [1.0e-9, 1.0e-6]}
          mlp: {learning_rate_init: [0.001, 0.01], tol: [0.01]}
          xgboost: {max_depth: [2, 5]}
        properties:
          cart: {$ref: "#/$defs/grid"}
          rf: {$ref: "#/$defs/grid"}
          svm: {$ref: "#/$defs/grid"}
          nb: {$ref: "#/$defs/grid"}
          mlp: {$ref: "#/$defs/grid"}
          xgboost: {$ref: "#/$defs/grid"}
      figure_traits:
        type: array
        minItems: 1
        items: {type: string}
        default: [l_mm, w_mm, h_mm, V_mm3, S_mm2, l_w]
        description: traits shown filled vs unfilled per variety (Fig. 15)
      predict:
        type: object
        default: {}
        description: labelling the grains of new scans with the saved models (grain_predict)
        additionalProperties: false
        properties:
          enabled: {type: boolean, default: false, description: label the grains of predict.scans 
              with saved models}
          table: {type: string, default: results/tables/grain_traits.tsv, description: the table 
              holding the grains to label}
          scans:
            type: array
            items: {type: string}
            default: []
            description: "the scans whose grains are labelled (`[]`: every scan of the table); a scan
              not in the table is an error"
          tasks:
            type: array
            description: one `predictions.tsv` per task
            items: {type: string}
            minItems: 1
            default: [filled, subspecies, variety]
          model:
            type: string
            description: 'the saved model used: `p_<class>` probability columns (`score_<class>` decision
              scores for the SVM)'
            enum: [cart, rf, svm, nb, mlp, xgboost]
            default: xgboost
          preset:
            type: string
            description: 'the saved model used: `p_<class>` probability columns (`score_<class>` decision
              scores for the SVM)'
            enum: [paper, tuned]
            default: tuned

$defs:
  grid:
    type: object
    description: parameter -> values tried by the grid search
    additionalProperties: {type: array, minItems: 1}
