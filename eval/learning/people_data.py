"""Detector v2's recording protocol: random views of several people among person-like poles.

Each log is one scene: the default scene's walls, poles and cones, plus
:data:`DECOYS` person-sized poles in the colours of the log's people (hard
negatives: a view of one must give no detection), and its people: a leader
and :data:`OTHERS` others.  The leader is a named person (``A``/``B``) or a
generated one (:func:`vehicle_model.pedestrian.generated_appearance`); of
the others, one is the leader's look-alike in most logs
(:func:`vehicle_model.pedestrian.lookalike`), the rest generated or named
bystanders.  The train split draws every generated person and look-alike
from seeds below :data:`TEST_APPEARANCE_SEEDS`, the test split from that
range on, so the test split's people were never trained on.

Every frame places the car anywhere, in front of clutter, or facing one of
the decoys; the leader (85% of frames) and each other person (half the
frames, often close beside the leader so that one hides the other) at a
log-uniform range in [0.5, 9.5] m and a bearing over +-0.95 rad (past both
edges of the view), walking or standing at any gait phase, with clear air or
haze.  The label of each person is the ray-cast share of their body the
camera sees (:func:`vehicle_model.visibility.visible_fractions`: people hide
each other, clutter and walls hide people), written as the log's
``visible_fraction``; the leader's visibility label is that share
>= :data:`vehicle_model.visibility.VISIBLE_FRACTION`.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from eval.episode.scenarios import DEFAULT_CLUTTER
from eval.learning.detector_data import (
    BATCH,
    BEARING_RAD,
    HAZE_LEVELS,
    RANGE_M,
    RATE_HZ,
    SCENE_X_M,
    SCENE_Y_M,
    sample_scene,
)
from eval.learning.drive_log import VISIBLE_FRACTION as SERIES
from eval.learning.drive_log import DriveLog, DriveLogMeta, DriveLogWriter
from followers.vision.people_config import PeopleDetectorConfig
from followers.vision.people_labels import person_points, strip_targets
from vehicle_model.camera import StereoCamera
from vehicle_model.errors import ConfigError
from vehicle_model.pedestrian import Appearance, PedestrianState, appearance
from vehicle_model.render import FrameSpec, RenderSettings, StereoRenderer
from vehicle_model.scene import Clutter
from vehicle_model.visibility import VISIBLE_FRACTION, visible_fractions
from vehicle_model.world import WorldConfig

DATASET = "people"
#: Other people per log (each present in about half the frames).
OTHERS = 3
OTHER_PRESENT_SHARE = 0.5
#: Share of the others' placements close beside the leader (0.35-1.5 m), where one hides the other.
BESIDE_LEADER_SHARE = 0.4
BESIDE_M = (0.35, 1.5)
LEADER_PRESENT_SHARE = 0.85
#: Person-like poles per log, and the share of frames that face one of them from 1-6 m.
DECOYS = 6
FACE_DECOY_SHARE = 0.3
FACE_DECOY_M = (1.0, 6.0)
#: Share of logs whose leader is a named person (A or B) rather than a generated one.
NAMED_LEADER_SHARE = 0.4
#: Share of logs with a look-alike of the leader among the others.
LOOKALIKE_SHARE = 0.8
#: Generated people and look-alikes of the test split come from seeds at and above this; the train split's below.
TEST_APPEARANCE_SEEDS = 500_000
#: Closest two people's centres may be, m (bodies do not overlap).
MIN_SEPARATION_M = 0.5
PLACEMENT_TRIES = 30
BYSTANDERS = ("C", "D", "E", "F")


def _appearance_seed(rng: np.random.Generator, split: str) -> int:
    low, high = (0, TEST_APPEARANCE_SEEDS) if split == "train" else (TEST_APPEARANCE_SEEDS, 2 * TEST_APPEARANCE_SEEDS)
    return int(rng.integers(low, high))


def draw_people(rng: np.random.Generator, split: str) -> tuple[str, tuple[str, ...]]:
    """The leader's appearance id and the others' for one log of ``split``."""
    leader = (str(rng.choice(["A", "B"])) if rng.random() < NAMED_LEADER_SHARE
              else f"gen-{_appearance_seed(rng, split)}")
    others = []
    if rng.random() < LOOKALIKE_SHARE:
        others.append(f"{leader}~{_appearance_seed(rng, split)}")
    while len(others) < OTHERS:
        others.append(str(rng.choice(BYSTANDERS)) if rng.random() < 0.25 else f"gen-{_appearance_seed(rng, split)}")
    order = rng.permutation(len(others))
    return leader, tuple(others[i] for i in order)


def decoy_poles(rng: np.random.Generator, looks: list[Appearance]) -> tuple[Clutter, ...]:
    """Person-sized poles in the people's shirt colours, anywhere in the scene's car area."""
    out = []
    for _ in range(DECOYS):
        look = looks[int(rng.integers(len(looks)))]
        out.append(Clutter("pole", float(rng.uniform(*SCENE_X_M)), float(rng.uniform(*SCENE_Y_M)),
                           look.height_m * float(rng.uniform(0.9, 1.05)),
                           look.body_radius_m * float(rng.uniform(0.6, 1.0)), rgb=look.shirt_rgb))
    return tuple(out)


def _facing(rng: np.random.Generator, target: Clutter) -> tuple[float, float, float]:
    gap, heading = rng.uniform(*FACE_DECOY_M), rng.uniform(-math.pi, math.pi)
    yaw = heading + rng.uniform(-0.5, 0.5)
    return float(target.x - gap * math.cos(heading)), float(target.y - gap * math.sin(heading)), float(yaw)


def _walker(rng: np.random.Generator, x: float, y: float, present: bool) -> PedestrianState:
    walking = rng.random() < 0.7
    return PedestrianState(x, y, float(rng.uniform(-math.pi, math.pi)), float(rng.uniform(0.6, 1.6)) if walking
                           else 0.0, present, float(rng.uniform(0.0, 20.0)) if walking else 0.0)


def _in_front(rng: np.random.Generator, mx: float, my: float, yaw: float) -> tuple[float, float]:
    r = math.exp(rng.uniform(math.log(RANGE_M[0]), math.log(RANGE_M[1])))
    b = rng.uniform(-BEARING_RAD, BEARING_RAD)
    return mx + r * math.cos(yaw + b), my + r * math.sin(yaw + b)


def sample_frame(rng: np.random.Generator, camera: StereoCamera, decoys: tuple[Clutter, ...]
                 ) -> tuple[tuple[float, float, float], PedestrianState, list[PedestrianState], float]:
    """One car pose, the leader's state, the others' states and a haze level."""
    if rng.random() < FACE_DECOY_SHARE:
        pose = _facing(rng, decoys[int(rng.integers(len(decoys)))])
        haze = float(HAZE_LEVELS[rng.integers(len(HAZE_LEVELS))])
    else:
        pose, _, haze = sample_scene(rng, camera)
    mx, my = camera.mount_position(*pose)
    leader = _walker(rng, *_in_front(rng, mx, my, pose[2]), rng.random() < LEADER_PRESENT_SHARE)
    placed = [(leader.x, leader.y)] if leader.present else []
    others = []
    for _ in range(OTHERS):
        present = rng.random() < OTHER_PRESENT_SHARE
        # this first draw is always replaced below; it stays because the recorded logs' stream includes it
        x, y = _in_front(rng, mx, my, pose[2])
        for _ in range(PLACEMENT_TRIES):
            if leader.present and rng.random() < BESIDE_LEADER_SHARE:
                d, a = rng.uniform(*BESIDE_M), rng.uniform(-math.pi, math.pi)
                x, y = leader.x + d * math.cos(a), leader.y + d * math.sin(a)
            else:
                x, y = _in_front(rng, mx, my, pose[2])
            if all(math.hypot(x - px, y - py) >= MIN_SEPARATION_M for px, py in placed):
                break
        else:
            present = False  # no room that does not overlap someone: this one stays out of the frame
        if present:
            placed.append((x, y))
        others.append(_walker(rng, x, y, present))
    return pose, leader, others, haze


def log_scene(rng: np.random.Generator, split: str) -> tuple[str, tuple[str, ...], tuple[Clutter, ...]]:
    """One log's people (the leader's id, the others') and its person-like poles: the first draws of its stream."""
    leader_id, other_ids = draw_people(rng, split)
    return leader_id, other_ids, decoy_poles(rng, [appearance(i) for i in (leader_id, *other_ids)])


def _log_stream(seed: int) -> np.random.Generator:
    """The random stream of the log recorded with ``seed`` (its scene first, then its frames)."""
    return np.random.default_rng([seed, 23])


def scene_of_log(seed: int, split: str) -> tuple[str, tuple[str, ...], tuple[Clutter, ...]]:
    """:func:`log_scene` of the log recorded with ``seed`` (what an evaluation needs to know of its poles)."""
    return log_scene(_log_stream(seed), split)


def record_people_log(path: Path, split: str, seed: int, frames: int, settings: RenderSettings) -> Path:
    """Render and write one log of the people protocol (deterministic in ``seed``)."""
    rng = _log_stream(seed)
    leader_id, other_ids, decoys = log_scene(rng, split)
    looks = [appearance(i) for i in (leader_id, *other_ids)]
    clutter = (*DEFAULT_CLUTTER, *decoys)
    camera = WorldConfig().sensors.camera
    renderer = StereoRenderer(camera, settings, clutter)
    meta = DriveLogMeta("people-poses", seed, leader_id, "none", RATE_HZ, other_ids)
    with DriveLogWriter(path, renderer.camera, settings, meta, visibility=True) as writer:
        for start in range(0, frames, BATCH):
            scenes = [sample_frame(rng, camera, decoys) for _ in range(min(BATCH, frames - start))]
            specs = [FrameSpec(*pose, leader, leader_id, haze, seed=seed * 1_000_003 + start + i,
                               others=tuple(zip(others, other_ids)))
                     for i, (pose, leader, others, haze) in enumerate(scenes)]
            for i, (image, (pose, leader, others, _)) in enumerate(zip(renderer.render(specs), scenes)):
                fractions = visible_fractions(camera, *pose, list(zip([leader, *others], looks)), clutter)
                writer.append(image, 0.0, 0.0, bool(fractions[0] >= VISIBLE_FRACTION), (start + i) / RATE_HZ,
                              pose, 0.0, (leader.x, leader.y, leader.heading), leader.present,
                              [(o.x, o.y, o.heading, o.present) for o in others], fractions.tolist())
    return path


def log_people(log: DriveLog) -> tuple[np.ndarray, list[Appearance], np.ndarray]:
    """``(N, P, 2)`` positions, the ``P`` appearances (the leader first) and ``(N, P)`` seen shares of a drive log.

    Raises
    ------
    ConfigError
        For a log without the people's ``visible_fraction`` (not recorded by the people protocol).
    """
    if SERIES not in log.series:
        raise ConfigError(f"{log.path}: no {SERIES} series: detector v2 trains on logs that ray-cast every "
                          "person (ftl record --protocol people)")
    s = log.series
    xy = np.concatenate([s["pedestrian_pose"][:, None, :2], s["others_pose"][..., :2]], axis=1)
    looks = [appearance(i) for i in (log.meta.pedestrian_id, *log.meta.other_ids)]
    return xy, looks, np.asarray(s[SERIES], dtype=np.float64)


def log_strip_targets(log: DriveLog, config: PeopleDetectorConfig) -> np.ndarray:
    """:func:`strip_targets` of every frame of a drive log (its camera, poses and seen shares)."""
    xy, looks, fraction = log_people(log)
    range_m, bearing, column = person_points(log.camera, log.series["vehicle_pose"], xy, looks)
    descriptors = np.array([look.descriptor for look in looks], dtype=np.float32)
    return strip_targets(config, fraction, range_m, bearing, column, descriptors)
