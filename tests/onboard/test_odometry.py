"""Odometry from the board's encoder: speed from the edge period, distance across the counter's wrap and a board
restart, yaw rate from the kinematic bicycle by hand; the simulated car's encoder edges against kinematics."""

from __future__ import annotations

import math

import pytest

from onboard import protocol
from onboard.calibration import Calibration, load_calibration
from onboard.odometry import WheelOdometry
from onboard.simcar import EncoderWheel
from vehicle_model.errors import ConfigError
from vehicle_model.params import ActuatorParams, VehicleParams


def telemetry(edges: int, period_us: int, steering_us: int = 1500) -> protocol.Telemetry:
    return protocol.Telemetry(1, steering_us, 1600, 1, 0, 10, protocol.STATE_RUNNING, 7, 0, edges, period_us)


def test_the_speed_is_one_edge_over_the_period_and_zero_while_the_wheel_stands():
    odometry = WheelOdometry(Calibration(encoder_m_per_edge=0.025))
    assert odometry.update(telemetry(10, 12_500)).speed_mps == pytest.approx(2.0)
    assert odometry.update(telemetry(10, 0)).speed_mps == 0.0


def test_the_yaw_rate_is_the_kinematic_bicycles_at_the_applied_steering():
    cal, vehicle, actuators = Calibration(), VehicleParams(), ActuatorParams()
    odometry = WheelOdometry(cal)
    steering_us = cal.steering_us(50.0)  # half left
    odo = odometry.update(telemetry(0, 10_000, steering_us))  # 0.02 m / 10 ms = 2 m/s
    delta = 0.5 * actuators.max_steer_rad
    beta = math.atan(vehicle.cog_to_rear_m / vehicle.wheelbase_m * math.tan(delta))  # slip angle at the CoG
    assert odo.yaw_rate_radps == pytest.approx(2.0 * math.sin(beta) / vehicle.cog_to_rear_m, rel=1e-9)
    right = odometry.update(telemetry(0, 10_000, cal.steering_us(-50.0)))
    assert right.yaw_rate_radps == pytest.approx(-odo.yaw_rate_radps, rel=1e-3)  # 1 us rounding of the pulse


def test_the_distance_counts_on_across_the_counters_wrap_and_a_board_that_restarted():
    odometry = WheelOdometry(Calibration(encoder_m_per_edge=0.5))
    assert math.isnan(odometry.distance_m)
    odometry.update(telemetry(0xFFFF_FFFE, 1000))
    odometry.update(telemetry(3, 1000))  # 5 edges across the wrap
    assert odometry.distance_m == pytest.approx(2.5)
    odometry.update(telemetry(1000, 1000))
    odometry.update(telemetry(4, 1000))  # the board restarted and counted 4 edges since
    assert odometry.distance_m == pytest.approx((5 + 997 + 4) * 0.5)


def test_a_calibration_without_an_encoder_or_with_a_bad_one():
    assert Calibration(encoder_m_per_edge=None).encoder_m_per_edge is None
    with pytest.raises(ValueError, match="no encoder"):
        WheelOdometry(Calibration(encoder_m_per_edge=None))
    for bad in (0.0, -0.01, math.nan, True, "0.02"):
        with pytest.raises(ConfigError, match="encoder_m_per_edge"):
            Calibration(encoder_m_per_edge=bad)


def test_a_calibration_file_says_null_for_a_car_without_an_encoder(tmp_path):
    path = tmp_path / "car.yaml"
    path.write_text("encoder_m_per_edge: null\n")
    assert load_calibration(path).encoder_m_per_edge is None
    path.write_text("encoder_m_per_edge: -1\n")
    with pytest.raises(ConfigError, match="encoder_m_per_edge = -1"):
        load_calibration(path)


def test_the_simulated_encoder_gives_one_edge_per_length_at_the_times_kinematics_says():
    wheel = EncoderWheel(0.1)
    # constant 1 m/s for 0.25 s: edges at 0.1 and 0.2 s, then 0.05 m carried into the next step
    assert wheel.edges(0.0, 0.25, 1.0, 1.0) == pytest.approx([0.1, 0.2])
    assert wheel.edges(0.25, 0.25, 1.0, 1.0) == pytest.approx([0.3, 0.4, 0.5])
    # from rest with 2 m/s^2: s = t^2, so the edges at sqrt(0.1), sqrt(0.2), ...
    wheel = EncoderWheel(0.1)
    times = wheel.edges(0.0, 1.0, 0.0, 2.0)
    assert times == pytest.approx([math.sqrt(0.1 * k) for k in range(1, 11)])
    assert EncoderWheel(0.1).edges(0.0, 1.0, 0.0, 0.0) == []
    assert len(EncoderWheel(0.1).edges(0.0, 1.0, -1.0, -1.0)) == 10  # one channel: backwards looks the same

