$schema: "https://json-schema.org/draft/2020-12/schema"
description: cereal3d workflow configuration (config/config.yaml). Every key is documented in config/README.md.
type: object
additionalProperties: false
required: [samples, grain_scans, demo, ingest, sfm, dense, scale, tiller, grains, validation, gwas,
           classify]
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
    additionalProperties: false
    required: [enabled, outdir, seed, population, capture, grains]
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
        required: [n_landraces, n_snps, subpopulation_fractions, admixed_fraction, fst, ld_block_kb,
                   founders_per_block, patterns_per_block, ld_shared_fraction, clusters_per_subpopulation, cluster_concentration,
                   heterozygous_block_rate, genotype_error_rate, missing_rate, maf_min, qtl_min_maf,
                   qtl_max_structure_r2, qtl_min_distance_mb, polygenic_n_snps,
                   polygenic_variance_fraction, phenotype_missing_fraction, intergenic_gap_kb,
                   gene_length_kb, n_known_genes_elsewhere, traits]
        properties:
          n_landraces: {type: integer, minimum: 10}
          n_snps: {type: integer, minimum: 100}
          subpopulation_fractions:
            type: object
            minProperties: 1
            additionalProperties: {type: number, exclusiveMinimum: 0}
          admixed_fraction: {type: number, minimum: 0, maximum: 1}
          fst: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
          ld_block_kb: {type: number, exclusiveMinimum: 0}
          founders_per_block: {type: integer, minimum: 2}
          patterns_per_block: {type: integer, minimum: 1}
          ld_shared_fraction: {type: number, minimum: 0, maximum: 1}
          clusters_per_subpopulation: {type: integer, minimum: 1}
          cluster_concentration: {type: number, exclusiveMinimum: 0}
          heterozygous_block_rate: {type: number, minimum: 0, maximum: 1}
          genotype_error_rate: {type: number, minimum: 0, maximum: 1}
          missing_rate: {type: number, minimum: 0, exclusiveMaximum: 1}
          maf_min: {type: number, minimum: 0, exclusiveMaximum: 0.5}
          qtl_min_maf: {type: number, minimum: 0, maximum: 0.5}
          qtl_max_structure_r2: {type: number, exclusiveMinimum: 0, maximum: 1}
          qtl_min_distance_mb: {type: number, minimum: 0}
          polygenic_n_snps: {type: integer, minimum: 1}
          polygenic_variance_fraction: {type: number, minimum: 0, exclusiveMaximum: 1}
          phenotype_missing_fraction: {type: number, minimum: 0, exclusiveMaximum: 1}
          intergenic_gap_kb: {type: number, exclusiveMinimum: 0}
          gene_length_kb:
            type: array
            items: {type: number, exclusiveMinimum: 0}
            minItems: 2
            maxItems: 2
          n_known_genes_elsewhere: {type: integer, minimum: 0}
          traits:
            type: object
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
        additionalProperties: false
        required: [n_images, phone, path, rig, render, depth_camera, depth_model, video, tiller]
        properties:
          n_images: {type: integer, minimum: 8, description: phone photos per demo capture}
          phone:
            type: object
            additionalProperties: false
            required: [image_size, focal_length_35mm, focal_length_mm, make, model, jpeg_quality]
            properties:
              image_size: &image_size_4_3 {type: array, items: {type: integer, minimum: 16}, minItems: 2, maxItems: 2, description: "width, height in px; 4:3 either way"}
              focal_length_35mm: {type: number, exclusiveMinimum: 0}
              focal_length_mm: {type: number, exclusiveMinimum: 0}
              make: {type: string, minLength: 1}
              model: {type: string, minLength: 1}
              jpeg_quality: {type: integer, minimum: 50, maximum: 100}
          path:
            type: object
            additionalProperties: false
            required: [sweep_deg, full_fraction, stem_fraction, full_distance_margin, stem_distance_mm,
                       panicle_distance_mm, jitter_deg]
            properties:
              sweep_deg: {type: number, minimum: 10, maximum: 180}
              full_fraction: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
              stem_fraction: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
              full_distance_margin: {type: number, minimum: 1}
              stem_distance_mm: {type: number, minimum: 100}
              panicle_distance_mm: {type: number, minimum: 100}
              jitter_deg: {type: number, minimum: 0}
          rig:
            type: object
            additionalProperties: false
            required: [wall_width_mm, marker_mm, marker_pitch_mm, texels_per_marker, tiller_wall_distance_mm,
                       panicle_floor_clearance_mm, leaf_plane_jitter_deg,
                       min_wall_clearance_mm]
            properties:
              wall_width_mm: {type: number, minimum: 500}
              marker_mm: {type: number, exclusiveMinimum: 0}
              marker_pitch_mm: {type: number, exclusiveMinimum: 0}
              texels_per_marker: {type: integer, minimum: 16}
              tiller_wall_distance_mm: &range_positive {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 2, maxItems: 2}
              panicle_floor_clearance_mm: {type: number, minimum: 0}
              leaf_plane_jitter_deg: {type: number, minimum: 0, maximum: 90}
              min_wall_clearance_mm: {type: number, minimum: 0}
          render:
            type: object
            additionalProperties: false
            required: [supersampling, depth_edge_fraction, blur_px, read_noise_dn, shot_noise_dn, exposure_jitter,
                       white_balance_jitter]
            properties:
              supersampling: {type: integer, minimum: 1, maximum: 8}
              depth_edge_fraction: {type: number, exclusiveMinimum: 0}
              blur_px: {type: number, minimum: 0}
              read_noise_dn: {type: number, minimum: 0}
              shot_noise_dn: {type: number, minimum: 0}
              exposure_jitter: {type: number, minimum: 0, maximum: 0.5}
              white_balance_jitter: {type: number, minimum: 0, maximum: 0.5}
          depth_camera:
            type: object
            additionalProperties: false
            required: [n_frames, width, height, fx, fy, cx, cy, distance_margin, spread_deg, jpeg_quality]
            properties:
              n_frames: {type: integer, minimum: 1}
              width: {type: integer, minimum: 16}
              height: {type: integer, minimum: 16}
              fx: {type: number, exclusiveMinimum: 0}
              fy: {type: number, exclusiveMinimum: 0}
              cx: {type: number}
              cy: {type: number}
              distance_margin: {type: number, minimum: 1}
              spread_deg: {type: number, minimum: 0, maximum: 120}
              jpeg_quality: {type: integer, minimum: 50, maximum: 100}
          depth_model:
            type: object
            additionalProperties: false
            required: [min_range_mm, max_range_mm, noise_mm_at_1m, noise_exponent, bias_mm, bias_fraction,
                       edge_jump_fraction, edge_band_px, flying_pixel_fraction, dropout_fraction]
            properties:
              min_range_mm: {type: number, minimum: 0}
              max_range_mm: {type: number, exclusiveMinimum: 0, maximum: 65535}
              noise_mm_at_1m: {type: number, minimum: 0}
              noise_exponent: {type: number, minimum: 0}
              bias_mm: {type: number}
              bias_fraction: {type: number, minimum: -0.5, maximum: 0.5}
              edge_jump_fraction: {type: number, exclusiveMinimum: 0}
              edge_band_px: {type: integer, minimum: 0}
              flying_pixel_fraction: {type: number, minimum: 0, maximum: 1}
              dropout_fraction: {type: number, minimum: 0, maximum: 1}
          video:
            type: object
            additionalProperties: false
            required: [enabled, n_frames, fps, image_size]
            properties:
              enabled: {type: boolean}
              n_frames: {type: integer, minimum: 2}
              fps: {type: number, exclusiveMinimum: 0}
              image_size: *image_size_4_3
          tiller:
            type: object
            additionalProperties: false
            required: [n_nodes, internode_decay, stem_diameter_mm, node_swelling, node_bend_deg, sheath_fraction,
                       blade_width_mm, lower_leaf_length_ratio, blade_straight_mm, blade_droop_deg, blade_twist_deg,
                       panicle_curvature_deg, primary_branches, spikelets_per_branch, spikelet_size_mm]
            properties:
              n_nodes: {type: integer, minimum: 3, description: "leaves sit at nodes 1-3, so at least 3"}
              internode_decay: {type: number, exclusiveMinimum: 0, maximum: 1}
              stem_diameter_mm: *range_positive
              node_swelling: {type: number, minimum: 1}
              node_bend_deg: {type: number, minimum: 0, maximum: 30}
              sheath_fraction: &range_fraction {type: array, items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}, minItems: 2, maxItems: 2}
              blade_width_mm: *range_positive
              lower_leaf_length_ratio: *range_positive
              blade_straight_mm: {type: number, exclusiveMinimum: 0}
              blade_droop_deg: &range_number {type: array, items: {type: number}, minItems: 2, maxItems: 2}
              blade_twist_deg: *range_number
              panicle_curvature_deg: *range_number
              primary_branches: {type: array, items: {type: integer, minimum: 1}, minItems: 2, maxItems: 2}
              spikelets_per_branch: {type: array, items: {type: integer, minimum: 1}, minItems: 2, maxItems: 2}
              spikelet_size_mm:
                type: array
                items: {type: number, exclusiveMinimum: 0}
                minItems: 3
                maxItems: 3

      grains:
        type: object
        additionalProperties: false
        description: the demo batch of grain scans (cereal3d/simulate/grain_batch.py)
        required: [plates_per_variety, size_correlation, varieties, unfilled, scanner, fixture, touching, sphere]
        properties:
          plates_per_variety: {type: integer, minimum: 1, default: 1, description: scans (plates of 25 grains) per variety}
          size_correlation: {type: number, minimum: 0, maximum: 1, default: 0.6, description: "correlation of a grain's length, width and thickness within its variety (a bigger grain is bigger every way)"}
          varieties:
            type: object
            minProperties: 1
            description: "the demo's varieties by name (default: ten rice varieties R01-R10, wheat W01, maize M01)"
            additionalProperties:
              type: object
              additionalProperties: false
              required: [species, subspecies, unfilled_fraction, length_mm, width_mm, thickness_mm, tip_exponent, squareness, shape]
              properties:
                species: {type: string, minLength: 1, description: rice, wheat, maize ...}
                subspecies: {type: [string, "null"], description: "indica or japonica for rice; null otherwise"}
                unfilled_fraction: {type: number, minimum: 0, maximum: 1, description: share of unfilled grains}
                length_mm: &mean_sd {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 2, maxItems: 2, description: "[mean, sd] over the variety's filled grains"}
                width_mm: *mean_sd
                thickness_mm: *mean_sd
                tip_exponent: {type: number, exclusiveMinimum: 0, maximum: 2, description: "section size = sin(phi)^this along the length (below 1: blunt tips)"}
                squareness: {type: number, minimum: 1, description: "superellipse exponent of the cross sections (2: ellipse)"}
                shape:
                  type: object
                  additionalProperties: false
                  description: "further GrainShape features shared by the variety's grains, each absent (0) unless given"
                  dependentRequired: {crease_depth: [crease_width_rad]}
                  properties:
                    taper: {type: number, minimum: -0.5, maximum: 0.5, description: "one end fuller than the other"}
                    wedge: {type: number, minimum: 0, maximum: 0.9, description: "thickness falls towards the tip (maize)"}
                    crease_depth: {type: number, minimum: 0, maximum: 0.8, description: "wheat crease depth, fraction of the half thickness"}
                    crease_width_rad: {type: number, exclusiveMinimum: 0, description: crease width around the section (Gaussian sigma)}
          unfilled:
            type: object
            additionalProperties: false
            description: an unfilled grain against a filled one of its variety, ranges drawn per grain
            required: [thickness_factor, width_factor, dent_depth, dent_position, dent_length, dent_width_rad]
            properties:
              thickness_factor: {<<: *range_positive, default: [0.70, 0.92], description: thickness x this}
              width_factor: {<<: *range_positive, default: [0.93, 1.0], description: width x this}
              dent_depth: {<<: *range_positive, default: [0.25, 0.5], description: "dent depth, fraction of the half thickness"}
              dent_length: {<<: *range_positive, default: [0.2, 0.5], description: "dent extent along the grain, fraction of the half length (long: a flattened side)"}
              dent_position: {type: array, items: {type: number, minimum: -1, maximum: 1}, minItems: 2, maxItems: 2, default: [-0.4, 0.4], description: "dent centre along the grain, fraction of the half length from its middle"}
              dent_width_rad: {type: number, exclusiveMinimum: 0, default: 0.5, description: "dent extent around the grain's section (Gaussian sigma)"}
          scanner:
            type: object
            additionalProperties: false
            required: [point_spacing_mm, noise_mm, n_views, elevation_deg, registration_error_mm, registration_error_deg,
                       outlier_fraction, field_margin_mm]
            properties:
              point_spacing_mm: {type: number, exclusiveMinimum: 0, default: 0.17, description: "the merged cloud's point spacing (and each view's ray spacing)"}
              noise_mm: {type: number, minimum: 0, default: 0.05, description: "sd of each point's distance from the true surface (along its normal)"}
              n_views: {type: integer, minimum: 1, default: 8, description: "turntable positions, 360 / n_views apart"}
              elevation_deg: {type: number, exclusiveMinimum: 0, maximum: 90, default: 45.0, description: the scanner looks down at this elevation}
              registration_error_mm: {type: number, minimum: 0, default: 0.02, description: sd of each view's shift when views are merged}
              registration_error_deg: {type: number, minimum: 0, default: 0.01, description: sd of each view's rotation when views are merged}
              outlier_fraction: {type: number, minimum: 0, maximum: 0.1, default: 0.001, description: "stray and flung points, share of the cloud"}
              field_margin_mm: {type: number, minimum: 0, default: 8.0, description: the plate is scanned this far beyond the outermost objects}
          fixture:
            type: object
            additionalProperties: false
            required: [hidden_depth_mm, holder_height_mm, holder_margin_mm, holder_slope_mm, tilt_max_deg]
            properties:
              hidden_depth_mm: {<<: *range_positive, default: [0.6, 1.2], description: "each grain's bottom is hidden this deep in its holder (drawn per grain)"}
              holder_height_mm: {type: number, exclusiveMinimum: 0, default: 1.5, description: plasticine mound height over the plate}
              holder_margin_mm: {type: number, minimum: 0, default: 0.4, description: "the mound's flat top reaches this far beyond the grain"}
              holder_slope_mm: {type: number, exclusiveMinimum: 0, default: 2.0, description: then falls to the plate over this distance}
              tilt_max_deg: {type: number, minimum: 0, maximum: 30, default: 4.0, description: grains stand tilted by up to this from vertical}
          touching:
            type: object
            additionalProperties: false
            required: [enabled, variety, pairs, gap_mm]
            description: one extra plate where pairs of grains touch
            properties:
              enabled: {type: boolean, default: true, description: write the touching plate}
              variety: {type: string, default: R03, description: its variety (one of varieties)}
              pairs:
                type: array
                default: [[8, 9], [17, 16]]
                description: "[moved, neighbour] positions: the first grain is moved until it touches the second"
                items: {type: array, items: {type: integer, minimum: 1}, minItems: 2, maxItems: 2}
              gap_mm: {type: number, minimum: 0, default: 0.02, description: surface gap left between them}
          sphere:
            type: object
            additionalProperties: false
            required: [enabled, radius_mm, ring_inner_radius_mm, ring_height_mm, ring_wall_mm]
            description: the reference sphere in a ring holder (layout single)
            properties:
              enabled: {type: boolean, default: true, description: write the sphere scan}
              radius_mm: {type: number, exclusiveMinimum: 0, default: 10.0, description: sphere radius}
              ring_inner_radius_mm: {type: number, exclusiveMinimum: 0, default: 6.0, description: "the sphere rests on the ring's inner edge (10 and 6: 2 mm hidden)"}
              ring_height_mm: {type: number, exclusiveMinimum: 0, default: 4.0, description: ring height over the plate}
              ring_wall_mm: {type: number, exclusiveMinimum: 0, default: 3.0, description: ring wall thickness}

  # ---------------------------------------------------------------- ingest
  ingest:
    type: object
    additionalProperties: false
    required: [min_images, min_side_px, sharpness_max_side_px, blur_relative_min,
               depth_min_valid_fraction, depth_range_mm, max_image_pixels, jpeg_quality, video]
    properties:
      min_images: {type: integer, minimum: 3}
      min_side_px: {type: integer, minimum: 16}
      sharpness_max_side_px: {type: integer, minimum: 64}
      blur_relative_min: {type: number, minimum: 0, maximum: 1}
      depth_min_valid_fraction: {type: number, minimum: 0, maximum: 1}
      depth_range_mm:
        type: object
        additionalProperties: false
        required: [min, max]
        description: >-
          the depth sensor's working range; a depth frame whose median valid depth lies outside it
          is rejected (implausible_depth), since depth in other units than mm gives a wrong scale
        default: {min: 250, max: 3860}
        properties:
          min: {type: number, exclusiveMinimum: 0, default: 250,
                description: "nearest plausible median depth, mm (Azure Kinect WFOV: 250)"}
          max: {type: number, exclusiveMinimum: 0, default: 3860,
                description: "farthest plausible median depth, mm (Azure Kinect NFOV unbinned: 3860)"}
      max_image_pixels:
        type: integer
        minimum: 1000000
        default: 200000000
        description: >-
          an image with more pixels (read from its header, before decoding) is rejected
          (too_large): a decompression bomb or not a photo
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
               phone_camera_model, depth_camera_intrinsics, phone_intrinsics,
               min_registered_fraction, seed,
               deterministic_mapping, final_ba_cauchy_scale_px]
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
      phone_intrinsics:
        type: string
        enum: [fixed, prior]
        default: fixed
        description: >-
          how a sample's phone calibration.json (the sheet's calibration column) is used: fixed
          (held constant in bundle adjustment) or prior (the start value, refined); samples
          without one start from the EXIF focal length with sfm.phone_camera_model
      min_registered_fraction: {type: number, exclusiveMinimum: 0, maximum: 1}
      seed: {type: integer, minimum: 0}
      deterministic_mapping: {type: boolean}
      final_ba_cauchy_scale_px: {type: number, minimum: 0}

  # ---------------------------------------------------------------- dense
  dense:
    type: object
    additionalProperties: false
    required: [backend, colmap, cpu]
    properties:
      backend: {type: string, enum: [auto, colmap, cpu]}
      colmap:
        type: object
        additionalProperties: false
        required: [max_image_size_px, patch_match, fusion]
        properties:
          max_image_size_px: {type: integer, minimum: 100}
          patch_match:
            type: object
            description: pycolmap.PatchMatchOptions fields (also --PatchMatchStereo.<field>)
            propertyNames:
              enum: [max_image_size, depth_min, depth_max, window_radius, window_step, sigma_spatial,
                     sigma_color, num_samples, ncc_sigma, min_triangulation_angle,
                     incident_angle_sigma, num_iterations, geom_consistency,
                     geom_consistency_regularizer, geom_consistency_max_cost, filter, filter_min_ncc,
                     filter_min_triangulation_angle, filter_min_num_consistent,
                     filter_geom_consistency_max_cost, cache_size, gpu_index]
          fusion:
            type: object
            description: pycolmap.StereoFusionOptions fields (also --StereoFusion.<field>)
            propertyNames:
              enum: [max_image_size, min_num_pixels, max_num_pixels, max_traversal_depth,
                     max_reproj_error, max_depth_error, max_normal_error, check_num_images,
                     cache_size, use_cache]
      cpu:
        type: object
        additionalProperties: false
        required: [max_image_size_px, neighbours, region, sweep, fusion]
        properties:
          max_image_size_px: {type: integer, minimum: 0}
          neighbours:
            type: object
            additionalProperties: false
            required: [n_source_views, min_shared_points, min_angle_deg, good_angle_deg, max_angle_deg]
            properties:
              n_source_views: {type: integer, minimum: 1}
              min_shared_points: {type: integer, minimum: 1}
              min_angle_deg: {type: number, minimum: 0}
              good_angle_deg: {type: number, exclusiveMinimum: 0}
              max_angle_deg: {type: number, exclusiveMinimum: 0, maximum: 180}
          region:
            type: object
            additionalProperties: false
            required: [enabled, ransac_iterations, wall_inlier_distance, min_wall_inlier_fraction,
                       foreground_min_distance, min_foreground_points, min_view_fraction,
                       foreground_percentile,
                       lateral_margin, front_margin, behind_wall, max_floor_planes,
                       min_floor_fraction, depth_percentile, depth_margin, foreground_depth_percentile,
                       wall_far_factor]
            properties:
              enabled: {type: boolean}
              ransac_iterations: {type: integer, minimum: 1}
              wall_inlier_distance: {type: number, exclusiveMinimum: 0}
              min_wall_inlier_fraction: {type: number, minimum: 0, maximum: 1}
              foreground_min_distance: {type: number, minimum: 0}
              min_foreground_points: {type: integer, minimum: 1}
              min_view_fraction: {type: number, minimum: 0, maximum: 1}
              foreground_percentile: {type: number, minimum: 0, maximum: 49}
              lateral_margin: {type: number, minimum: 0}
              front_margin: {type: number, minimum: 0}
              behind_wall: {type: number, minimum: 0}
              max_floor_planes: {type: integer, minimum: 0}
              min_floor_fraction: {type: number, minimum: 0, maximum: 1}
              depth_percentile: {type: number, minimum: 0, maximum: 49}
              depth_margin: {type: number, minimum: 0, maximum: 0.99}
              foreground_depth_percentile: {type: number, minimum: 0, maximum: 100}
              wall_far_factor: {type: number, minimum: 1}
          sweep:
            type: object
            additionalProperties: false
            required: [window_radius_px, plane_step_px, max_planes, top_k_sources, min_ncc,
                       min_texture_std, refine_steps]
            properties:
              window_radius_px: {type: integer, minimum: 1}
              plane_step_px: {type: number, exclusiveMinimum: 0}
              max_planes: {type: integer, minimum: 3}
              top_k_sources: {type: integer, minimum: 1}
              min_ncc: {type: number, minimum: -1, maximum: 1}
              min_texture_std: {type: number, minimum: 0}
              refine_steps: {type: integer, minimum: 0}
          fusion:
            type: object
            additionalProperties: false
            required: [min_consistent_views, max_relative_depth, max_reprojection_px, voxel_px,
                       edge_erosion_px, edge_depth_jump, max_footprint_ratio, footprint_cell_px,
                       footprint_min_points]
            properties:
              min_consistent_views: {type: integer, minimum: 0}
              max_relative_depth: {type: number, exclusiveMinimum: 0}
              max_reprojection_px: {type: number, exclusiveMinimum: 0}
              voxel_px: {type: number, exclusiveMinimum: 0}
              edge_erosion_px: {type: integer, minimum: 0}
              edge_depth_jump: {type: number, exclusiveMinimum: 0}
              max_footprint_ratio: {type: number, minimum: 1}
              footprint_cell_px: {type: number, exclusiveMinimum: 0}
              footprint_min_points: {type: integer, minimum: 1}

  # ---------------------------------------------------------------- scale
  scale:
    type: object
    additionalProperties: false
    required: [max_reprojection_error_px, edge_window_px, max_depth_step_rel, max_invalid_fraction,
               min_points, bandwidth_grid, cv_folds, cv_background_weight, bootstrap, flags]
    properties:
      max_reprojection_error_px: {type: number, exclusiveMinimum: 0}
      edge_window_px: {type: integer, minimum: 0}
      max_depth_step_rel: {type: number, exclusiveMinimum: 0}
      max_invalid_fraction: {type: number, minimum: 0, maximum: 1}
      min_points: {type: integer, minimum: 10}
      bandwidth_grid:
        type: object
        additionalProperties: false
        required: [min_factor, max_factor, n]
        properties:
          min_factor: {type: number, exclusiveMinimum: 0}
          max_factor: {type: number, exclusiveMinimum: 0}
          n: {type: integer, minimum: 3}
      cv_folds: {type: integer, minimum: 2}
      cv_background_weight: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
      bootstrap:
        type: object
        additionalProperties: false
        required: [n, ci_level, seed]
        properties:
          n: {type: integer, minimum: 20}
          ci_level: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
          seed: {type: integer, minimum: 0}
      flags:
        type: object
        additionalProperties: false
        required: [max_ci_width_rel, bimodal_min_prominence_rel, max_frame_disagreement_rel,
                   scene_extent_mm]
        properties:
          max_ci_width_rel: {type: number, exclusiveMinimum: 0}
          bimodal_min_prominence_rel: {type: number, exclusiveMinimum: 0, maximum: 1}
          max_frame_disagreement_rel: {type: number, exclusiveMinimum: 0}
          scene_extent_mm:
            type: object
            additionalProperties: false
            required: [min, max]
            description: >-
              plausible size of the scaled model (5-95 % span of its sparse points along the
              principal axis, mm); outside it scale.json and qc.tsv carry model_size_implausible
              (e.g. depth in other units than mm)
            default: {min: 400, max: 4000}
            properties:
              min: {type: number, exclusiveMinimum: 0, default: 400,
                    description: smallest plausible scene size, mm}
              max: {type: number, exclusiveMinimum: 0, default: 4000,
                    description: largest plausible scene size, mm}

  # ---------------------------------------------------------------- tiller
  tiller:
    type: object
    additionalProperties: false
    required: [mode, landmark_traits, skeleton_step_mm, on_error, auto]
    properties:
      mode: {type: string, enum: [auto, landmarks]}
      landmark_traits:
        type: array
        uniqueItems: true
        items: {type: string, enum: [flag_leaf_length_cm, panicle_length_cm, first_internode_length_cm, stem_length_cm,
                                   flag_leaf_angle_deg, second_leaf_angle_deg, third_leaf_angle_deg, tiller_length_cm]}
      skeleton_step_mm: {type: number, exclusiveMinimum: 0}
      on_error: {type: string, enum: [fail, flag]}
      auto:
        type: object
        additionalProperties: false
        required: [blade_min_width_mm, panicle_tip_percentile, panicle_cover_percentile, panicle_cover_min_points, panicle_base_cues_mm, fragment_gap_mm, support_max_chroma, support_max_colour_share, colour_white_level, white_balance, white_balance_flag_above, extra_planes, plane_min_extent_mm, plane_min_fill, plane_fill_cell_mm, voxel_mm, wall_distance_mm, front_min_mm, front_max_mm, link_mm, bridge_mm, slice_mm, thick_mm, thin_gap_mm, thick_radius_mm, thick_depth_mm, bulky_width_mm, min_tiller_mm, end_radius_mm, min_leaf_mm, long_leaf_mm, collar_fit_mm, junction_slices_mm, junction_offline_mm, angle_arm_mm, panicle_width_mm, node_band_mm, node_window_mm, node_min_internode_mm, max_sheath_mm, max_exsertion_mm, max_blade_like_axis_mm, trace_step_mm, trace_max_turn_deg, max_organ_to_stem, max_leaf_angle_deg, wall_iterations, knn, min_component_points, bridge_min_points, tip_fragment_min_points, min_panicle_branches, min_panicle_branch_mm, axis_wide_ratio, axis_round_ratio, axis_tie_cos, blade_flatness, wall_min_fraction, second_tiller_fraction, grey_stretch_fraction, node_darkness, node_swelling, sheath_min_widening, sheath_fit_margin, sheath_colour_contrast, sheath_colour_sharpness, bladeless_sheath_min_mm, bladeless_sheath_min_fit, bladeless_sheath_doubt_fit, seed, clamp_grip_mm, base_search_mm, base_line_tol_mm, base_wobble_mm, slicing_check_phases_mm, slicing_tolerance_rel, slicing_tolerance_deg]
        properties:
          voxel_mm: {type: number, exclusiveMinimum: 0}
          extra_planes: {type: integer, minimum: 0}
          blade_min_width_mm: {type: number, exclusiveMinimum: 0}
          panicle_tip_percentile: {type: number, exclusiveMinimum: 0, maximum: 100}
          panicle_cover_percentile: {type: number, exclusiveMinimum: 0, maximum: 100}
          panicle_cover_min_points: {type: integer, minimum: 1}
          panicle_base_cues_mm: {type: number, exclusiveMinimum: 0}
          fragment_gap_mm: {type: number, exclusiveMinimum: 0}
          support_max_chroma: {type: number, minimum: 0, maximum: 1}
          support_max_colour_share: {type: number, exclusiveMinimum: 0, maximum: 1}
          colour_white_level: {type: number, exclusiveMinimum: 0, maximum: 1}
          white_balance: {enum: [wall, none]}
          white_balance_flag_above: {type: number, minimum: 0}
          plane_min_extent_mm: {type: number, exclusiveMinimum: 0}
          plane_min_fill: {type: number, exclusiveMinimum: 0, maximum: 1}
          plane_fill_cell_mm: {type: number, exclusiveMinimum: 0}
          wall_distance_mm: {type: number, exclusiveMinimum: 0}
          front_min_mm: {type: number, exclusiveMinimum: 0}
          front_max_mm: {type: number, exclusiveMinimum: 0}
          link_mm: {type: number, exclusiveMinimum: 0}
          bridge_mm: {type: number, exclusiveMinimum: 0}
          slice_mm: {type: number, exclusiveMinimum: 0}
          thick_mm: {type: number, exclusiveMinimum: 0}
          thin_gap_mm: {type: number, exclusiveMinimum: 0}
          thick_radius_mm: {type: number, exclusiveMinimum: 0}
          thick_depth_mm: {type: number, exclusiveMinimum: 0}
          bulky_width_mm: {type: number, exclusiveMinimum: 0}
          min_tiller_mm: {type: number, exclusiveMinimum: 0}
          end_radius_mm: {type: number, exclusiveMinimum: 0}
          min_leaf_mm: {type: number, exclusiveMinimum: 0}
          long_leaf_mm: {type: number, exclusiveMinimum: 0}
          collar_fit_mm: {type: number, exclusiveMinimum: 0}
          junction_slices_mm: {type: number, minimum: 0}
          junction_offline_mm: {type: number, exclusiveMinimum: 0}
          angle_arm_mm: {type: number, exclusiveMinimum: 0}
          panicle_width_mm: {type: number, exclusiveMinimum: 0}
          node_band_mm: {type: number, exclusiveMinimum: 0}
          node_window_mm: {type: number, exclusiveMinimum: 0}
          node_min_internode_mm: {type: number, exclusiveMinimum: 0}
          max_sheath_mm: {type: number, exclusiveMinimum: 0}
          max_exsertion_mm: {type: number, exclusiveMinimum: 0}
          max_blade_like_axis_mm: {type: number, exclusiveMinimum: 0}
          trace_step_mm: {type: number, exclusiveMinimum: 0}
          trace_max_turn_deg: {type: number, exclusiveMinimum: 0, maximum: 90}
          max_organ_to_stem: {type: number, exclusiveMinimum: 0}
          max_leaf_angle_deg: {type: number, exclusiveMinimum: 0, maximum: 180}
          wall_iterations: {type: integer, minimum: 1}
          knn: {type: integer, minimum: 1}
          min_component_points: {type: integer, minimum: 1}
          bridge_min_points: {type: integer, minimum: 1}
          tip_fragment_min_points: {type: integer, minimum: 1}
          min_panicle_branches: {type: integer, minimum: 1}
          min_panicle_branch_mm: {type: number, minimum: 0}
          axis_wide_ratio: {type: number, minimum: 1}
          axis_round_ratio: {type: number, minimum: 1}
          axis_tie_cos: {type: number, minimum: 0, maximum: 2}
          blade_flatness: {type: number, minimum: 1}
          wall_min_fraction: {type: number, exclusiveMinimum: 0, maximum: 1}
          second_tiller_fraction: {type: number, exclusiveMinimum: 0, maximum: 1}
          grey_stretch_fraction: {type: number, exclusiveMinimum: 0}
          node_darkness: {type: number, exclusiveMinimum: 0, maximum: 1}
          node_swelling: {type: number, exclusiveMinimum: 0, maximum: 1}
          sheath_min_widening: {type: number, exclusiveMinimum: 0}
          sheath_fit_margin: {type: number, minimum: 0}
          sheath_colour_contrast: {type: number, exclusiveMinimum: 0}
          sheath_colour_sharpness: {type: number, minimum: 0, maximum: 1}
          bladeless_sheath_min_mm: {type: number, exclusiveMinimum: 0}
          bladeless_sheath_min_fit: {type: number, exclusiveMinimum: 0, maximum: 1}
          bladeless_sheath_doubt_fit: {type: number, exclusiveMinimum: 0, maximum: 1}
          seed: {type: integer, minimum: 0}
          clamp_grip_mm: {type: number, minimum: 0}
          base_search_mm: {type: number, minimum: 0}
          base_line_tol_mm: {type: number, exclusiveMinimum: 0}
          base_wobble_mm: {type: number, minimum: 0}
          slicing_check_phases_mm: {type: array, items: {type: number, exclusiveMinimum: 0}, description: "each below slice_mm"}
          slicing_tolerance_rel: {type: number, exclusiveMinimum: 0}
          slicing_tolerance_deg: {type: number, exclusiveMinimum: 0}

  # ---------------------------------------------------------------- grains
  grains:
    type: object
    additionalProperties: false
    required: [layout, sphere_radius_mm, measure]
    properties:
      sphere_radius_mm: {type: number, exclusiveMinimum: 0, default: 10.0, description: "the reference sphere's radius in mm (scans whose species is 'reference'), for validate_grains"}
      layout:
        type: object
        additionalProperties: false
        required: [rows, columns, pitch_mm, single_row, single_column]
        description: the scanner stage's grid of grain positions plus the single grain outside it
        properties:
          rows: {type: integer, minimum: 1, default: 4, description: grid rows (row 1 at the top seen from above)}
          columns: {type: integer, minimum: 1, default: 6, description: grid columns (column 1 on the left)}
          pitch_mm: {type: number, exclusiveMinimum: 0, default: 20.0, description: distance between neighbouring positions in mm}
          single_row: {type: integer, default: 0, description: "row of the single grain, outside 1..rows (0: one pitch above row 1)"}
          single_column: {type: integer, default: 1, description: column of the single grain}
      measure:
        type: object
        additionalProperties: false
        description: segmentation of a scan into grains and completion of each grain's surface
        required: [min_scan_points, voxel_mm, outlier_neighbours, outlier_std, plane_distance_mm, plane_iterations, plane_min_fraction, above_plane_mm, cluster_eps_mm, min_grain_points, min_grain_height_mm, max_grain_height_mm, max_grain_width_mm, match_tolerance_mm, merged_area_ratio, edge_margin_mm, fit_neighbours, smooth_passes, mesh_azimuth, mesh_polar, min_coverage, seed]
        properties:
          min_scan_points: {type: integer, minimum: 1, default: 1000, description: "a scan with fewer points is refused (not a full merged cloud)"}
          voxel_mm: {type: number, exclusiveMinimum: 0, default: 0.15, description: "the cloud is thinned to one centroid per voxel of this side first"}
          outlier_neighbours: {type: integer, minimum: 1, default: 20, description: "statistical outlier removal: neighbours of each point"}
          outlier_std: {type: number, exclusiveMinimum: 0, default: 3.0, description: "... a point farther than this many SDs above its neighbours' mean distance is removed"}
          plane_distance_mm: {type: number, exclusiveMinimum: 0, default: 0.15, description: "RANSAC inlier distance of the stage plane (about 3 x the scanner's noise)"}
          plane_iterations: {type: integer, minimum: 1, default: 1000, description: "RANSAC iterations for the stage plane"}
          plane_min_fraction: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.2, description: "a largest plane holding a smaller share of the thinned cloud is no stage: the scan is refused"}
          above_plane_mm: {type: number, exclusiveMinimum: 0, default: 0.25, description: "points this far above the plane belong to grains; below, to the stage (the gap is completed as hidden)"}
          cluster_eps_mm: {type: number, exclusiveMinimum: 0, default: 0.5, description: "raster cell (seen from above) whose 8-connected islands are the standing objects"}
          min_grain_points: {type: integer, minimum: 1, default: 200, description: "islands with fewer thinned points are stray points, not objects"}
          min_grain_height_mm: {type: number, exclusiveMinimum: 0, default: 1.0, description: "an object lower than this above the plane is not a grain (flag not_a_grain)"}
          max_grain_height_mm: {type: number, exclusiveMinimum: 0, default: 30.0, description: "... nor one taller than this"}
          max_grain_width_mm: {type: number, exclusiveMinimum: 0, default: 25.0, description: "... nor one wider than this seen from above"}
          match_tolerance_mm: {type: number, exclusiveMinimum: 0, default: 9.0, description: "an object farther than this from every fitted layout position matches none (extra object)"}
          merged_area_ratio: {type: number, exclusiveMinimum: 1, default: 1.45, description: "an island this many times the typical footprint holds round(ratio) touching grains, split apart"}
          edge_margin_mm: {type: number, minimum: 0, default: 0.5, description: "a grain this close to the scan's edge is cut by it (flag cut_by_edge, traits empty)"}
          fit_neighbours: {type: integer, minimum: 4, default: 20, description: "points in each surface vertex's robust local fit (fewer: sharper creases, more noise)"}
          smooth_passes: {type: integer, minimum: 0, default: 10, description: "Taubin smoothing passes of the surface's radii (noise would widen extents and add area)"}
          mesh_azimuth: {type: integer, minimum: 8, default: 96, description: "vertices around each ring of the completed surface"}
          mesh_polar: {type: integer, minimum: 4, default: 64, description: "rings from pole to pole of the completed surface (even: mirror-symmetric)"}
          min_coverage: {type: number, minimum: 0, maximum: 1, default: 0.8, description: "a grain whose visible part is seen over a smaller share of its surface is flagged low_coverage"}
          seed: {type: integer, minimum: 0, default: 1, description: "seed of RANSAC and of the split of touching grains"}

  # ---------------------------------------------------------------- validation
  validation:
    type: object
    additionalProperties: false
    required: [truth_root, against_truth]
    properties:
      truth_root: {type: string}
      against_truth: {type: boolean}

  # ---------------------------------------------------------------- gwas
  gwas:
    type: object
    additionalProperties: false
    required: [genotypes, annotation, known_genes, gemma, traits, maf, max_missing, phenotypes, lmm,
               significance, clump]
    properties:
      genotypes:
        type: [string, "null"]
        default: resources/demo/population/genotypes
        description: PLINK prefix (.bed/.bim/.fam); null for a batch without GWAS (no gwas rules)
      annotation: {type: string, description: GFF3 gene annotation for candidate genes}
      known_genes: {type: [string, "null"], description: TSV with gene_id and symbol columns}
      gemma: {type: string, default: gemma, description: GEMMA 0.98.5 executable}
      traits:
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: string, pattern: "^[A-Za-z0-9_]+$"}
        description: traits analysed, one LMM each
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
        description: keep SNPs with at most this fraction of missing calls (GEMMA's -miss; its default is also 0.05)
      phenotypes:
        type: object
        additionalProperties: false
        required: [measured, external, precedence, missing_values, physical_ranges, drop_flagged,
                   outliers]
        properties:
          measured: {type: boolean, default: true, description: use the measured tiller traits (mean per landrace)}
          external: {type: [string, "null"], description: per-landrace phenotype table (TSV), or null}
          precedence:
            type: string
            enum: [measured, external]
            default: measured
            description: whose value wins for a landrace in both tables
          missing_values:
            type: array
            items: {type: string}
            default: ["NA", "NaN", "-9"]
            description: >-
              cell values meaning missing besides empty cells; text codes match in any case,
              numeric codes as numbers (-9 also matches -9.0 and -9e0)
          physical_ranges:
            type: object
            additionalProperties:
              type: array
              minItems: 2
              maxItems: 2
              items: {type: [number, "null"]}
            default: {cm: [0, null], mm: [0, null], deg: [0, 180]}
            description: >-
              [low, high] (null: unbounded) that a trait's values must lie in, by the unit suffix
              of its name (flag_leaf_angle_deg -> deg); a value outside is an error naming its file,
              line and column
          drop_flagged: {type: boolean, default: true, description: drop measured values that carry QC flags}
          outliers:
            type: object
            additionalProperties: false
            required: [method, threshold]
            default: {method: sd, threshold: 3}
            description: >-
              per trait, values beyond mean +- threshold SD (sd) or median +- threshold robust SD
              (mad) are dropped and listed; none keeps all (GEMMA itself drops no outlier)
            properties:
              method: {type: string, enum: [none, sd, mad], default: sd}
              threshold: {type: number, exclusiveMinimum: 0, default: 3}
      lmm:
        type: object
        additionalProperties: false
        required: [test, n_pcs, min_individuals, snp_chunks]
        properties:
          test: {type: string, enum: [wald, lrt, score], default: wald, description: GEMMA's -lmm test}
          n_pcs:
            type: integer
            minimum: 0
            default: 3
            description: >-
              top eigenvectors of the kinship given to GEMMA as covariates with an intercept (Q+K);
              GEMMA's default is none (0)
          min_individuals:
            type: integer
            minimum: 10
            default: 30
            description: >-
              a trait with fewer landraces with a value (or with no variance) is skipped before
              GEMMA, with the reason in gwas_summary.tsv and the log; the other traits go on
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
        additionalProperties: false
        required: [bonferroni_alpha, suggestive_log10p]
        properties:
          bonferroni_alpha: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.05, description: Bonferroni line at alpha / SNPs tested}
          suggestive_log10p: {type: number, exclusiveMinimum: 0, default: 5, description: suggestive line (-log10 p)}
      clump:
        type: object
        additionalProperties: false
        required: [threshold, window_kb]
        properties:
          threshold: {type: string, enum: [bonferroni, suggestive], default: bonferroni, description: leads come from SNPs beyond this line}
          window_kb: {type: number, exclusiveMinimum: 0, default: 200, description: a locus is lead +- this; candidate genes overlap it}

  # ---------------------------------------------------------------- classify
  classify:
    type: object
    additionalProperties: false
    description: grain classification from the grain traits (grain_classify, grain_predict)
    required: [enabled, table, traits, exclude_flagged, tasks, folds, inner_folds, seed, controls,
               permutation_repeats, models, presets, paper, grids, figure_traits, predict]
    properties:
      enabled: {type: boolean, default: false, description: add the classification outputs to the workflow's targets}
      table: {type: string, default: results/tables/grain_traits.tsv, description: grain traits table (one row per grain)}
      traits:
        type: [array, "null"]
        minItems: 1
        uniqueItems: true
        items: {type: string}
        default: null
        description: "the trait columns the models learn from, in order (null: the 25 grain traits of cereal3d.grains.traits)"
      exclude_flagged: {type: boolean, default: true, description: leave grains with QC flags out of training and CV}
      tasks:
        type: object
        minProperties: 1
        description: "classification tasks by name (default: filled, subspecies, variety)"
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
      folds: {type: integer, minimum: 2, default: 10, description: stratified folds grouped by scan}
      inner_folds: {type: integer, minimum: 2, default: 3, description: the tuned preset's grouped inner folds}
      seed: {type: integer, minimum: 0, default: 20261221, description: folds, shuffles and model randomness}
      controls:
        type: array
        uniqueItems: true
        items: {type: string, enum: [plain, shuffled]}
        default: [plain]
        description: the paper preset again on plain (ungrouped) folds and/or with shuffled labels
      permutation_repeats: {type: integer, minimum: 0, default: 3, description: shuffles per trait and test fold for permutation importance}
      models:
        type: array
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
        additionalProperties: false
        required: [cart, rf, svm, nb, mlp, xgboost]
        description: the paper's settings, as scikit-learn / XGBoost parameters
        properties:
          cart:
            type: object
            additionalProperties: false
            default: {criterion: entropy, max_depth: 4, splitter: random}
            properties:
              criterion: {type: string, enum: [gini, entropy, log_loss]}
              max_depth: {type: [integer, "null"], minimum: 1}
              splitter: {type: string, enum: [best, random]}
              min_samples_leaf: {type: integer, minimum: 1}
          rf:
            type: object
            additionalProperties: false
            default: {n_estimators: 24, max_depth: 2, criterion: gini}
            properties:
              n_estimators: {type: integer, minimum: 1}
              max_depth: {type: [integer, "null"], minimum: 1}
              criterion: {type: string, enum: [gini, entropy, log_loss]}
          svm:
            type: object
            additionalProperties: false
            default: {kernel: rbf, C: 6.0}
            properties:
              kernel: {type: string, enum: [rbf, linear, poly, sigmoid]}
              C: {type: number, exclusiveMinimum: 0}
              gamma: {type: [string, number]}
          nb:
            type: object
            additionalProperties: false
            default: {}
            properties:
              var_smoothing: {type: number, exclusiveMinimum: 0}
          mlp:
            type: object
            additionalProperties: false
            default: {hidden_layer_sizes: [100, 50], max_iter: 2000, learning_rate_init: 0.0003237, tol: 0.001}
            properties:
              hidden_layer_sizes: {type: array, items: {type: integer, minimum: 1}, minItems: 1}
              max_iter: {type: integer, minimum: 1}
              learning_rate_init: {type: number, exclusiveMinimum: 0}
              tol: {type: number, exclusiveMinimum: 0, description: "training stops when the loss improves by less than this for 10 epochs"}
              early_stopping: {type: boolean}
              alpha: {type: number, minimum: 0}
          xgboost:
            type: object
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
        description: "the tuned preset: per model, parameter -> values tried (a parameter not named keeps its paper value)"
        default:
          cart: {max_depth: [3, 5, 8], min_samples_leaf: [1, 10]}
          rf: {max_depth: [4, 8]}
          svm: {C: [1.0, 6.0, 30.0]}
          nb: {var_smoothing: [1.0e-9, 1.0e-6]}
          mlp: {learning_rate_init: [0.001, 0.01]}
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
        additionalProperties: false
        required: [enabled, table, scans, tasks, model, preset]
        properties:
          enabled: {type: boolean, default: false, description: label the grains of predict.scans with saved models}
          table: {type: string, default: results/tables/grain_traits.tsv, description: the table holding the grains to label}
          scans: {type: array, items: {type: string}, default: [], description: "their scans ([]: every scan)"}
          tasks: {type: array, items: {type: string}, minItems: 1, default: [filled, subspecies, variety]}
          model: {type: string, enum: [cart, rf, svm, nb, mlp, xgboost], default: xgboost}
          preset: {type: string, enum: [paper, tuned], default: tuned}

$defs:
  grid:
    type: object
    description: parameter -> values tried by the grid search
    additionalProperties: {type: array, minItems: 1}
