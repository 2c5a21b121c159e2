"""Pure pursuit's geometry (Coulter, CMU-RI-TR-92-01, 1992): the aim point on a path.

Shared by ``pursuit-kf`` (on the tracked path) and ``expert-v2`` (on the
pedestrian's true path); plain numpy, no filter or control imports.
"""

from __future__ import annotations

import math

import numpy as np


def path_aim_point(path: np.ndarray, rear: np.ndarray, lookahead_m: float) -> np.ndarray:
    """Pure pursuit's aim point: where the circle of ``lookahead_m`` about ``rear`` meets ``path``.

    Parameters
    ----------
    path
        ``(k, 2)`` world positions of the pedestrian, oldest first, the newest last, m.
    rear
        ``(2,)`` rear-axle position, m.
    lookahead_m
        Look-ahead radius, m.

    Returns
    -------
    numpy.ndarray
        ``(2,)`` the crossing nearest the newest end of the path, or the newest
        point when it lies inside the circle or the path never reaches it, m.
    """
    distances = np.hypot(*(path - rear).T)
    if distances[-1] <= lookahead_m:
        return path[-1]
    for k in range(len(path) - 1, 0, -1):
        if distances[k - 1] <= lookahead_m:
            # the crossing lies on segment k-1 -> k: solve |p0 + s (p1 - p0) - rear| = lookahead
            p0, d = path[k - 1] - rear, path[k] - path[k - 1]
            qa, qb, qc = d @ d, 2 * p0 @ d, p0 @ p0 - lookahead_m ** 2
            s = (-qb + math.sqrt(max(qb * qb - 4 * qa * qc, 0.0))) / (2 * qa)
            return path[k - 1] + s * d
    return path[-1]

