"""Grids of episodes: the YAML spec, crash-safe execution on local or Dask workers, and the report.

Adds pyarrow (results), dask (remote workers, imported only when used) and scipy to the episode's needs.
"""
