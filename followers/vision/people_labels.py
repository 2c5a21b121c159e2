"""Detector v2's training targets: every person of a drive log, placed in the image strip they project into.

A person is a *positive* of a frame when the ray-cast share of their body
the camera sees (the log's ``visible_fraction``) reaches
:data:`~vehicle_model.visibility.VISIBLE_FRACTION`; a person seen less but
not at all is *ignored* (neither taught as seen nor as absent).  Their
target point is the simulated detector's (the detection height above their
position): its range and bearing from the mount, and its image column (the
mean of the two eyes' projections) picks the strip, and the neighbouring
strip on the side the point is nearer: both are taught the person, so a
person on a strip border (straight ahead is the border of the two middle
strips) lights two strips that agree, which the decoder merges.  Two
positives in one strip: the nearer is the strip's target (it hides the
other's middle).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from followers.vision.people_config import DESCRIPTOR_SIZE, PeopleDetectorConfig
from vehicle_model.camera import StereoCamera
from vehicle_model.pedestrian import Appearance
from vehicle_model.visibility import VISIBLE_FRACTION

#: Strip states in the targets.
POSITIVE, NEGATIVE, IGNORED = 1.0, 0.0, -1.0
#: Target columns per strip: state, log range, bearing, descriptor.
TARGET_WIDTH = 3 + DESCRIPTOR_SIZE


def person_points(camera: StereoCamera, vehicle_pose: np.ndarray, people_xy: np.ndarray,
                  looks: Sequence[Appearance]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Range (m), bearing (rad) and image column (px) of each person's detection point.

    Parameters
    ----------
    camera
        The frames' camera (at their resolution).
    vehicle_pose
        ``(N, 3)`` x, y (m), yaw (rad).
    people_xy
        ``(N, P, 2)`` every person's position, m (the leader first).
    looks
        ``P`` appearances.

    Returns
    -------
    tuple
        ``(N, P)`` arrays; the column is NaN for a point behind the camera.
    """
    x, y, yaw = (vehicle_pose[:, k][:, None] for k in range(3))
    fwd, left = camera.relative(x, y, yaw, people_xy[..., 0], people_xy[..., 1])
    range_m, bearing = camera.range_bearing(fwd, left)
    height = np.array([look.detection_height_m for look in looks])[None, :]
    u_left, _, depth = camera.project(fwd, left, height, "left")
    u_right, _, _ = camera.project(fwd, left, height, "right")
    column = np.where(depth > 1e-6, 0.5 * (u_left + u_right), np.nan)
    return range_m, bearing, column


def strip_targets(config: PeopleDetectorConfig, fraction: np.ndarray, range_m: np.ndarray, bearing: np.ndarray,
                  column_px: np.ndarray, descriptors: np.ndarray) -> np.ndarray:
    """``(N, K, TARGET_WIDTH)`` float32 targets of every strip (state, log range, bearing, descriptor; NaN unused).

    Parameters
    ----------
    config
        The network's sizes (strips and their width).
    fraction
        ``(N, P)`` seen share of each person's body (0: absent or hidden).
    range_m, bearing, column_px
        ``(N, P)`` their detection points (:func:`person_points`).
    descriptors
        ``(P, DESCRIPTOR_SIZE)`` each person's true descriptor.
    """
    n, people = fraction.shape
    out = np.full((n, config.columns, TARGET_WIDTH), np.nan, dtype=np.float32)
    out[:, :, 0] = NEGATIVE
    position = np.nan_to_num(column_px, nan=-1.0) / config.strip_px
    strip = np.floor(position).astype(np.int64)
    # the neighbour on the side of the strip the point is nearer: a point near a border is taught to both
    neighbour = np.clip(np.where(position - strip < 0.5, strip - 1, strip + 1), 0, config.columns - 1)
    inside = (strip >= 0) & (strip < config.columns)
    seen = fraction >= VISIBLE_FRACTION
    partly = (fraction > 0.0) & ~seen
    rows = np.arange(n)
    for person in range(people):  # partly seen: ignored, unless a positive lands in the same strip (below)
        part = partly[:, person] & inside[:, person]
        for strips in (strip, neighbour):
            out[rows[part], strips[part, person], 0] = IGNORED
    order = np.argsort(-np.where(seen & inside, range_m, -np.inf), axis=1)  # per frame, farthest first
    for j in range(people):
        p = order[:, j]
        ok = (seen & inside)[rows, p]
        r = rows[ok]
        for strips in (neighbour, strip):  # its own strip last: it wins over a farther person's neighbour
            k = strips[rows, p][ok]
            out[r, k, 0] = POSITIVE
            out[r, k, 1] = np.log(np.maximum(range_m[r, p[ok]], 1e-3))
            out[r, k, 2] = bearing[r, p[ok]]
            out[r, k, 3:] = descriptors[p[ok]]
    return out

