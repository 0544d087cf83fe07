"""Synthetic data with known ground truth, for the demo batch and the tests.

There is no real capture data on the machines that run cereal3d's tests, so the project makes its
own: rendered tiller captures (phone photos, an RGB-D frame, optional video) whose true camera
poses, geometry, landmarks and traits are written beside them, and a synthetic population whose
trait values the tiller geometry is drawn from.

Modules:
  camera    pinhole cameras in the COLMAP convention (x_cam = R x_world + t, world in mm)
  render    a CPU ray-casting renderer (Open3D RaycastingScene): shading, anti-aliasing, noise, depth
  scene     surfaces with colour functions: the marker wall, cylinders, the T-frame
  tiller    the tiller geometry from trait parameters, with its landmarks
  depth     the Azure-Kinect-like depth error model (noise, bias, invalid edges, flying pixels)
  capture   a whole capture: phone path, depth camera, video and the truth files
  population  (the population contributor's module) genotypes, QTLs and trait values

Only simulation, validation, benchmark and test code may read what these modules write to truth/.
"""
