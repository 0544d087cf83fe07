# cereal3d configuration: every parameter of the workflow lives here.
# Each key is documented in config/README.md and validated by config/schemas/config.schema.yaml.
# The defaults run the built-in demo batch, which the simulate rules generate under resources/demo/.

# Relative paths (here and in the sheets) resolve against the working directory.
samples: config/samples.tsv       # null: no tiller captures (e.g. a GWAS-only batch)
grain_scans: config/grain_scans.tsv   # null: no grain scans

# ---------------------------------------------------------------- demo (simulate)
demo:
  enabled: true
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

# ---------------------------------------------------------------- ingest
ingest:
  min_images: 20                  # fewer usable phone images than this fails the sample
  min_side_px: 320                # images with a shorter side are rejected as too small
  sharpness_max_side_px: 1024     # sharpness (variance of Laplacian) is measured at this size
  blur_relative_min: 0.3          # reject images under this fraction of the capture's median sharpness
  depth_min_valid_fraction: 0.2   # depth frames with fewer valid (non-zero) pixels are rejected
  depth_range_mm:                 # a depth frame whose median valid depth is outside is rejected
    min: 250                      # (Azure Kinect: WFOV from 0.25 m, NFOV unbinned up to 3.86 m)
    max: 3860
  max_image_pixels: 200000000     # images with more pixels (by their header) are rejected undecoded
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
  phone_intrinsics: fixed         # fixed | prior: how a sample's phone calibration.json is used
  min_registered_fraction: 0.8    # fewer registered images than this fraction fails the sample
  seed: 0                         # RANSAC, mapper and retrieval-vocabulary seed
  deterministic_mapping: true     # map on one thread, so the model does not depend on `threads`
  final_ba_cauchy_scale_px: 0.5   # last global bundle adjustment with this Cauchy loss scale (0 = none)

# ---------------------------------------------------------------- dense
dense:
  backend: auto                   # auto (COLMAP PatchMatch if CUDA is usable, else cpu) | colmap | cpu
  colmap:                         # the GPU backend (pycolmap or a colmap binary built with CUDA)
    max_image_size_px: 2000       # undistorted images are shrunk to this long side
    patch_match:                  # pycolmap.PatchMatchOptions / --PatchMatchStereo.* (any of them)
      window_radius: 5
      num_iterations: 5
      geom_consistency: true
      filter_min_ncc: 0.1
      filter_min_num_consistent: 2
    fusion:                       # pycolmap.StereoFusionOptions / --StereoFusion.*
      min_num_pixels: 3
      max_reproj_error: 2.0
      max_depth_error: 0.01
      max_normal_error: 10.0
  cpu:                            # the project's own multi-view NCC plane sweep (no GPU needed)
    max_image_size_px: 1200       # images are shrunk to this long side (0 = full size): the demo's
                                  # 1200 px photos at full size; 800 takes ~2/3 of the time (median error 1.1 mm, not 0.9)
    neighbours:                   # source views per reference view, by shared sparse points
      n_source_views: 6
      min_shared_points: 15
      min_angle_deg: 2.0          # shared points seen under a smaller angle do not count
      good_angle_deg: 10.0        # ... and count fully from this angle on
      max_angle_deg: 50.0         # ... and not at all above this one
    region:                       # reconstruct the tiller in front of the wall, plus wall behind it
      enabled: true               # false: the robust box of all sparse points
      ransac_iterations: 300
      wall_inlier_distance: 0.005   # RANSAC wall-plane tolerance, x robust scene size
      min_wall_inlier_fraction: 0.3 # fewer sparse points on the plane: no wall, use all points
      foreground_min_distance: 0.06 # foreground = farther than this (x scene size) from the wall
      min_foreground_points: 10
      min_view_fraction: 0.4        # foreground points must fall in the image of this share of views
      foreground_percentile: 1.0    # trim this percentage of stray points at each end of each axis
      lateral_margin: 0.15          # wall kept around the tiller, x the tiller's largest extent
      front_margin: 0.15            # room in front of the nearest foreground point, x its height
      behind_wall: 0.05             # room behind the wall, x the foreground height
      max_floor_planes: 2           # drop up to this many planes meeting the wall (floor, side walls)
      min_floor_fraction: 0.3       # ... holding at least this share of the foreground points
      depth_percentile: 1.0         # per view, sweep the depths of its sparse points in the region
      depth_margin: 0.25            # ... between these percentiles, widened by this fraction
      foreground_depth_percentile: 10.0 # ... and from this percentile of the depths of the foreground
                                    # points in the image, seen by the view or not (few on a stem)
      wall_far_factor: 2.5          # rays meeting the wall outside the box sweep on to it, up to
                                    # this x the farthest sparse depth (no phantom wall in front)
    sweep:
      window_radius_px: 2         # NCC window (2 = 5x5 px); small, so thin stems are not fattened
      plane_step_px: 1.0          # largest image motion between consecutive depth planes
      max_planes: 96
      top_k_sources: 3            # average of the best k source NCCs (robust to occlusion)
      min_ncc: 0.5                # pixels scoring less get no depth
      min_texture_std: 0.02       # ... as do windows with less grey-level spread (0-1 scale)
      refine_steps: 0             # > 0: this many quarter-plane steps each side, per pixel
    fusion:
      min_consistent_views: 2     # a depth must be confirmed by this many source views
      max_relative_depth: 0.005   # depth agreement, relative
      max_reprojection_px: 1.0    # forward-backward reprojection agreement
      voxel_px: 1.0               # merge cell, x the median pixel footprint
      edge_erosion_px: 0          # drop this band on the near side of depth jumps (0 = keep)
      edge_depth_jump: 0.02       # ... jumps larger than this, relative to depth
      max_footprint_ratio: 2.0    # keep points of views whose pixel is at most this x the finest
      footprint_cell_px: 16.0     # ... among the views seen in a cell of this many median pixels
      footprint_min_points: 60    # ... where a view counts as seeing the cell with this many points there
                                  # (wider than the halo a distant view's window leaves round a stem)

# ---------------------------------------------------------------- scale
scale:
  # which (SfM depth, sensor depth) pairs are trusted
  max_reprojection_error_px: 2.0  # the point's observation in the depth frame's colour image
  edge_window_px: 2               # half-size of the window around a pixel tested for edges/holes
  max_depth_step_rel: 0.02        # steeper step between adjacent pixels (x depth) = depth edge
  max_invalid_fraction: 0.2       # more pixels without depth in that window = next to a hole
  # the KDE peak of the ratios k = SfM depth / sensor depth
  min_points: 30                  # fewer usable pairs in a sample is an error
  bandwidth_grid:                 # CV bandwidth grid: robust spread (normalised MAD) x factors
    min_factor: 0.02
    max_factor: 3.0
    n: 24                         # factors spaced geometrically
  cv_folds: 5                     # likelihood cross-validation folds
  cv_background_weight: 0.01      # uniform share in the CV likelihood (gross outliers)
  bootstrap:
    n: 300                        # resamples for the CI of the peak
    ci_level: 0.95
    seed: 0
  flags:
    max_ci_width_rel: 0.01        # flag ci_too_wide above this (CI width / scale)
    bimodal_min_prominence_rel: 0.1   # flag bimodal: a 2nd KDE peak this prominent (x main peak)
    max_frame_disagreement_rel: 0.01  # flag frames_disagree: a frame this far from the pooled
    scene_extent_mm:              # flag model_size_implausible: the scaled model's size (5-95 % span
      min: 400                    # of its sparse points along the principal axis) outside this range
      max: 4000                   # (a tiller before its marker wall is about a metre across)

# ---------------------------------------------------------------- tiller
tiller:
  mode: auto                    # auto: picks where the sheet's landmarks column has them; landmarks: picks required
  landmark_traits: [flag_leaf_length_cm, panicle_length_cm, first_internode_length_cm, stem_length_cm,
                    flag_leaf_angle_deg, second_leaf_angle_deg, third_leaf_angle_deg, tiller_length_cm]
  skeleton_step_mm: 1.0         # point spacing along the skeleton in skeleton.ply
  on_error: flag                # fail: a sample with no (or two) tillers stops its job; flag: empty traits, flagged
  auto:
    voxel_mm: 1.0               # the model is thinned to this voxel first
    wall_distance_mm: 4.0       # RANSAC inlier distance of the wall plane
    wall_iterations: 1000       # RANSAC iterations (wall and further planes)
    wall_min_fraction: 0.05     # a plane with fewer inliers is not the wall (flag wall_not_found)
    front_min_mm: 12.0          # keep points this far in front of the wall ...
    front_max_mm: 600.0         # ... and no farther
    extra_planes: 2             # further large planes (floor, table) removed with what lies beyond them
    plane_min_extent_mm: 200.0  # ... when at least this wide both ways
    plane_min_fill: 0.5         # ... and its points cover this share of its extent (not a flat tiller)
    plane_fill_cell_mm: 25.0    # ... counted on a grid of this cell (a real wall is reconstructed in patches)
    knn: 10                     # neighbours in the geodesic graph
    link_mm: 4.0                # longest graph edge
    min_component_points: 200   # smaller pieces are stray points
    bridge_mm: 12.0             # holes up to this size are bridged
    bridge_min_points: 20       # pieces smaller than this are not bridged
    fragment_gap_mm: 40.0       # large pieces this close are one broken tiller (flag tiller_fragmented)
    tip_fragment_min_points: 5  # this many dropped points on a blade's course just past its tip: leaf_broken
    slice_mm: 3.0               # level-set slice thickness of the skeleton
    thick_mm: 11.0              # a slice wider than this (2nd width) is not stem, sheath or blade
    thin_gap_mm: 35.0           # runs of non-thin slices this short (across) inside a thin structure are closed
    thick_radius_mm: 15.0       # neighbourhood radius of the bulkiness test
    thick_depth_mm: 7.0         # bulky: 3rd width at least this ...
    bulky_width_mm: 20.0        # ... and 2nd width at least this (pole, clamp)
    support_max_chroma: 0.08    # grey/black parts (max - min of RGB in [0, 1] below this) are support
    support_max_colour_share: 0.1 # ... a part is support when fewer of its points than this are clearly coloured
    colour_white_level: 1.0     # a dimmer model (99th percentile of its points' brightest channel) is brightened to this first
    white_balance: none         # none | wall: colours scaled per channel so that the wall averages grey (qc.colour_gains), for photos with a colour cast in front of a wall of many colourful markers
    white_balance_flag_above: 0.1 # ... and a gain farther than this from 1 (a strong cast) flags the stem and tiller lengths colour_cast
    min_tiller_mm: 250.0        # a tiller's thin skeleton is at least this long
    second_tiller_fraction: 0.5 # another separate structure this long (x the tiller) is a second tiller
    grey_stretch_fraction: 0.2  # a grey part with this many points beyond it (x the tiller's side) is part of it
    end_radius_mm: 40.0         # thick parts this close to an end of the stem are the clamp
    seed: 1                     # RANSAC seed
    axis_wide_ratio: 1.6        # axis slices this much wider than typical are interpolated over
    axis_round_ratio: 1.5       # ... as are slices this much flatter than round
    axis_tie_cos: 0.05          # at a fork, branches this close in straightness (cosine): the one carrying more points is the stem
    min_leaf_mm: 60.0           # a side branch at least this long and flat is a leaf
    long_leaf_mm: 150.0         # ... as is any side branch this long (MVS may keep only a strip of a blade)
    blade_flatness: 2.5         # 1st / 2nd width of a blade slice
    blade_min_width_mm: 8.0     # ... and its 1st width at least this (a spikelet is flat but narrow)
    collar_fit_mm: 30.0         # first stretch of a branch fitted to place its collar
    junction_slices_mm: 6.0     # the slices this close past a leaf's junction may hold part of its section only ...
    junction_offline_mm: 2.0    # ... and are left out of the line that places its collar when this far off the line through the rest
    angle_arm_mm: 25.0          # blade and stem points this far from the collar define the leaf angle
    panicle_width_mm: 10.0      # the axis this wide beyond the last leaf is the panicle
    min_panicle_branches: 2     # branches within collar_fit_mm that mark the panicle base
    min_panicle_branch_mm: 30.0 # ... each at least this long (shorter side branches are spurs of the stem)
    panicle_tip_percentile: 99.0 # the panicle's tip is this percentile of its points' distances from its base
    panicle_cover_percentile: 90.0 # a leaf within the panicle's breadth (this percentile of its points'
                                # distances from the base-tip line) that hangs on past its tip ...
    panicle_cover_min_points: 20 # ... with this many points there may hide the tip (panicle_tip_uncertain)
    panicle_base_cues_mm: 15.0  # the peduncle's colour change and its narrowing this far apart: panicle_base_ambiguous
    node_band_mm: 4.0           # width of a node band
    node_window_mm: 20.0        # stem on each side a node is compared with
    node_darkness: 0.12         # a node is this much darker than the stem either side ...
    node_swelling: 0.2          # ... or this much wider
    sheath_min_widening: 0.1    # a sheath widens the stem by at least this (relative), fitted over its whole stretch
    sheath_fit_margin: 0.05     # ... and a split far from it fitting within this (relative) as well: node 1 ambiguous
    sheath_colour_contrast: 1.5  # a node is where the stem's colour changes to its sheath's when the two
                                # differ by this x the points' chromaticity spread about them (else: widening)
    sheath_colour_sharpness: 0.5 # ... and at least this share of the change happens within node_window_mm
    bladeless_sheath_min_mm: 40.0  # a stretch this long between a node and the next collar down, wider than the stem both sides ...
    bladeless_sheath_min_fit: 0.5  # ... explaining this share of the radius profile's variance: a sheath whose blade is lost
    bladeless_sheath_doubt_fit: 0.2 # ... this share: maybe one, the leaves below flagged leaf_numbering_uncertain
    node_min_internode_mm: 30.0 # nodes closer than this are one node
    max_sheath_mm: 300.0        # longest sheath: nodes sought this far below each collar (+ 2 node_window_mm); node_1 farther down is flagged
    max_exsertion_mm: 250.0     # the flag collar farther than this below the panicle base: maybe leaf 2's, leaf numbering flagged
    max_blade_like_axis_mm: 100.0  # the axis flat and wide like a blade for longer than this before the panicle base: it followed the flag blade, flagged
    trace_step_mm: 25.0         # a flag blade touching the panicle is followed along its own course in steps of at most this ...
    trace_max_turn_deg: 20.0    # ... each within this of the direction of its last collar_fit_mm
    max_organ_to_stem: 1.0      # a panicle or flag leaf longer than this times the stem: implausible, flagged
    max_leaf_angle_deg: 90.0    # a leaf angle above this (the blade's first stretch pointing back to the base): flagged
    clamp_grip_mm: 12.0         # stem held inside the clamp jaws (rig protocol; the demo rig: 12 mm), added at the base
    base_search_mm: 150.0       # the stem's straight run is sought this far along the axis from its root ...
    base_line_tol_mm: 7.0       # ... and followed back to the clamp while within this of its line ...
    base_wobble_mm: 15.0        # ... or off it for at most this and back on it (a hole's wobble, not the turn onto the clamp)
    slicing_check_phases_mm: [1.0, 2.0]  # the skeleton built again with its slices cut this much later ([] = no check) ...
    slicing_tolerance_rel: 0.03 # ... a length it moves by more than this (relative) ...
    slicing_tolerance_deg: 5.0  # ... or an angle by more than this is flagged slicing_unstable

# ---------------------------------------------------------------- grains
grains:
  layout:                       # the scanner stage (stage layout "grid"; "single" is one object at the origin)
    rows: 4                     # grid rows (row 1 at the top seen from above)
    columns: 6                  # grid columns (column 1 on the left)
    pitch_mm: 20.0              # distance between neighbouring positions
    single_row: 0               # the single grain's row: 0 = one pitch above row 1 ...
    single_column: 1            # ... over column 1 (breaks the grid's symmetry)
  sphere_radius_mm: 10.0        # the reference sphere's radius (scans whose species is 'reference'), for validate_grains
  measure:                      # segmentation and completion (cereal3d.grains.GrainParams)
    min_scan_points: 1000       # a scan with fewer points is refused (not a full merged cloud)
    voxel_mm: 0.15              # the cloud is thinned to one centroid per voxel of this side first
    outlier_neighbours: 20      # statistical outlier removal: neighbours of each point
    outlier_std: 3.0            # ... a point farther than this many SDs above its neighbours' mean distance is removed
    plane_distance_mm: 0.15     # RANSAC inlier distance of the stage plane (about 3 x the scanner's noise)
    plane_iterations: 1000      # RANSAC iterations for the stage plane
    plane_min_fraction: 0.2     # a largest plane holding a smaller share of the thinned cloud is no stage: the scan is refused
    above_plane_mm: 0.25        # points this far above the plane belong to grains; below, to the stage (the gap is completed as hidden)
    cluster_eps_mm: 0.5         # raster cell (seen from above) whose 8-connected islands are the standing objects
    min_grain_points: 200       # islands with fewer thinned points are stray points, not objects
    min_grain_height_mm: 1.0    # an object lower than this above the plane is not a grain (flag not_a_grain)
    max_grain_height_mm: 30.0   # ... nor one taller than this
    max_grain_width_mm: 25.0    # ... nor one wider than this seen from above
    match_tolerance_mm: 9.0     # an object farther than this from every fitted layout position matches none (extra object)
    merged_area_ratio: 1.45     # an island this many times the typical footprint holds round(ratio) touching grains, split apart
    edge_margin_mm: 0.5         # a grain this close to the scan's edge is cut by it (flag cut_by_edge, traits empty)
    fit_neighbours: 20          # points in each surface vertex's robust local fit (fewer: sharper creases, more noise)
    smooth_passes: 10           # Taubin smoothing passes of the surface's radii (noise would widen extents and add area)
    mesh_azimuth: 96            # vertices around each ring of the completed surface
    mesh_polar: 64              # rings from pole to pole of the completed surface (even: mirror-symmetric)
    min_coverage: 0.8           # a grain whose visible part is seen over a smaller share of its surface is flagged low_coverage
    seed: 1                     # seed of RANSAC and of the split of touching grains

# ---------------------------------------------------------------- validation
validation:
  # Ground truth of the simulated demo captures; read by validation rules alone.
  truth_root: resources/demo/captures
  against_truth: true           # also compare with truth_root/{sample}/truth/truth.json where it exists

# ---------------------------------------------------------------- gwas
gwas:
  genotypes: resources/demo/population/genotypes   # PLINK prefix (.bed/.bim/.fam); null: no GWAS
  annotation: resources/demo/population/genes.gff3
  known_genes: resources/demo/population/known_genes.tsv   # null: no known-genes table
  gemma: gemma                  # GEMMA 0.98.5 executable
  traits: [flag_leaf_length_cm, panicle_length_cm, first_internode_length_cm, stem_length_cm,
           flag_leaf_angle_deg, second_leaf_angle_deg, third_leaf_angle_deg, null_trait]
  maf: 0.05                     # keep SNPs with MAF >= this (the paper: MAF > 0.05; GEMMA's default 0.01)
  max_missing: 0.05             # keep SNPs with at most this fraction of missing calls
  phenotypes:
    measured: true              # use results/tables/tiller_traits.tsv (the captured landraces)
    external: resources/demo/population/phenotypes.tsv   # null: measured traits alone
    precedence: measured        # for a landrace in both tables: measured | external wins
    missing_values: ["NA", "NaN", "-9"]   # besides empty cells; numbers compared as numbers (-9.0 is -9)
    physical_ranges: {cm: [0, null], mm: [0, null], deg: [0, 180]}   # by unit suffix; null: no bound
    drop_flagged: true          # drop measured values that carry QC flags
    outliers: {method: sd, threshold: 3}  # none | sd (mean +- k SD) | mad (median +- k robust SD); GEMMA drops none
  lmm:
    test: wald                  # wald | lrt | score
    n_pcs: 3                    # top kinship eigenvectors as covariates (Q+K; 0 = kinship alone, GEMMA's default)
    min_individuals: 30         # a trait with fewer landraces with a value is skipped, not sent to GEMMA
    snp_chunks: 2               # each trait's SNPs in this many GEMMA runs side by side (same p-values); ~ your cores
  significance:
    bonferroni_alpha: 0.05
    suggestive_log10p: 5
  clump:
    threshold: bonferroni       # leads from SNPs at: bonferroni | suggestive
    window_kb: 200              # a locus is lead +- this; candidate genes overlap it

# ---------------------------------------------------------------- classify
classify:
  enabled: true                 # add grain_classify (and grain_predict if predict.enabled) to all
  table: results/tables/grain_traits.tsv   # grain traits, one row per grain (the grains stage's table)
  traits: null                  # trait columns the models learn from (null: the grains stage's 25)
  exclude_flagged: true         # leave grains with QC flags out of training and CV
  tasks:                        # each over the grains whose label is known (non-empty)
    filled: {label: filled, kind: binary, positive: unfilled, where: {species: [rice]}}
    subspecies: {label: subspecies, kind: binary, positive: japonica, where: {species: [rice]}}
    variety: {label: variety, kind: multiclass, positive: null, where: {species: [rice]},
              when_few_scans: plain}   # grouped folds need each variety on 3 scans; with fewer (the demo: one), plain folds, flagged
  folds: 10                     # stratified folds, grouped by scan
  inner_folds: 3                # the tuned preset's grid search: grouped folds inside each training fold
  seed: 20261221                # folds, shuffles and every model's randomness
  controls: [plain]             # the paper preset again on: plain (ungrouped) folds, shuffled labels
  permutation_repeats: 3        # shuffles per trait and test fold for permutation importance (0: none)
  models: [cart, rf, svm, nb, mlp, xgboost]
  presets: [paper, tuned]
  paper:                        # the paper's settings (scikit-learn / XGBoost parameter names)
    cart: {criterion: entropy, max_depth: 4, splitter: random}
    rf: {n_estimators: 24, max_depth: 2, criterion: gini}
    svm: {kernel: rbf, C: 6.0}
    nb: {}
    mlp: {hidden_layer_sizes: [100, 50], max_iter: 2000, learning_rate_init: 0.0003237,
          tol: 0.001}             # tol: not in the paper (stops when the loss gains < tol for 10 epochs)
    xgboost: {n_estimators: 20, max_depth: 5, learning_rate: 0.3}
  grids:                        # the tuned preset: these values tried around the paper's settings
    cart: {max_depth: [3, 5, 8], min_samples_leaf: [1, 10]}
    rf: {max_depth: [4, 8]}
    svm: {C: [1.0, 6.0, 30.0]}
    nb: {var_smoothing: [1.0e-9, 1.0e-6]}
    mlp: {learning_rate_init: [0.001, 0.01], tol: [0.01]}   # tol 0.01: tuned MLP only (paper: 0.001)
    xgboost: {max_depth: [2, 5]}
  figure_traits: [l_mm, w_mm, h_mm, V_mm3, S_mm2, l_w]   # filled vs unfilled per variety (Fig. 15)
  predict:
    enabled: false              # label the grains of predict.scans with saved models
    table: results/tables/grain_traits.tsv   # where the grains to label are
    scans: []                   # their scans ([]: every scan of the table)
    tasks: [filled, subspecies, variety]
    model: xgboost
    preset: tuned
