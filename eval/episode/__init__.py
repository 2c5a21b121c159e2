"""One closed-loop episode: scenarios and their walks, the runner, the typed trajectory and its metrics.

Needs numpy, PyYAML and matplotlib (for the episode plot) only: no torch, h5py, pyarrow or dask.
"""
