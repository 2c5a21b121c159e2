"""Servo, ESC and the command boundary."""

from __future__ import annotations

import math

import pytest

from vehicle_model.actuators import (
    Command,
    check_command,
    servo_step,
    steering_angle_from_rc,
    throttle_for_speed,
)
from vehicle_model.errors import CommandError
from vehicle_model.params import ActuatorParams, steady_speed
from vehicle_model.pedestrian import WalkPlan
from vehicle_model.world import Pose, World, WorldConfig

AP = ActuatorParams()
STANDING = WalkPlan.from_legs((50.0, 50.0), [])


def drive(command: Command, seconds: float, start: Pose | None = None) -> World:
    world = World(WorldConfig(start=start or Pose()), STANDING)
    world.reset(0)
    for _ in range(int(round(seconds * 15))):
        world.step(command)
    return world


@pytest.mark.parametrize("field, value, message", [
    ("steering", math.nan, r"Command.steering must be finite, got nan"),
    ("steering", 100.5, r"Command.steering must be in \[-100, 100\] RC units, got 100.5"),
    ("throttle", -1.0, r"Command.throttle must be in \[0, 100\] RC units, got -1.0"),
    ("throttle", math.inf, r"Command.throttle must be finite, got inf"),
    ("throttle", "50", r"Command.throttle must be a number, got '50'"),
])
def test_bad_commands_are_rejected_naming_the_field(field, value, message):
    values = {"steering": 0.0, "throttle": 0.0, field: value}
    with pytest.raises(CommandError, match=message):
        check_command(Command(**values))


def test_world_rejects_nan_without_changing_its_state():
    world = World(WorldConfig(), STANDING)
    world.reset(0)
    before = world.state
    with pytest.raises(CommandError, match="steering"):
        world.step(Command(math.nan, 10.0))
    assert world.state == before and world.steps == 0


def test_servo_follows_a_first_order_lag_when_unsaturated():
    small = 0.01  # rad: far below the rate limit
    delta, dt = 0.0, 0.001
    for _ in range(int(AP.servo_time_constant_s / dt)):
        delta = servo_step(delta, small, dt, AP)
    assert delta == pytest.approx(small * (1 - math.exp(-1)), rel=1e-6)


def test_servo_slew_rate_is_limited():
    # a full-lock step: the lag alone would move 0.5 (1 - exp(-dt/tau)) = 6.2 mrad per ms,
    # more than the 5 mrad per ms the rate limit allows, for the first ~20 ms
    delta, dt = 0.0, 0.001
    for _ in range(10):
        delta = servo_step(delta, AP.max_steer_rad, dt, AP)
    assert delta == pytest.approx(AP.servo_rate_radps * 0.010, rel=1e-9)


def test_full_steering_reaches_the_maximum_angle():
    assert steering_angle_from_rc(-100.0, AP) == -AP.max_steer_rad
    world = drive(Command(100.0, 30.0), 2.0)
    assert world.steer_rad == pytest.approx(AP.max_steer_rad, rel=1e-6)


def test_full_throttle_settles_at_the_top_speed_where_drive_balances_drag():
    world = drive(Command(0.0, 100.0), 20.0)
    top = AP.top_speed_mps
    assert top == pytest.approx(3.0, abs=1e-9)  # the documented default
    assert AP.max_drive_accel_mps2 == pytest.approx(AP.drag_linear_per_s * top + AP.drag_quadratic_per_m * top**2)
    assert world.state[3] == pytest.approx(top, rel=1e-4)


@pytest.mark.parametrize("speed", [0.6, 1.2, 2.0])
def test_throttle_for_speed_inverts_the_esc(speed):
    throttle = throttle_for_speed(speed, AP)
    assert steady_speed(throttle / 100, AP) == pytest.approx(speed, rel=1e-9)
    world = drive(Command(0.0, throttle), 25.0)
    assert world.state[3] == pytest.approx(speed, rel=1e-3)


def test_zero_throttle_brakes_to_rest_without_reversing():
    world = World(WorldConfig(start=Pose(speed=2.5)), STANDING)
    world.reset(0)
    speeds = []
    for _ in range(60):
        world.step(Command(0.0, 0.0))
        speeds.append(world.state[3])
    assert min(speeds) >= 0.0
    assert speeds[-1] < 0.01
    assert all(b <= a + 1e-12 for a, b in zip(speeds, speeds[1:]))


def test_emergency_stop_brakes_harder_than_coasting():
    def stopping_distance(estop: bool) -> float:
        world = World(WorldConfig(start=Pose(speed=2.5)), STANDING)
        world.reset(0)
        for _ in range(60):
            world.step(Command(0.0, 0.0, emergency_stop=estop))
        return world.state[0]

    assert stopping_distance(True) < 0.6 * stopping_distance(False)
