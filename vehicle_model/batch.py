"""Many worlds stepped at once with numpy, for sweeps and data generation.

The physics are the same functions as :class:`~vehicle_model.world.World`'s,
evaluated on arrays of shape ``(n,)``.  Noise comes from one generator for
the whole batch, so a batched world's noise is not that of a single world
with the same seed; with noise switched off both integrate identically.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from vehicle_model.actuators import esc_acceleration, steering_angle_from_rc
from vehicle_model.backend import NUMPY
from vehicle_model.dynamics import dynamics_for, initial_state, yaw_rate_of
from vehicle_model.errors import CommandError, ConfigError
from vehicle_model.integrators import rk4_step, substeps
from vehicle_model.pedestrian import BatchWalker, WalkPlan
from vehicle_model.world import WorldConfig, seed_streams


@dataclass(frozen=True)
class BatchObservation:
    """Observations of ``n`` worlds at one instant (arrays of shape ``(n,)``).

    ``detected`` is False where there is no detection; ``range_m`` and
    ``bearing_rad`` are NaN there.
    """

    t_s: float
    speed_mps: np.ndarray
    yaw_rate_radps: np.ndarray
    detected: np.ndarray
    range_m: np.ndarray
    bearing_rad: np.ndarray


def _check_array(name: str, values: np.ndarray, low: float, high: float, n: int) -> np.ndarray:
    values = np.asarray(values, dtype=float)
    if values.shape != (n,):
        raise CommandError(f"{name} must have shape ({n},), got {values.shape}")
    bad = ~np.isfinite(values) | (values < low) | (values > high)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise CommandError(f"{name}[{i}] must be finite and in [{low:g}, {high:g}] RC units, got {values[i]!r}")
    return values


class BatchWorld:
    """``n`` independent worlds sharing one :class:`WorldConfig`.

    Parameters
    ----------
    config
        Shared parameters and start pose.
    plans
        One walk plan per world.
    """

    def __init__(self, config: WorldConfig, plans: Sequence[WalkPlan]) -> None:
        if len(plans) == 0:
            raise ConfigError("BatchWorld needs at least one walk plan")
        self.config = config
        self.plans = list(plans)
        self.n = len(self.plans)
        self._dynamics = dynamics_for(config.vehicle)
        self._substeps, self._dt = substeps(config.control_period_s, config.physics_max_step_s)
        self._latency_steps = config.sensors.latency_steps(config.control_period_s)
        self._point_height = np.array([p.appearance.detection_height_m for p in self.plans])
        self._seeded = False

    def _rhs(self, state: tuple, inputs: tuple) -> tuple:
        delta, drive, brake = inputs
        accel = esc_acceleration(drive, brake, state[3], self.config.actuators, NUMPY)
        return self._dynamics(state, (delta, accel), self.config.vehicle, NUMPY)

    def reset(self, seed: int) -> BatchObservation:
        """Start every world; the same seed gives the same batch, bit for bit."""
        (self._rng,) = seed_streams(seed, 1)
        s, n = self.config.start, self.n
        self._walker = BatchWalker(self.plans)
        self.state = initial_state(np.full(n, s.x), np.full(n, s.y), np.full(n, s.yaw),
                                   np.full(n, s.speed), self.config.vehicle)
        self.steer_rad = np.zeros(n)
        self.drive = np.zeros(n)
        self.t_s = 0.0
        self.steps = 0
        self._pending: list[tuple[np.ndarray, ...]] = []
        self._seeded = True
        self._sense()
        return self.observe()

    def step(self, steering: np.ndarray, throttle: np.ndarray,
             emergency_stop: np.ndarray | None = None) -> BatchObservation:
        """Apply one command per world (RC units, arrays ``(n,)``) for one control period."""
        if not self._seeded:
            raise ConfigError("BatchWorld.step called before BatchWorld.reset(seed)")
        n, ap, dt = self.n, self.config.actuators, self._dt
        steering = _check_array("steering", steering, -100.0, 100.0, n)
        throttle = _check_array("throttle", throttle, 0.0, 100.0, n)
        estop = np.zeros(n, dtype=bool) if emergency_stop is None else np.asarray(emergency_stop, bool)
        target = steering_angle_from_rc(steering, ap)
        coasting = throttle < ap.throttle_deadband_rc
        drive_target = np.where(coasting | estop, 0.0, throttle / 100.0)
        brake = np.where(estop, ap.emergency_brake_decel_mps2, np.where(coasting, ap.brake_decel_mps2, 0.0))
        servo_gain = 1.0 - np.exp(-dt / ap.servo_time_constant_s)
        esc_gain = 1.0 - np.exp(-dt / ap.esc_time_constant_s)
        limit = ap.servo_rate_radps * dt
        state, delta, drive = self.state, self.steer_rad, self.drive
        for _ in range(self._substeps):
            delta = delta + np.clip((target - delta) * servo_gain, -limit, limit)
            drive = drive + (drive_target - drive) * esc_gain
            state = rk4_step(self._rhs, state, (delta, drive, brake), dt)
            state = state[:3] + (np.maximum(state[3], 0.0),) + state[4:]
        self.state, self.steer_rad, self.drive = state, delta, drive
        self.steps += 1
        self.t_s = self.steps * self.config.control_period_s
        self._sense()
        return self.observe()

    def _sense(self) -> None:
        sp, cam, n = self.config.sensors, self.config.sensors.camera, self.n
        x, y, yaw, v = self.state[:4]
        px, py, _, _, present = self._walker.at(self.t_s)
        self.pedestrian_xy = (px, py)
        self.pedestrian_present = present
        yaw_rate = yaw_rate_of(self.state, self.steer_rad, self.config.vehicle, NUMPY)
        noise = self._rng.standard_normal((4, n))
        u = self._rng.random(n)
        self._odometry = (v + sp.noise_scale * sp.speed_noise_mps * noise[0],
                          yaw_rate + sp.noise_scale * sp.yaw_rate_noise_radps * noise[1])
        fwd, left = cam.relative(x, y, yaw, px, py, NUMPY)
        rng_m, bearing = cam.range_bearing(fwd, left, NUMPY)
        detected = (present & cam.in_view(fwd, left, self._point_height, NUMPY)
                    & (u < sp.detection_probability(rng_m)))
        measured_range = np.where(detected, rng_m + sp.range_sigma_m(rng_m) * noise[2], np.nan)
        measured_bearing = np.where(detected, bearing + sp.noise_scale * sp.bearing_noise_rad * noise[3], np.nan)
        self._pending.append((detected, measured_range, measured_bearing))
        if len(self._pending) > self._latency_steps + 1:
            self._pending.pop(0)

    def observe(self) -> BatchObservation:
        """Observations of all worlds now (detections delayed by the latency)."""
        if len(self._pending) == self._latency_steps + 1:
            detected, rng_m, bearing = self._pending[0]
        else:
            detected = np.zeros(self.n, dtype=bool)
            rng_m = bearing = np.full(self.n, np.nan)
        return BatchObservation(self.t_s, self._odometry[0], self._odometry[1], detected, rng_m, bearing)
