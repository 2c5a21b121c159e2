"""The detector's own recording protocol: labelled frames over the ranges and bearings the followers visit.

The closed-loop protocols hold the pedestrian near the target gap (most
frames at 1.3-1.9 m, few beyond 4 m) and near the image centre.  This one
places the car anywhere inside the scene's walls (a fifth of the frames
right in front of a wall, pole or cone, 0.3-3 m away and facing it: a view
filled by clutter must not look like a pedestrian) and the pedestrian (A or
B, walking or standing, at any gait phase and heading) at a log-uniform
range in [0.5, 9.5] m and a bearing uniform over +-0.95 rad (beyond the
field of view at both edges, so the in-view boundary is learned), never
behind a wall (the label knows no occlusion), or leaves it out (15% of
frames), with clear air or haze.  Frames are rendered in batches by
the scene's own renderer and written as drive logs (no driver: steering and
throttle 0), ``dataset: detector`` in the manifest; the visibility label is
the recorder's (:func:`eval.learning.detector_data.visible_label`).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from eval.episode.scenarios import DEFAULT_CLUTTER
from eval.learning.drive_log import DriveLogMeta, DriveLogWriter
from vehicle_model.camera import StereoCamera
from vehicle_model.pedestrian import PedestrianState, appearance
from vehicle_model.render import FrameSpec, RenderSettings, StereoRenderer
from vehicle_model.sensors import in_detector_view
from vehicle_model.world import WorldConfig

DATASET = "detector"
RANGE_M = (0.5, 9.5)
BEARING_RAD = 0.95
ABSENT_SHARE = 0.15
HAZE_LEVELS = (0.0, 0.0, 0.05, 0.15)
#: Where the car may stand: inside the default scene's two walls (x = 25 m, y = 16 m), m.
SCENE_X_M, SCENE_Y_M = (-6.0, 23.0), (-12.0, 14.0)
#: How far past the car's area (toward the walls at x = 25 m, y = 16 m) a pedestrian may stand, m.
WALL_MARGIN_M = 1.7
PLACEMENT_TRIES = 50
NEAR_CLUTTER_SHARE = 0.2
NEAR_CLUTTER_M = (0.3, 3.0)
RATE_HZ = 15.0
BATCH = 256


def visible_label(camera: StereoCamera, x: float, y: float, yaw: float, pedestrian: PedestrianState,
                  pedestrian_id: str) -> bool:
    """The recorders' visibility label: present and inside both views and the depth range at detection height."""
    return in_detector_view(camera, x, y, yaw, pedestrian, appearance(pedestrian_id).detection_height_m)


def _car_pose(rng: np.random.Generator) -> tuple[float, float, float]:
    """Anywhere in the scene, or right in front of one of its objects, facing it."""
    if rng.random() >= NEAR_CLUTTER_SHARE:
        return float(rng.uniform(*SCENE_X_M)), float(rng.uniform(*SCENE_Y_M)), float(rng.uniform(-math.pi, math.pi))
    item = DEFAULT_CLUTTER[int(rng.integers(len(DEFAULT_CLUTTER)))]
    gap = rng.uniform(*NEAR_CLUTTER_M)
    if item.kind == "wall":
        share = rng.uniform()
        tx, ty = item.x + share * (item.x1 - item.x), item.y + share * (item.y1 - item.y)
        # face the wall from the scene's side (its inward normal points to the scene's centre)
        nx, ny = item.y1 - item.y, -(item.x1 - item.x)
        centre = (np.mean(SCENE_X_M), np.mean(SCENE_Y_M))
        if (centre[0] - tx) * nx + (centre[1] - ty) * ny < 0:
            nx, ny = -nx, -ny
        heading = math.atan2(-ny, -nx)
    else:
        tx, ty, heading = item.x, item.y, rng.uniform(-math.pi, math.pi)
    yaw = heading + rng.uniform(-0.4, 0.4)
    return float(tx - gap * math.cos(heading)), float(ty - gap * math.sin(heading)), float(yaw)


def sample_scene(rng: np.random.Generator, camera: StereoCamera) -> tuple[tuple[float, float, float],
                                                                         PedestrianState, float]:
    """One random car pose, pedestrian state and haze level."""
    x, y, yaw = _car_pose(rng)
    mx, my = camera.mount_position(x, y, yaw)
    # a pedestrian behind a wall would be hidden yet labelled in view: draw again (facing a wall
    # closely there may be no room in front: then the view has no pedestrian)
    for _ in range(PLACEMENT_TRIES):
        r = math.exp(rng.uniform(math.log(RANGE_M[0]), math.log(RANGE_M[1])))
        b = rng.uniform(-BEARING_RAD, BEARING_RAD)
        px, py = mx + r * math.cos(yaw + b), my + r * math.sin(yaw + b)
        room = px < SCENE_X_M[1] + WALL_MARGIN_M and py < SCENE_Y_M[1] + WALL_MARGIN_M
        if room:
            break
    walking = rng.random() < 0.7
    pedestrian = PedestrianState(px, py, rng.uniform(-math.pi, math.pi), rng.uniform(0.6, 1.6) if walking else 0.0,
                                 room and rng.random() >= ABSENT_SHARE, rng.uniform(0.0, 20.0) if walking else 0.0)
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
