"""The detector's training targets from a drive log's poses, through the project's camera geometry.

The target point is the one the simulated detector measures (the
pedestrian's ``detection_height_m`` above the ground at its position): its
range and bearing from :meth:`StereoCamera.relative` and
:meth:`StereoCamera.range_bearing`.  The in-view target is the log's own
visibility label (the same geometry, written by the recorder).
"""

from __future__ import annotations

import numpy as np

from vehicle_model.camera import StereoCamera


def detector_targets(camera: StereoCamera, vehicle_pose: np.ndarray, pedestrian_pose: np.ndarray,
                     visible: np.ndarray) -> np.ndarray:
    """``(N, 3)`` float32: in view (0/1), log range (log m) and bearing (rad); NaN range/bearing where not in view.

    Parameters
    ----------
    camera
        The log's camera.
    vehicle_pose, pedestrian_pose
        ``(N, 3)`` x, y, yaw/heading, m and rad.
    visible
        ``(N,)`` the log's visibility labels.
    """
    fwd, left = camera.relative(vehicle_pose[:, 0], vehicle_pose[:, 1], vehicle_pose[:, 2],
                                pedestrian_pose[:, 0], pedestrian_pose[:, 1])
    range_m, bearing = camera.range_bearing(fwd, left)
    seen = np.asarray(visible, dtype=bool)
    out = np.full((len(seen), 3), np.nan, dtype=np.float32)
    out[:, 0] = seen
    out[seen, 1] = np.log(np.maximum(range_m[seen], 1e-3))
    out[seen, 2] = bearing[seen]
    return out
