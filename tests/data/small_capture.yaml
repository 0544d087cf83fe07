# The shared test capture (tests/conftest.py: small_capture_config / small_capture): the keys under
# `capture` replace those of config/config.yaml demo.capture, so the capture is small and fast yet
# registers in COLMAP; the rest says which tiller it is.
capture:
  n_images: 36
  phone:
    image_size: [600, 800]
  render:
    supersampling: 2
  rig:
    texels_per_marker: 192
sample: T01
landrace: L001
seed: 7
traits:
  flag_leaf_length_cm: 28.0
  panicle_length_cm: 21.0
  first_internode_length_cm: 31.0
  stem_length_cm: 92.0
  flag_leaf_angle_deg: 28.0
  second_leaf_angle_deg: 38.0
  third_leaf_angle_deg: 50.0
