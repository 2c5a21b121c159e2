"""The detector's own recording protocol: labelled frames over the ranges and bearings the followers visit.

The closed-loop protocols hold the pedestrian near the target gap (most
frames at 1.3-1.9 m, few beyond 4 m) and near the image centre.  This one
places the car anywhere in the cluttered scene and the pedestrian (A or B,
walking or standing, at any gait phase and heading) at a log-uniform range
in [0.5, 9.5] m and a bearing uniform over +-0.95 rad (beyond the field of
view at both edges, so the in-view boundary is learned), or leaves it out
(15% of frames), with clear air or haze.  Frames are rendered in batches by
the scene's own renderer and written as drive logs (no driver: steering and
throttle 0), ``dataset: detector`` in the manifest; the visibility label is
the recorder's (:func:`eval.data.record.visible_label`).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from eval.data.drive_log import DriveLogMeta, DriveLogWriter
from eval.episode.scenarios import DEFAULT_CLUTTER
from vehicle_model.camera import StereoCamera
from vehicle_model.pedestrian import PedestrianState, appearance
from vehicle_model.render import FrameSpec, RenderSettings, StereoRenderer
from vehicle_model.world import WorldConfig

DATASET = "detector"
RANGE_M = (0.5, 9.5)
BEARING_RAD = 0.95
ABSENT_SHARE = 0.15
HAZE_LEVELS = (0.0, 0.0, 0.05, 0.15)
SCENE_HALF_M = 5.0
RATE_HZ = 15.0
BATCH = 256


def visible_label(camera: StereoCamera, x: float, y: float, yaw: float, pedestrian: PedestrianState,
                  pedestrian_id: str) -> bool:
    """The recorders' visibility label: present and inside both views and the depth range at detection height."""
    fwd, left = camera.relative(x, y, yaw, pedestrian.x, pedestrian.y)
    return bool(pedestrian.present and camera.in_view(fwd, left, appearance(pedestrian_id).detection_height_m))


def sample_scene(rng: np.random.Generator, camera: StereoCamera) -> tuple[tuple[float, float, float],
                                                                         PedestrianState, float]:
    """One random car pose, pedestrian state and haze level."""
    x, y = rng.uniform(-SCENE_HALF_M, SCENE_HALF_M, 2)
    yaw = rng.uniform(-math.pi, math.pi)
    mx, my = camera.mount_position(x, y, yaw)
    r = math.exp(rng.uniform(math.log(RANGE_M[0]), math.log(RANGE_M[1])))
    b = rng.uniform(-BEARING_RAD, BEARING_RAD)
    walking = rng.random() < 0.7
    pedestrian = PedestrianState(mx + r * math.cos(yaw + b), my + r * math.sin(yaw + b),
                                 rng.uniform(-math.pi, math.pi), rng.uniform(0.6, 1.6) if walking else 0.0,
                                 rng.random() >= ABSENT_SHARE, rng.uniform(0.0, 20.0) if walking else 0.0)
    return (float(x), float(y), float(yaw)), pedestrian, float(HAZE_LEVELS[rng.integers(len(HAZE_LEVELS))])


def record_detector_log(path: Path, pedestrian_id: str, seed: int, frames: int, settings: RenderSettings) -> Path:
    """Render and write one log of the detector protocol (deterministic in ``seed``)."""
    rng = np.random.default_rng([seed, 11])
    camera = WorldConfig().sensors.camera
    renderer = StereoRenderer(camera, settings, DEFAULT_CLUTTER)
    meta = DriveLogMeta("detector-poses", seed, pedestrian_id, "none", RATE_HZ)
    with DriveLogWriter(path, renderer.camera, settings, meta) as writer:
        for start in range(0, frames, BATCH):
            scenes = [sample_scene(rng, camera) for _ in range(min(BATCH, frames - start))]
            specs = [FrameSpec(*pose, ped, pedestrian_id, haze, seed=seed * 1_000_003 + start + i)
                     for i, (pose, ped, haze) in enumerate(scenes)]
            for i, (image, (pose, ped, _)) in enumerate(zip(renderer.render(specs), scenes)):
                writer.append(image, 0.0, 0.0, visible_label(camera, *pose, ped, pedestrian_id),
                              (start + i) / RATE_HZ, pose, 0.0, (ped.x, ped.y, ped.heading), ped.present)
    return path
