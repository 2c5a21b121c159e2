"""The car's odometry from its board: speed and distance from the wheel encoder, yaw rate from the steering.

The board counts the encoder's edges and times the last two (TELEM's
``odo_edges`` and ``odo_period_us``, firmware header); the calibration's
``encoder_m_per_edge`` makes metres of them.  The car has no IMU, so the yaw
rate is the kinematic bicycle's (:func:`vehicle_model.dynamics.yaw_rate_of`)
at that speed and the front-wheel angle of the steering pulse the board
applies (the servo's lag behind its pulse is not modelled).  A single
encoder channel has no direction: the speed is never negative (the project's
cars never reverse).

Noise: the speed is the last edge period's, so it lags by up to one period
and is quantised by the board's 4 us clock (0.02 m per edge at 2 m/s: 10 ms
periods, 0.04% steps); the distance is quantised by one edge.  The yaw rate
carries the servo lag and the kinematic model's error (no tyre slip).
"""

from __future__ import annotations

import dataclasses
import math

from onboard import protocol
from onboard.calibration import Calibration
from vehicle_model.actuators import steering_angle_from_rc
from vehicle_model.dynamics import yaw_rate_of
from vehicle_model.params import ActuatorParams, VehicleParams
from vehicle_model.sensors import Odometry


class WheelOdometry:
    """Odometry from the board's telemetry, for a car whose calibration declares its encoder.

    Parameters
    ----------
    calibration
        The car's calibration (``encoder_m_per_edge``, the steering pulses).
    vehicle, actuators
        The car's geometry and servo (their defaults: the paper's car).
    """

    def __init__(self, calibration: Calibration, vehicle: VehicleParams | None = None,
                 actuators: ActuatorParams | None = None) -> None:
        if calibration.encoder_m_per_edge is None:
            raise ValueError("the calibration declares no encoder (encoder_m_per_edge: null)")
        self.calibration, self.metres_per_edge = calibration, calibration.encoder_m_per_edge
        self.vehicle = dataclasses.replace(vehicle or VehicleParams(), model="kinematic")
        self.actuators = actuators or ActuatorParams()
        self._last: int | None = None  # the count of the last telemetry seen (None: none yet)
        self._edges = 0

    def speed_mps(self, telemetry: protocol.Telemetry) -> float:
        """Forward speed, m/s: one edge's length over the last edge period (0 while the wheel stands)."""
        if telemetry.odo_period_us <= 0:
            return 0.0
        return self.metres_per_edge / (telemetry.odo_period_us * 1e-6)

    def yaw_rate_radps(self, telemetry: protocol.Telemetry, speed_mps: float) -> float:
        """The kinematic bicycle's yaw rate at ``speed_mps`` and the applied steering pulse's wheel angle, rad/s."""
        steering_rc = self.calibration.command(telemetry.steering_us, telemetry.throttle_us, telemetry.state).steering
        delta = steering_angle_from_rc(steering_rc, self.actuators)
        return float(yaw_rate_of((0.0, 0.0, 0.0, speed_mps), delta, self.vehicle))

    def update(self, telemetry: protocol.Telemetry) -> Odometry:
        """The odometry of one telemetry frame; the distance counts on (across the wrap, and a board that restarted)."""
        if self._last is None:
            self._last = telemetry.odo_edges
        step = (telemetry.odo_edges - self._last) & 0xFFFFFFFF
        # a count that went back is a board that restarted (its count from 0), not a wrap
        self._edges += step if step < 0x8000_0000 else telemetry.odo_edges
        self._last = telemetry.odo_edges
        speed = self.speed_mps(telemetry)
        return Odometry(speed, self.yaw_rate_radps(telemetry, speed))

    @property
    def distance_m(self) -> float:
        """Distance driven since the first telemetry this object saw, m (NaN before it)."""
        return math.nan if self._last is None else self._edges * self.metres_per_edge
