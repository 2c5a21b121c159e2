"""Maintenance scripts of the repository (not installed): ``python -m tools.sync_docs``."""
