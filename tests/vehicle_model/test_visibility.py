"""Ray-cast visibility against hand-computed cases, and the detector listing everyone without naming the leader."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from vehicle_model.actuators import Command
from vehicle_model.camera import StereoCamera
from vehicle_model.pedestrian import APPEARANCES, PedestrianState, WalkPlan, Waypoint
from vehicle_model.scene import Clutter
from vehicle_model.sensors import Detection, Observation, Odometry, SensorParams
from vehicle_model.visibility import SAMPLE_ACROSS, SAMPLE_HEIGHTS, visible, visible_fractions
from vehicle_model.world import World, WorldConfig

CAM = StereoCamera()
A, C = APPEARANCES["A"], APPEARANCES["C"]


def standing(x: float, y: float) -> PedestrianState:
    return PedestrianState(x, y, 0.0, 0.0, True)


def heights_in_view(distance_m: float, height_m: float) -> int:
    """Sample heights of a person ``distance_m`` straight ahead of the mount inside the vertical view (by hand)."""
    half = math.atan(CAM.height_px / (2 * CAM.fy_px))
    return sum(abs(math.atan2(h * height_m - CAM.height_m, distance_m) - CAM.pitch_rad) <= half
               for h in SAMPLE_HEIGHTS)


def ahead(distance_m: float) -> float:
    """World x of a point ``distance_m`` ahead of the mount of a car at the origin facing +x."""
    return CAM.forward_offset_m + distance_m


def test_a_person_alone_straight_ahead_shows_the_rows_inside_the_vertical_view():
    fraction = visible_fractions(CAM, 0.0, 0.0, 0.0, [(standing(ahead(1.5), 0.0), A)])
    rows = heights_in_view(1.5, A.height_m)
    assert 0 < rows < len(SAMPLE_HEIGHTS)  # the head is above the view at 1.5 m: a real partial case
    assert fraction[0] == pytest.approx(rows / len(SAMPLE_HEIGHTS))


def test_a_person_of_the_same_size_halfway_hides_the_leader_completely():
    # the blocker's half-angle asin(0.25 / 1.5) = 9.6 deg covers the leader's +-3.5 deg; its top is above every ray
    people = [(standing(ahead(3.0), 0.0), A), (standing(ahead(1.5), 0.0), C)]
    fractions = visible_fractions(CAM, 0.0, 0.0, 0.0, people)
    assert fractions[0] == 0.0 and fractions[1] > 0.3
    assert visible(CAM, 0.0, 0.0, 0.0, people).tolist() == [False, True]
    # one metre to the side it hides nothing
    aside = [(standing(ahead(3.0), 0.0), A), (standing(ahead(1.5), 1.0), C)]
    assert visible_fractions(CAM, 0.0, 0.0, 0.0, aside)[0] == pytest.approx(heights_in_view(3.0, A.height_m) / 5)


def test_a_low_wall_halfway_hides_the_rows_below_the_line_over_its_top():
    # rays to the sample points cross the wall at half the distance, at height 0.35 + (z - 0.35) / 2: a
    # 0.5 m wall hides the points with z <= 0.65 m, i.e. heights 0.1 and 0.3 of 1.80 m
    wall = Clutter("wall", ahead(1.5), -2.0, 0.5, x1=ahead(1.5), y1=2.0)
    hidden_rows = sum(h * A.height_m <= 0.35 + 2 * (0.5 - 0.35) for h in SAMPLE_HEIGHTS)
    assert hidden_rows == 2
    fraction = visible_fractions(CAM, 0.0, 0.0, 0.0, [(standing(ahead(3.0), 0.0), A)], [wall])[0]
    in_view_rows = heights_in_view(3.0, A.height_m)
    low_in_view = sum(abs(math.atan2(h * A.height_m - CAM.height_m, 3.0) - CAM.pitch_rad)
                      <= math.atan(CAM.height_px / (2 * CAM.fy_px)) for h in SAMPLE_HEIGHTS[:hidden_rows])
    assert fraction == pytest.approx((in_view_rows - low_in_view) / len(SAMPLE_HEIGHTS))
    tall = dataclasses.replace(wall, height_m=3.0)
    assert visible_fractions(CAM, 0.0, 0.0, 0.0, [(standing(ahead(3.0), 0.0), A)], [tall])[0] == 0.0


def test_a_pole_hides_one_column_of_points():
    # a thin pole right on the line of sight hides the middle column only (the others pass >= 0.09 m to its side)
    pole = Clutter("pole", ahead(1.5), 0.0, 2.5, radius_m=0.03)
    fraction = visible_fractions(CAM, 0.0, 0.0, 0.0, [(standing(ahead(3.0), 0.0), A)], [pole])[0]
    rows = heights_in_view(3.0, A.height_m)
    assert fraction == pytest.approx(rows * (len(SAMPLE_ACROSS) - 1) / 25)


def test_someone_absent_or_behind_the_camera_is_not_visible():
    gone = PedestrianState(ahead(3.0), 0.0, 0.0, 0.0, False)
    assert visible_fractions(CAM, 0.0, 0.0, 0.0, [(gone, A), (standing(-3.0, 0.0), C)]).tolist() == [0.0, 0.0]


LEADER = WalkPlan.from_legs((ahead(3.0), 0.0), [Waypoint(ahead(3.0), 0.001, 0.001)])
BLOCKER = WalkPlan.from_legs((ahead(1.6), 0.0), [Waypoint(ahead(1.6), 0.001, 0.001)], pedestrian_id="C")
LOOKALIKE = WalkPlan.from_legs((ahead(2.4), 0.9), [Waypoint(ahead(2.4), 0.901, 0.001)],
                               pedestrian_id="A-lookalike")


def _world(others, occlusion: bool, dropout: float = 0.0) -> World:
    sensors = SensorParams(occlusion=occlusion, dropout_prob=dropout, latency_s=0.0)
    return World(WorldConfig(sensors=sensors), LEADER, others=others)


def test_the_detector_lists_everyone_nearest_first_and_names_nobody():
    world = _world([LOOKALIKE], occlusion=False)
    obs = world.reset(0)
    assert len(obs.detections) == 2 and obs.detection is obs.detections[0]
    ranges = [d.range_m for d in obs.detections]
    assert ranges == sorted(ranges) and ranges[0] == pytest.approx(math.hypot(2.4, 0.9), abs=0.3)
    assert {f.name for f in dataclasses.fields(Detection)}.isdisjoint({"id", "pedestrian_id", "leader", "track"})


def test_descriptors_tell_a_bystander_from_the_leader_but_a_look_alike_only_on_average():
    world = _world([LOOKALIKE, dataclasses.replace(BLOCKER, ys_m=BLOCKER.ys_m - 1.5)], occlusion=False)
    obs = world.reset(1)
    by_range: dict[int, list] = {0: [], 1: [], 2: []}
    true = {0: np.array(A.descriptor)}
    for _ in range(60):
        for d in obs.detections:  # sorted by range: the look-alike (2.6 m) is nearer than the leader (3 m)
            k = int(np.argmin([abs(d.range_m - r) for r in (3.0, math.hypot(2.4, 0.9), math.hypot(1.6, 1.5))]))
            by_range[k].append(np.array(d.descriptor))
        obs = world.step(Command(0.0, 0.0))
    leader, lookalike, bystander = (np.mean(by_range[k], axis=0) for k in range(3))
    single = np.linalg.norm(np.array(by_range[1]) - true[0], axis=1)
    assert np.linalg.norm(bystander - true[0]) > 0.5          # C is far from A in every frame
    assert np.linalg.norm(leader - true[0]) < 0.03            # 60 frames average the noise away
    assert 0.06 < np.linalg.norm(lookalike - true[0]) < 0.14  # ... but not the look-alike's 0.1 difference
    assert (single < 0.1).mean() > 0.1                        # a single frame often cannot tell


def test_with_occlusion_on_a_person_in_front_hides_the_leader_from_the_detector():
    hidden = _world([BLOCKER], occlusion=True).reset(0)
    assert len(hidden.detections) == 1 and hidden.detection.range_m == pytest.approx(1.6, abs=0.2)
    seen = _world([BLOCKER], occlusion=False).reset(0)
    assert len(seen.detections) == 2
    world = _world([BLOCKER], occlusion=True)
    world.reset(0)
    assert not world.leader_seen()
    assert _world([], occlusion=True).reset(0).detection.range_m == pytest.approx(3.0, abs=0.3)


def test_an_observation_built_with_one_detection_lists_it():
    det = Detection(2.0, 0.1, 0.0)
    assert Observation(0.0, Odometry(0.0, 0.0), det).detections == (det,)
    assert Observation(0.0, Odometry(0.0, 0.0)).detections == ()
