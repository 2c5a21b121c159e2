"""Splitting the cores among worker processes, so numba, torch and onnxruntime do not oversubscribe them.

Each library defaults to one thread per core in every process; with two
workers on two cores that is four busy threads and, for the renderer's
parallel numba kernel, a DNN episode 18x slower (DESIGN.md, "Performance
habits").  A worker calls :func:`limit_threads` with its share first.
"""

from __future__ import annotations

import os
import sys

THREAD_VARIABLES = ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS", "NUMBA_NUM_THREADS")


def cores() -> int:
    """Cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def share_of_cores(workers: int) -> int:
    """Threads each of ``workers`` processes gets (at least 1)."""
    return max(1, cores() // max(1, workers))


def limit_threads(threads: int) -> None:
    """Use at most ``threads`` threads in this process for numba, torch and the BLAS/OpenMP pools.

    Libraries already imported are told directly; the environment variables
    cover the ones imported later (onnxruntime sessions take their count
    from the follower's settings).
    """
    threads = max(1, int(threads))
    for name in THREAD_VARIABLES:
        if name != "NUMBA_NUM_THREADS" or "numba" not in sys.modules:
            os.environ[name] = str(threads)
    if "numba" in sys.modules:
        import numba

        numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))  # type: ignore[attr-defined]
    if "torch" in sys.modules:
        import torch

        torch.set_num_threads(threads)
