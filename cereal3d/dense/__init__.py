"""Dense reconstruction: from the SfM model and its images to one coloured cloud (SfM units).

Two backends: COLMAP PatchMatch stereo + fusion where CUDA is usable (`colmap_backend`), and the
project's own CPU multi-view stereo (`cpu`: `views` -> `neighbours` -> `region` -> `planesweep`
-> `fusion`). `run.reconstruct_dense` picks one by `dense.backend` and writes fused.ply.
"""
