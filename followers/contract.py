"""The follower contract: what the harness calls and what a strategy implements.

A strategy subclasses :class:`BaseFollower` and implements ``_act``; the
public ``act`` validates the observation, calls ``_act`` and clips the
command into range (stable-baselines3's ``predict``/``_predict`` split).
Anything that satisfies the :class:`Follower` protocol can be run by the
harness, subclass or not.
"""

from __future__ import annotations

import abc
import math
from typing import ClassVar, Protocol, runtime_checkable

import numpy as np

from vehicle_model.actuators import STEERING_RANGE_RC, THROTTLE_RANGE_RC, Command
from vehicle_model.camera import StereoCamera
from vehicle_model.errors import ConfigError, FollowerError
from vehicle_model.params import ActuatorParams, VehicleParams
from vehicle_model.sensors import Observation, Sensor
from vehicle_model.validation import require_positive

DEFAULT_TARGET_GAP_M = 1.5


@runtime_checkable
class Follower(Protocol):
    """What the closed-loop runner needs of a follower.

    Attributes
    ----------
    id
        Versioned registry id, e.g. ``"pursuit-kf-v1"``.
    sensors
        The sensors the follower reads; the world produces only these.
    modes
        Names of the follower's modes; ``mode`` is always one of them.
    mode
        The mode after the latest ``act`` (recorded in the trajectory).
    target_gap_m
        Distance from the camera to the pedestrian the follower aims for, m.
    """

    id: str
    sensors: frozenset[Sensor]
    modes: tuple[str, ...]
    mode: str
    target_gap_m: float

    def reset(self, seed: int) -> None:
        """Forget the previous episode; seed any randomness the follower uses."""

    def act(self, obs: Observation) -> Command:
        """The command for this control period."""


class BaseFollower(abc.ABC):
    """Base class of the project's followers.

    Parameters
    ----------
    target_gap_m
        Camera-to-pedestrian distance to keep, m.
    control_rate_hz
        Rate at which ``act`` is called, Hz.
    vehicle, actuators, camera
        The follower's nominal model of the car and its camera (a real car's
        calibration); defaults match the simulator's defaults.
    """

    id: str = "unregistered"
    sensors: ClassVar[frozenset[Sensor]] = frozenset({Sensor.ODOMETRY, Sensor.DETECTOR})
    modes: ClassVar[tuple[str, ...]] = ("track",)

    def __init__(self, *, target_gap_m: float = DEFAULT_TARGET_GAP_M, control_rate_hz: float = 15.0,
                 vehicle: VehicleParams | None = None, actuators: ActuatorParams | None = None,
                 camera: StereoCamera | None = None) -> None:
        self.target_gap_m = target_gap_m
        self.control_rate_hz = control_rate_hz
        require_positive(self, "target_gap_m", "control_rate_hz")
        self.vehicle = vehicle or VehicleParams()
        self.actuators = actuators or ActuatorParams()
        self.camera = camera or StereoCamera()
        self.mode = self.modes[0]
        self.rng = np.random.default_rng(0)

    @property
    def control_period_s(self) -> float:
        """Time between two calls of ``act``, s."""
        return 1.0 / self.control_rate_hz

    def reset(self, seed: int) -> None:
        """Start an episode: reseed, return to the first mode, call ``_reset``."""
        self.rng = np.random.default_rng(seed)
        self.mode = self.modes[0]
        self._reset()

    def _reset(self) -> None:
        """Clear per-episode state (override when the follower has some)."""

    def act(self, obs: Observation) -> Command:
        """Validate the observation, ask ``_act``, check and clip its command.

        Raises
        ------
        ConfigError
            If ``obs`` is not an :class:`Observation` or lacks a declared sensor.
        FollowerError
            If ``_act`` returns something that is not a finite command.
        """
        if not isinstance(obs, Observation):
            raise ConfigError(f"{self.id}: act() needs an Observation, got {type(obs).__name__}")
        if Sensor.PRIVILEGED_TRUTH in self.sensors and obs.truth is None:
            raise ConfigError(f"{self.id}: declares the privileged truth but the observation has none")
        if Sensor.STEREO_CAMERA in self.sensors and obs.stereo_frame is None:
            raise ConfigError(f"{self.id}: declares the stereo camera but the observation has no frame")
        command = self._act(obs)
        if not isinstance(command, Command):
            raise FollowerError(f"{self.id}: _act returned {type(command).__name__}, not a Command")
        if not (math.isfinite(command.steering) and math.isfinite(command.throttle)):
            raise FollowerError(f"{self.id}: _act returned a non-finite command {command!r}")
        if self.mode not in self.modes:
            raise FollowerError(f"{self.id}: mode {self.mode!r} is not one of {self.modes}")
        return Command(
            min(max(float(command.steering), STEERING_RANGE_RC[0]), STEERING_RANGE_RC[1]),
            min(max(float(command.throttle), THROTTLE_RANGE_RC[0]), THROTTLE_RANGE_RC[1]),
            bool(command.emergency_stop),
        )

    @abc.abstractmethod
    def _act(self, obs: Observation) -> Command:
        """The strategy itself: a command for this observation (clipped by ``act``)."""
