"""Common frame of the classical followers: tracker in, lost-target policy around.

A classical follower sees the pedestrian only through the detector and its
own odometry.  Each control period it updates the
:class:`~followers.tracking.PedestrianTracker`, asks the
:class:`~followers.lost_target.LostTargetPolicy` for the mode, and either
applies its own control law to the track (``track`` and ``forecast``) or the
policy's search/stop command.
"""

from __future__ import annotations

import abc
import math
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from followers.contract import BaseFollower, FollowerSettings
from followers.lost_target import MODES, LostTargetParams, LostTargetPolicy
from followers.tracking import PedestrianTracker, TargetView, TrackerParams
from followers.tunables import Tunable
from vehicle_model.actuators import Command, rc_from_steering_angle, saturate, throttle_for_speed
from vehicle_model.errors import FollowerError
from vehicle_model.sensors import Observation, Sensor, SensorParams
from vehicle_model.validation import require_non_negative, require_positive


def steering_rc_for_curvature(curvature_per_m: float, wheelbase_m: float, follower: BaseFollower) -> float:
    """RC steering whose kinematic path curvature is ``curvature_per_m`` (rear-axle reference)."""
    return rc_from_steering_angle(math.atan(wheelbase_m * curvature_per_m), follower.actuators)


def steering_rc_for_yaw_rate(yaw_rate_radps: float, speed_mps: float, guard_speed_mps: float,
                            follower: BaseFollower) -> float:
    """RC steering of a unicycle law's yaw rate at a speed, guarded at low speed.

    A unicycle turns on the spot; a car cannot.  Below ``guard_speed_mps`` the
    yaw rate is converted as if the car drove at the guard speed, so the
    commanded curvature stays bounded as the speed goes to zero.
    """
    return steering_rc_for_curvature(yaw_rate_radps / max(speed_mps, guard_speed_mps),
                                     follower.vehicle.wheelbase_m, follower)


@dataclass(frozen=True)
class ClassicalSettings(FollowerSettings):
    """Tunables shared by the tracker-based followers.

    Attributes
    ----------
    tracker
        Tracker tuning.
    lost_target
        Lost-target policy timing.
    speed_gain_rc_per_mps
        Throttle correction per m/s of speed error for laws that output a speed, RC s/m.
    """

    TUNABLES: ClassVar[dict[str, Tunable]] = {
        "tracker.accel_noise_mps2": Tunable(0.2, 4.0, log=True),
        "tracker.gate_chi2": Tunable(4.0, 25.0, log=True),
        "tracker.lost_after_s": Tunable(0.3, 3.0),
        "lost_target.forecast_s": Tunable(0.3, 2.5),
        "speed_gain_rc_per_mps": Tunable(5.0, 40.0),
    }

    tracker: TrackerParams = field(default_factory=TrackerParams)
    lost_target: LostTargetParams = field(default_factory=LostTargetParams)
    speed_gain_rc_per_mps: float = 20.0

    def __post_init__(self) -> None:
        super().__post_init__()
        require_non_negative(self, "speed_gain_rc_per_mps")


class ClassicalFollower(BaseFollower):
    """Base of the tracker-based followers.

    Parameters
    ----------
    settings
        The follower's :class:`ClassicalSettings` (or a subclass's).
    sensor_model
        The follower's nominal sensor model (its camera becomes ``camera``).
    **kwargs
        Passed to :class:`BaseFollower` (calibration and settings overrides).
    """

    settings_type: ClassVar[type[FollowerSettings]] = ClassicalSettings
    settings: ClassicalSettings
    sensors: ClassVar[frozenset[Sensor]] = frozenset({Sensor.ODOMETRY, Sensor.DETECTOR})
    modes: ClassVar[tuple[str, ...]] = MODES
    #: Modes in which the control law runs: coming back to ``track`` from any other resets the law's state.
    law_modes: ClassVar[tuple[str, ...]] = ("track", "forecast")

    def __init__(self, settings: ClassicalSettings | None = None, *, sensor_model: SensorParams | None = None,
                 **kwargs: Any) -> None:
        super().__init__(settings, **kwargs)
        self.sensor_model = sensor_model or SensorParams(camera=self.camera)
        self.camera = self.sensor_model.camera
        self.tracker = PedestrianTracker(self.settings.tracker, self.sensor_model)
        self.policy = LostTargetPolicy(self.settings.lost_target)

    def _reset(self) -> None:
        self.tracker.reset()
        self.policy.reset()
        self._reset_law()

    def _reset_law(self) -> None:
        """Clear the control law's own state (integrators, filters); override when there is some."""

    def _act(self, obs: Observation) -> Command:
        self.tracker.update(obs)
        mode = self._mode(obs)
        if mode not in MODES:
            self.mode = mode
            return self._other_mode_command(obs, mode)
        if mode in ("track", "forecast"):
            if self.mode not in self.law_modes:
                self._reset_law()
            self.mode = mode
            return saturate(self._follow(obs, self.tracker.view(obs.t_s)))
        self.mode = mode
        return self.policy.command(mode, self.tracker.last_bearing_rad, self.tracker.last_range_m,
                                   self.actuators)

    def _mode(self, obs: Observation) -> str:
        """The mode of this step: the lost-target policy's on the tracker's state."""
        return self.policy.mode(obs.t_s, self.tracker.lost(obs.t_s), self.tracker.initialised)

    def _other_mode_command(self, obs: Observation, mode: str) -> Command:
        """The command of a mode a subclass adds to :data:`~followers.lost_target.MODES`.

        This class adds none, so reaching here is a subclass's mistake: its
        ``_mode`` returned a mode its ``_other_mode_command`` does not handle.
        """
        raise FollowerError(f"{self.id}: mode {mode!r} has no command (its _mode returned a mode that "
                            "_other_mode_command does not handle)")

    def heading(self) -> np.ndarray:
        """Unit vector of the dead-reckoned heading."""
        yaw = self.tracker.odometry.yaw
        return np.array([math.cos(yaw), math.sin(yaw)])

    def rear_axle(self) -> np.ndarray:
        """Dead-reckoned position of the rear axle's centre, m."""
        odo = self.tracker.odometry
        return np.array([odo.x, odo.y]) - self.vehicle.cog_to_rear_m * self.heading()

    @property
    def axle_to_camera_m(self) -> float:
        """Rear axle to camera mount, m."""
        return self.vehicle.cog_to_rear_m + self.camera.forward_offset_m

    def gap_rate(self, target: TargetView, speed_mps: float) -> float:
        """Rate of change of the camera-to-pedestrian range, m/s.

        The pedestrian's line-of-sight velocity minus the car's.
        """
        angle = self.tracker.odometry.yaw + target.bearing_rad
        line_of_sight = np.array([math.cos(angle), math.sin(angle)])
        return float((target.velocity - speed_mps * self.heading()) @ line_of_sight)

    def throttle_for(self, speed_wanted_mps: float, speed_now_mps: float) -> float:
        """Feed-forward throttle of a wanted speed plus a proportional speed correction, RC."""
        return (throttle_for_speed(speed_wanted_mps, self.actuators)
                + self.settings.speed_gain_rc_per_mps * (speed_wanted_mps - speed_now_mps))

    @abc.abstractmethod
    def _follow(self, obs: Observation, target: TargetView) -> Command:
        """The control law on the tracked pedestrian."""


@dataclass(frozen=True)
class UnicycleLawSettings(ClassicalSettings):
    """Tunables of the unicycle-to-car step.

    Attributes
    ----------
    guard_speed_mps
        Low-speed guard of the yaw-rate-to-steering map, m/s.
    max_speed_mps
        Highest speed the law may ask for, m/s.
    min_gap_m
        Gap below which the car brakes, m.
    """

    guard_speed_mps: float = 0.5
    max_speed_mps: float = 2.5
    min_gap_m: float = 0.8

    def __post_init__(self) -> None:
        super().__post_init__()
        require_positive(self, "guard_speed_mps", "max_speed_mps", "min_gap_m")


class UnicycleLawFollower(ClassicalFollower):
    """Base of the laws written for a unicycle: they give a speed and a yaw rate, this makes a car command.

    The speed is clipped to ``[0, max_speed_mps]`` (a car here never
    reverses), the yaw rate becomes steering through the kinematic bicycle
    with a low-speed guard (:func:`steering_rc_for_yaw_rate`), the speed
    becomes throttle through :meth:`ClassicalFollower.throttle_for`, and below
    ``min_gap_m`` the car lets go of the throttle (the ESC brakes).  Tunables:
    :class:`UnicycleLawSettings`.
    """

    settings_type: ClassVar[type[FollowerSettings]] = UnicycleLawSettings
    settings: UnicycleLawSettings

    def _follow(self, obs: Observation, target: TargetView) -> Command:
        v, omega = self._unicycle(obs, target)
        v = min(max(v, 0.0), self.settings.max_speed_mps)
        steering = steering_rc_for_yaw_rate(omega, v, self.settings.guard_speed_mps, self)
        if target.range_m < self.settings.min_gap_m:
            return Command(steering, 0.0)
        return Command(steering, self.throttle_for(v, max(obs.odometry.speed_mps, 0.0)))

    @abc.abstractmethod
    def _unicycle(self, obs: Observation, target: TargetView) -> tuple[float, float]:
        """The law: ``(v, omega)`` for the tracked pedestrian, m/s and rad/s."""
