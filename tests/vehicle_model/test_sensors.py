"""Camera geometry, detector visibility and noise statistics, latency."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from vehicle_model.actuators import Command
from vehicle_model.camera import StereoCamera
from vehicle_model.pedestrian import PedestrianState, WalkPlan
from vehicle_model.sensors import SensorParams, VehicleTruth, measure_detection
from vehicle_model.world import World, WorldConfig

CAM = StereoCamera()
HIP = 0.9  # m, the detection point of pedestrian A
CAR = VehicleTruth(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


def detect_many(params: SensorParams, px: float, py: float, n: int = 4000, present: bool = True):
    rng = np.random.default_rng(1)
    ped = PedestrianState(px, py, 0.0, 0.0, present)
    return [measure_detection(params, CAR, ped, HIP, 0.0, rng) for _ in range(n)]


def test_projection_of_a_point_ahead_lands_on_the_principal_point_row_and_column():
    level = dataclasses.replace(CAM, pitch_rad=0.0)
    u, v, depth = level.project(4.0, level.baseline_m / 2, level.height_m, "left")
    assert (u, v, depth) == pytest.approx((*level.principal_point, 4.0))


@pytest.mark.parametrize("z", [0.8, 2.0, 5.0, 9.0])
def test_disparity_is_focal_length_times_baseline_over_depth(z):
    cam = dataclasses.replace(CAM, pitch_rad=0.0)
    ul, vl, _ = cam.project(z, 0.3, 1.0, "left")
    ur, vr, _ = cam.project(z, 0.3, 1.0, "right")
    assert ul - ur == pytest.approx(cam.fx_px * cam.baseline_m / z, rel=1e-12)
    assert vl == pytest.approx(vr)


def test_pixel_offset_matches_the_pinhole_model():
    cam = dataclasses.replace(CAM, pitch_rad=0.0)
    u, v, _ = cam.project(3.0, -0.5 + cam.baseline_m / 2, cam.height_m - 0.2, "left")
    cx, cy = cam.principal_point
    assert u == pytest.approx(cx + cam.fx_px * 0.5 / 3.0)
    assert v == pytest.approx(cy + cam.fy_px * 0.2 / 3.0)


def test_scaled_camera_keeps_the_field_of_view():
    small = CAM.scaled(128, 64)
    assert small.hfov_rad == pytest.approx(CAM.hfov_rad)
    assert small.vfov_rad == pytest.approx(CAM.vfov_rad)


def quiet(**changes) -> SensorParams:
    return SensorParams(dropout_prob=0.0, **changes)


@pytest.mark.parametrize("px, py, why", [
    (3.0, 3.0 * math.tan(CAM.hfov_rad / 2 + 0.05), "beyond the horizontal field of view"),
    (-2.0, 0.0, "behind the camera"),
    (CAM.forward_offset_m + CAM.max_range_m + 0.5, 0.0, "beyond the depth range"),
    (CAM.forward_offset_m + 0.3, 0.0, "closer than the minimum range"),
])
def test_no_detection_outside_the_field_of_view(px, py, why):
    assert all(d is None for d in detect_many(quiet(), px, py, 200)), why


def test_detected_inside_the_field_of_view_and_not_once_gone():
    assert all(d is not None for d in detect_many(quiet(), 4.0, 1.0, 200))
    assert all(d is None for d in detect_many(quiet(), 4.0, 1.0, 200, present=False))


def test_range_noise_grows_with_range_squared_as_stereo_predicts():
    params = quiet(noise_scale=1.0)
    for z in (2.0, 4.0, 8.0):
        ranges = np.array([d.range_m for d in detect_many(params, CAM.forward_offset_m + z, 0.0)])
        # sigma_z = z^2 sigma_d / (f b), plus the floor
        expected = params.range_noise_floor_m + z * z * params.disparity_noise_px / (CAM.fx_px * CAM.baseline_m)
        assert ranges.std() == pytest.approx(expected, rel=0.06)
        assert ranges.mean() == pytest.approx(z, abs=4 * expected / math.sqrt(len(ranges)))


def test_bearing_noise_and_value():
    params = quiet()
    bearings = np.array([d.bearing_rad for d in detect_many(params, CAM.forward_offset_m + 4.0, 1.0)])
    assert bearings.mean() == pytest.approx(math.atan2(1.0, 4.0), abs=1e-3)
    assert bearings.std() == pytest.approx(params.bearing_noise_rad, rel=0.06)


@pytest.mark.parametrize("dropout, haze", [(0.2, 0.0), (0.0, 0.1), (0.1, 0.05)])
def test_detection_rate_follows_dropout_and_haze_extinction(dropout, haze):
    z = 5.0
    params = SensorParams(dropout_prob=dropout, haze_extinction_per_m=haze)
    rate = np.mean([d is not None for d in detect_many(params, CAM.forward_offset_m + z, 0.0)])
    expected = (1 - dropout) * math.exp(-haze * z)
    assert rate == pytest.approx(expected, abs=4 * math.sqrt(expected * (1 - expected) / 4000) + 1e-9)


def test_detections_arrive_after_the_latency_with_their_frame_time():
    params = quiet(latency_s=0.2)
    world = World(WorldConfig(sensors=params), WalkPlan.from_legs((3.0, 0.0), []))
    obs = [world.reset(0)]
    for _ in range(10):
        obs.append(world.step(Command(0.0, 0.0)))
    delay = params.latency_steps(world.config.control_period_s)
    assert delay == 3
    assert all(o.detection is None for o in obs[:delay])
    for o in obs[delay:]:
        assert o.t_s - o.detection.stamp_s == pytest.approx(delay / 15)
