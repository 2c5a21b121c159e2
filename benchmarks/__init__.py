"""Reproducible speed and memory measurements (not tests); results in RESULTS.md."""
