"""Grain scans: reading, segmentation, completion and the 25 traits of each grain."""
