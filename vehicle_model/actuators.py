"""RC commands and the actuators that turn them into wheel angle and acceleration.

This is the one place where the paper's RC units meet physical units:
steering in [-100, 100] (+100 = full left) and throttle in [0, 100]
(forward only; below the dead-band the ESC brakes).  Every function that is
evaluated inside the integration works on floats, numpy arrays and casadi
symbols alike.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from vehicle_model.backend import Ops, ops_for
from vehicle_model.errors import CommandError
from vehicle_model.params import ActuatorParams

STEERING_RANGE_RC = (-100.0, 100.0)
THROTTLE_RANGE_RC = (0.0, 100.0)


@dataclass(frozen=True)
class Command:
    """One control command in the RC units the paper logs.

    Attributes
    ----------
    steering
        RC steering in [-100, 100]; +100 is full left.
    throttle
        RC throttle in [0, 100]; forward only.
    emergency_stop
        Ask the ESC for its hardest brake (the paper's emergency stop).
    """

    steering: float
    throttle: float
    emergency_stop: bool = False


def saturate(command: Command) -> Command:
    """The command with steering and throttle clipped into their RC ranges (floats, a bool e-stop)."""
    return Command(
        min(max(float(command.steering), STEERING_RANGE_RC[0]), STEERING_RANGE_RC[1]),
        min(max(float(command.throttle), THROTTLE_RANGE_RC[0]), THROTTLE_RANGE_RC[1]),
        bool(command.emergency_stop),
    )


def check_command(command: Command) -> Command:
    """Reject a command that is not finite or is out of range.

    Raises
    ------
    CommandError
        Naming the field and the value.
    """
    if not isinstance(command, Command):
        raise CommandError(f"expected a Command, got {type(command).__name__}: {command!r}")
    for name, (low, high) in (("steering", STEERING_RANGE_RC), ("throttle", THROTTLE_RANGE_RC)):
        value = getattr(command, name)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise CommandError(f"Command.{name} must be a number, got {value!r}")
        if not math.isfinite(value):
            raise CommandError(f"Command.{name} must be finite, got {value!r}")
        if not low <= value <= high:
            raise CommandError(f"Command.{name} must be in [{low:g}, {high:g}] RC units, got {value!r}")
    return command


def steering_angle_from_rc(steering_rc: Any, params: ActuatorParams) -> Any:
    """Servo target angle for an RC steering value, rad (positive = left)."""
    return steering_rc * (params.max_steer_rad / 100.0)


def rc_from_steering_angle(delta_rad: Any, params: ActuatorParams) -> Any:
    """RC steering value whose servo target is ``delta_rad`` (not clipped)."""
    return delta_rad * (100.0 / params.max_steer_rad)


def servo_step(delta: Any, target: Any, dt: float, params: ActuatorParams,
               ops: Ops | None = None) -> Any:
    """Advance the steering servo by ``dt``: first-order lag, then the rate limit.

    Parameters
    ----------
    delta
        Current wheel angle, rad.
    target
        Commanded wheel angle, rad.
    dt
        Step, s.
    """
    ops = ops or ops_for(delta, target)
    gain = 1.0 - math.exp(-dt / params.servo_time_constant_s)
    limit = params.servo_rate_radps * dt
    return delta + ops.clip((target - delta) * gain, -limit, limit)


def esc_drive_and_brake(throttle_rc: float, emergency_stop: bool,
                        params: ActuatorParams) -> tuple[float, float]:
    """What the ESC makes of a throttle command: drive fraction in [0, 1] and brake, m/s^2."""
    if emergency_stop:
        return 0.0, params.emergency_brake_decel_mps2
    if throttle_rc < params.throttle_deadband_rc:
        return 0.0, params.brake_decel_mps2
    return throttle_rc / 100.0, 0.0


def esc_lag_step(drive: Any, target: Any, dt: float, params: ActuatorParams) -> Any:
    """Advance the motor's first-order response to the drive fraction by ``dt``."""
    return drive + (target - drive) * (1.0 - math.exp(-dt / params.esc_time_constant_s))


def esc_acceleration(drive: Any, brake_mps2: Any, v: Any, params: ActuatorParams,
                     ops: Ops | None = None) -> Any:
    """Longitudinal acceleration from motor, drag and brake, m/s^2.

    Parameters
    ----------
    drive
        Motor drive fraction in [0, 1] (after the ESC's lag).
    brake_mps2
        Brake deceleration requested, m/s^2; it fades out below
        ``brake_speed_scale_mps`` so the car stops without reversing.
    v
        Forward speed, m/s (>= 0).
    """
    ops = ops or ops_for(drive, v)
    return (
        params.max_drive_accel_mps2 * drive
        - params.drag_linear_per_s * v
        - params.drag_quadratic_per_m * v * v
        - brake_mps2 * ops.tanh(v / params.brake_speed_scale_mps)
    )


def throttle_for_acceleration(accel_mps2: float, speed_mps: float, params: ActuatorParams) -> float:
    """RC throttle that gives ``accel_mps2`` at ``speed_mps`` once the motor has settled.

    Inverts :func:`esc_acceleration` without the brake; the result is clipped
    to [0, 100], so a deceleration stronger than the drag alone gives 0
    (below the dead-band, where the ESC brakes).
    """
    v = max(0.0, float(speed_mps))
    drive = (accel_mps2 + params.drag_linear_per_s * v + params.drag_quadratic_per_m * v * v) \
        / params.max_drive_accel_mps2
    return min(100.0, max(0.0, 100.0 * drive))


def throttle_for_speed(speed_mps: float, params: ActuatorParams) -> float:
    """RC throttle whose steady speed is ``speed_mps`` (feed-forward), clipped to [0, 100]."""
    return throttle_for_acceleration(0.0, speed_mps, params)


def stopping_distance_m(speed_mps: float, reaction_s: float, params: ActuatorParams) -> float:
    """Distance a car at ``speed_mps`` covers from seeing an obstacle to standing still, m.

    ``reaction_s`` at speed (the detector's latency, say), then the ESC's lag
    (``esc_time_constant_s``) at speed, then the brake's
    ``brake_decel_mps2`` (drag only helps, and is left out).
    """
    return speed_mps * (reaction_s + params.esc_time_constant_s) + speed_mps ** 2 / (2.0 * params.brake_decel_mps2)
