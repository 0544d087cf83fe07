"""Structure from motion with pycolmap: SIFT features, pair selection, matching, incremental mapping."""
