# The built-in demo batch's generator (cereal3d.simulate): the synthetic population, the rendered
# tiller captures and the grain scans, with their ground truth, under demo.outdir.
# The Snakefile loads this file after config/config.yaml; demo.enabled (there) switches the demo on.
# A lab's batch sets demo.enabled: false and never needs this file. Every key is documented in
# config/README.md; a key left out keeps its schema default.

demo:
  outdir: resources/demo
  seed: 20261214
  population:
    n_landraces: 231
    n_snps: 20000
    subpopulation_fractions: {indica: 0.40, aus: 0.12, temperate_japonica: 0.26, tropical_japonica: 0.22}
    admixed_fraction: 0.10
    fst: 0.25
    ld_block_kb: 150
    founders_per_block: 6
    patterns_per_block: 3
    ld_shared_fraction: 0.6
    clusters_per_subpopulation: 4
    cluster_concentration: 1.0
    heterozygous_block_rate: 0.02
    genotype_error_rate: 0.002
    missing_rate: 0.005
    maf_min: 0.05
    qtl_min_maf: 0.2
    qtl_max_structure_r2: 0.1
    qtl_min_distance_mb: 5
    polygenic_n_snps: 300
    polygenic_variance_fraction: 0.3
    phenotype_missing_fraction: 0.02
    intergenic_gap_kb: 7
    gene_length_kb: [1, 6]
    n_known_genes_elsewhere: 10
    traits:
      flag_leaf_length_cm:
        {mean: 29.0, sd: 6.8, min: 10, max: 47, measurement_sd: 0.5, qtl_variance_fractions: [0.25, 0.08]}
      panicle_length_cm:
        {mean: 20.0, sd: 3.2, min: 11, max: 30, measurement_sd: 0.3, qtl_variance_fractions: [0.30]}
      first_internode_length_cm:
        {mean: 32.0, sd: 4.5, min: 18, max: 46, measurement_sd: 0.4, qtl_variance_fractions: [0.22, 0.06]}
      stem_length_cm:
        {mean: 100.0, sd: 16.0, min: 55, max: 150, measurement_sd: 1.0, qtl_variance_fractions: [0.35, 0.10]}
      flag_leaf_angle_deg:
        {mean: 30.0, sd: 9.0, min: 10, max: 60, measurement_sd: 2.0, qtl_variance_fractions: [0.25]}
      second_leaf_angle_deg:
        {mean: 40.0, sd: 10.0, min: 15, max: 75, measurement_sd: 2.0, qtl_variance_fractions: [0.20, 0.05]}
      third_leaf_angle_deg:
        {mean: 48.0, sd: 11.0, min: 20, max: 85, measurement_sd: 2.0, qtl_variance_fractions: [0.28]}
      null_trait:
        {mean: 0.0, sd: 1.0, min: -5, max: 5, measurement_sd: 0.1, qtl_variance_fractions: []}
      grain_l_mm:                 # a landrace's mean filled-grain length; measurement_sd: the spread of its grains
        {mean: 6.4, sd: 0.6, min: 4.8, max: 8.2, measurement_sd: 0.3, qtl_variance_fractions: [0.6]}
      grain_w_mm:
        {mean: 2.5, sd: 0.3, min: 1.8, max: 3.3, measurement_sd: 0.12, qtl_variance_fractions: [0.6]}
  capture:
    n_images: 48                  # phone photos per demo capture (the paper took ~300)
    phone:
      image_size: [900, 1200]     # width, height in px (4:3; portrait frames a hanging tiller)
      focal_length_35mm: 26.0     # 35 mm-equivalent focal length (EXIF FocalLengthIn35mmFilm)
      focal_length_mm: 4.7        # actual focal length (EXIF FocalLength)
      make: cereal3d
      model: SimPhone 26mm
      jpeg_quality: 92
    path:
      sweep_deg: 160              # half circle in front of the wall the phone walks along
      full_fraction: 0.4          # share of images that are full-coverage views
      stem_fraction: 0.35         # share of slow stem-sweep views (the rest: close panicle views)
      full_distance_margin: 1.15  # full views stand back this much more than the tiller needs
      stem_distance_mm: 420
      panicle_distance_mm: 340
      jitter_deg: 1.5             # hand-held aim and roll jitter (sigma)
    rig:
      wall_width_mm: 3200         # marker wall: x from -1600 to 1600 mm, floor to above the clamp
      marker_mm: 200              # 20 x 20 cm printed colourful markers
      marker_pitch_mm: 260        # marker grid; the 6 cm between markers is painted wall
      texels_per_marker: 256
      tiller_wall_distance_mm: [100, 300]  # drawn per capture
      panicle_floor_clearance_mm: 250
      leaf_plane_jitter_deg: 20   # leaves spread roughly parallel to the wall, within this
      min_wall_clearance_mm: 30   # no organ nearer the wall than this (the tiller is hung farther out)
    render:
      supersampling: 3            # edge pixels average 3 x 3 rays (anti-aliasing)
      depth_edge_fraction: 0.02
      blur_px: 0.5                # optics blur (Gaussian sigma)
      read_noise_dn: 1.5          # sensor noise, 8-bit levels
      shot_noise_dn: 0.35
      exposure_jitter: 0.04       # auto exposure differs from shot to shot (sigma, relative) ...
      white_balance_jitter: 0.015 # ... and so does white balance, per channel
    depth_camera:                 # Azure Kinect colour camera at 720p; depth is aligned to it
      n_frames: 1
      width: 1280
      height: 720
      fx: 605.3
      fy: 605.1
      cx: 638.2
      cy: 366.9
      distance_margin: 1.1        # stands back this much more than needed to see the whole tiller
      spread_deg: 30              # angle between the first and last frame when n_frames > 1
      jpeg_quality: 90
    depth_model:
      min_range_mm: 500           # Azure Kinect NFOV unbinned operating range
      max_range_mm: 3860
      noise_mm_at_1m: 1.5         # sigma at 1 m ...
      noise_exponent: 1.5         # ... growing as (z / 1 m) ** this
      bias_mm: 0.0
      bias_fraction: 0.0
      edge_jump_fraction: 0.03    # a relative depth jump this large between neighbours is an edge
      edge_band_px: 2             # pixels this close to an edge are invalid (0): thin stems vanish
      flying_pixel_fraction: 0.05 # edge pixels that survive with a depth between the two sides
      dropout_fraction: 0.002
    video:
      enabled: false              # also write video.mp4 of a continuous path
      n_frames: 120
      fps: 15
      image_size: [720, 960]
    tiller:                       # shape settings that are not traits; pairs are drawn ranges
      n_nodes: 4                  # nodes below the panicle (so 5 internodes)
      internode_decay: 0.7        # each lower internode is this fraction of the one above
      stem_diameter_mm: [4.4, 3.4]  # at the base, at the panicle base
      node_swelling: 1.35
      node_bend_deg: 4.0
      sheath_fraction: [0.55, 0.8]
      blade_width_mm: [14, 18]
      lower_leaf_length_ratio: [1.05, 1.35]
      blade_straight_mm: 40
      blade_droop_deg: [20, 60]
      blade_twist_deg: [-40, 40]
      panicle_curvature_deg: [5, 25]
      primary_branches: [9, 13]
      spikelets_per_branch: [7, 11]
      spikelet_size_mm: [7.5, 3.2, 2.3]  # length, width, thickness

  grains:
    plates_per_variety: 1         # scans (plates of 25 grains) per variety
    size_correlation: 0.6         # correlation of a grain's length, width and thickness within its variety
    varieties:                    # size [mean, sd] in mm per grain; shape as in cereal3d/simulate/grain_shapes.py
      R01: {species: rice, subspecies: indica, unfilled_fraction: 0.3, length_mm: [6.60, 0.44], width_mm: [2.05, 0.15], thickness_mm: [1.75, 0.14], tip_exponent: 0.55, squareness: 2.2, shape: {taper: 0.05}}
      R02: {species: rice, subspecies: indica, unfilled_fraction: 0.3, length_mm: [6.85, 0.44], width_mm: [2.15, 0.15], thickness_mm: [1.80, 0.14], tip_exponent: 0.60, squareness: 2.2, shape: {taper: 0.04}}
      R03: {species: rice, subspecies: indica, unfilled_fraction: 0.3, length_mm: [7.05, 0.44], width_mm: [2.08, 0.15], thickness_mm: [1.86, 0.14], tip_exponent: 0.50, squareness: 2.3, shape: {taper: 0.06}}
      R04: {species: rice, subspecies: indica, unfilled_fraction: 0.3, length_mm: [7.25, 0.44], width_mm: [2.25, 0.15], thickness_mm: [1.80, 0.14], tip_exponent: 0.55, squareness: 2.1, shape: {taper: 0.05}}
      R05: {species: rice, subspecies: indica, unfilled_fraction: 0.3, length_mm: [7.45, 0.44], width_mm: [2.12, 0.15], thickness_mm: [1.76, 0.14], tip_exponent: 0.58, squareness: 2.2, shape: {taper: 0.03}}
      R06: {species: rice, subspecies: japonica, unfilled_fraction: 0.3, length_mm: [5.00, 0.35], width_mm: [2.85, 0.18], thickness_mm: [2.05, 0.14], tip_exponent: 0.45, squareness: 2.1, shape: {taper: 0.08}}
      R07: {species: rice, subspecies: japonica, unfilled_fraction: 0.3, length_mm: [5.15, 0.35], width_mm: [2.95, 0.18], thickness_mm: [2.12, 0.14], tip_exponent: 0.48, squareness: 2.1, shape: {taper: 0.07}}
      R08: {species: rice, subspecies: japonica, unfilled_fraction: 0.3, length_mm: [5.30, 0.35], width_mm: [2.82, 0.18], thickness_mm: [2.16, 0.14], tip_exponent: 0.45, squareness: 2.2, shape: {taper: 0.08}}
      R09: {species: rice, subspecies: japonica, unfilled_fraction: 0.3, length_mm: [5.45, 0.35], width_mm: [3.05, 0.18], thickness_mm: [2.06, 0.14], tip_exponent: 0.50, squareness: 2.1, shape: {taper: 0.06}}
      R10: {species: rice, subspecies: japonica, unfilled_fraction: 0.3, length_mm: [5.10, 0.35], width_mm: [3.08, 0.18], thickness_mm: [2.20, 0.14], tip_exponent: 0.47, squareness: 2.1, shape: {taper: 0.07}}
      W01: {species: wheat, subspecies: null, unfilled_fraction: 0.0, length_mm: [6.50, 0.30], width_mm: [3.40, 0.15], thickness_mm: [3.00, 0.13], tip_exponent: 0.60, squareness: 2.2, shape: {taper: 0.10, crease_depth: 0.45, crease_width_rad: 0.25}}
      M01: {species: maize, subspecies: null, unfilled_fraction: 0.0, length_mm: [10.0, 0.50], width_mm: [8.00, 0.40], thickness_mm: [4.50, 0.30], tip_exponent: 0.40, squareness: 3.0, shape: {taper: 0.30, wedge: 0.60}}
    unfilled:                     # an unfilled grain against a filled one of its variety, drawn per grain
      thickness_factor: [0.70, 0.92]
      width_factor: [0.93, 1.0]
      dent_depth: [0.25, 0.5]     # fraction of the half thickness
      dent_position: [-0.4, 0.4]  # dent centre along the grain, fraction of the half length from its middle
      dent_length: [0.2, 0.5]     # fraction of the half length (a long dent flattens a side)
      dent_width_rad: 0.5         # extent around the grain's section (Gaussian sigma, not drawn)
    scanner:
      point_spacing_mm: 0.17      # the merged cloud's spacing (and each view's ray spacing)
      noise_mm: 0.05              # sd of each point's distance from the true surface (along its normal)
      n_views: 8                  # turntable positions, 360 / n_views apart
      elevation_deg: 45.0         # the scanner looks down at this elevation
      registration_error_mm: 0.02 # sd of each view's shift ...
      registration_error_deg: 0.01   # ... and rotation when views are merged
      outlier_fraction: 0.001     # stray and flung points, as a share of the cloud
      field_margin_mm: 8.0        # the plate is scanned this far beyond the outermost grains
    fixture:
      hidden_depth_mm: [0.85, 0.95] # each grain's bottom is hidden this deep in its holder (drawn per grain; the sheet's fixture_depth_mm: the middle)
      holder_height_mm: 1.5       # plasticine mound height over the plate
      holder_margin_mm: 0.4       # its flat top reaches this far beyond the grain
      holder_slope_mm: 2.0        # then falls to the plate over this distance
      tilt_max_deg: 4.0           # grains stand tilted by up to this from vertical
    touching:                     # one extra plate where two pairs of grains touch
      enabled: true
      variety: R03
      pairs: [[8, 9], [17, 16]]   # [moved, neighbour]: the first grain is moved until it touches the second
      gap_mm: 0.02                # surface gap left between them
    sphere:                       # the reference sphere in a ring holder (layout single)
      enabled: true
      radius_mm: 10.0
      ring_inner_radius_mm: 6.0   # the sphere rests on the ring's inner edge: 2 mm of it hidden
      ring_height_mm: 4.0
      ring_wall_mm: 3.0
    panel:                        # the landrace panel for the GWAS on grain traits: a small plate per landrace
      enabled: true
      n_landraces: 40             # L001 .. L040 (a random draw across the subpopulations)
      layout: 2x2                 # 2 x 2 + the single grain = 5 grains per plate
      variety: R01                # shape and thickness; length and width from the landrace's grain_l_mm, grain_w_mm
      unfilled_fraction: 0.2
      classify: false             # the panel's plates stay out of the classification tasks (they keep to the variety plates)
