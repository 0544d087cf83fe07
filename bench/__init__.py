"""Benchmarks: each prints its figure beside its baseline (see __main__.py)."""
