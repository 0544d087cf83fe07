"""Ingest: every photo, video frame and depth frame of a capture checked and staged for COLMAP."""
