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
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar, Mapping, Protocol, Sequence, TypeVar, runtime_checkable

import numpy as np

from vehicle_model.actuators import Command, saturate
from vehicle_model.camera import StereoCamera
from vehicle_model.errors import ConfigError, FollowerError, ObservationError
from vehicle_model.params import ActuatorParams, VehicleParams
from vehicle_model.sensors import Observation, Sensor
from vehicle_model.validation import replace_strict, require_positive

if TYPE_CHECKING:  # the renderer pulls in numba; a follower that reads no camera never needs it
    from vehicle_model.render import RenderSettings

DEFAULT_TARGET_GAP_M = 1.5
DEFAULT_CONTROL_RATE_HZ = 15.0


@dataclass(frozen=True)
class FollowerSettings:
    """The tunables every follower has; each strategy extends it with its own (frozen, validated).

    Attributes
    ----------
    target_gap_m
        Camera-to-pedestrian distance to keep, m.
    control_rate_hz
        Rate at which ``act`` is called, Hz.
    """

    target_gap_m: float = DEFAULT_TARGET_GAP_M
    control_rate_hz: float = DEFAULT_CONTROL_RATE_HZ

    def __post_init__(self) -> None:
        require_positive(self, "target_gap_m", "control_rate_hz")


@runtime_checkable
class Follower(Protocol):
    """What the closed-loop runner, the recorder and the checker need of a follower.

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
    control_rate_hz
        Rate at which the follower expects ``act`` to be called, Hz.
    render_settings
        Size of the stereo frames the follower wants (None: it reads no
        camera, or takes the world's default size).
    deterministic
        False for a follower that is random by design (same seed, other
        commands); the determinism check is then skipped.
    """

    mode: str

    @property
    def id(self) -> str:
        """Versioned registry id."""

    @property
    def sensors(self) -> frozenset[Sensor]:
        """The sensors read."""

    @property
    def modes(self) -> tuple[str, ...]:
        """Every mode the follower can be in."""

    @property
    def target_gap_m(self) -> float:
        """Camera-to-pedestrian distance aimed for, m."""

    @property
    def control_rate_hz(self) -> float:
        """Rate of ``act``, Hz."""

    @property
    def render_settings(self) -> RenderSettings | None:
        """Frame size wanted, or None."""

    @property
    def deterministic(self) -> bool:
        """False for a follower random by design."""

    def reset(self, seed: int) -> None:
        """Forget the previous episode; seed any randomness the follower uses."""

    def act(self, obs: Observation) -> Command:
        """The command for this control period."""


@runtime_checkable
class BatchedFollower(Protocol):
    """A follower class that steps several of its instances with one call (the extension point of batched runs).

    The batched runner (:mod:`eval.episode.batch`), the sweep and DAgger use
    ``act_batch`` when a follower's class has it; :func:`followers.check.check_batch`
    checks that it gives what ``act`` gives.  The followers handed over share
    one configuration; each keeps its own state.
    """

    @staticmethod
    def act_batch(followers: Sequence[Any], observations: Sequence[Observation]) -> list[Command]:
        """``[f.act(o) for f, o in zip(followers, observations)]``, up to floating-point rounding."""
        ...


def batch_frames(followers: Sequence[Any], observations: Sequence[Observation]) -> np.ndarray:
    """The stereo frames of a batch, ``(B, 6, H, W)``, after checking it is one configuration's.

    Raises
    ------
    ConfigError
        For unequal counts, or followers of different ids or settings.
    ObservationError
        For an observation without its frame.
    """
    if len(followers) != len(observations):
        raise ConfigError(f"{len(followers)} followers but {len(observations)} observations")
    first = followers[0]
    for other in followers[1:]:
        if other.id != first.id or other.settings != first.settings:
            raise ConfigError(f"act_batch needs followers of one configuration, got {first.id} and {other.id}")
    frames = []
    for obs in observations:
        if obs.stereo_frame is None:
            raise ObservationError(f"{first.id} needs the stereo camera but an observation has no frame")
        frames.append(obs.stereo_frame)
    return np.stack(frames)


def is_batched(follower: object) -> bool:
    """Whether ``follower`` (an instance or a class) implements :class:`BatchedFollower`."""
    cls = follower if isinstance(follower, type) else type(follower)
    return issubclass(cls, BatchedFollower)


SettingsT = TypeVar("SettingsT", bound=FollowerSettings)


def resolve_settings(settings_type: type[SettingsT], settings: SettingsT | None,
                     overrides: Mapping[str, Any], where: str) -> SettingsT:
    """A follower's settings: ``settings`` (or the defaults) with ``overrides`` applied and validated.

    Parameters
    ----------
    settings_type
        The follower's settings dataclass.
    settings
        A complete settings object, or None for the defaults.
    overrides
        Field names and values replacing those of ``settings``; a mapping for
        a nested dataclass field replaces fields of it.
    where
        Named in error messages (the follower's id or class).

    Raises
    ------
    ConfigError
        For an unknown field, a bad value, or settings of another type.
    """
    base = settings_type() if settings is None else settings
    if not isinstance(base, settings_type):
        raise ConfigError(f"{where}: settings must be a {settings_type.__name__}, got {type(base).__name__}")
    return replace_strict(base, overrides, where) if overrides else base


class BaseFollower(abc.ABC):
    """Base class of the project's followers.

    Parameters
    ----------
    settings
        The follower's tunables, an instance of its :attr:`settings_type`
        (default: that type's defaults).
    vehicle, actuators, camera
        The follower's nominal model of the car and its camera (a real car's
        calibration); defaults match the simulator's defaults.
    spec
        The registry entry the follower was made from (``followers.make``
        passes it); its id becomes :attr:`id`.
    **overrides
        Fields of ``settings`` to replace, e.g. ``target_gap_m=2.0``.
    """

    settings_type: ClassVar[type[FollowerSettings]] = FollowerSettings
    sensors: ClassVar[frozenset[Sensor]] = frozenset({Sensor.ODOMETRY, Sensor.DETECTOR})
    modes: ClassVar[tuple[str, ...]] = ("track",)
    deterministic: ClassVar[bool] = True
    render_settings: RenderSettings | None = None

    def __init__(self, settings: FollowerSettings | None = None, *, vehicle: VehicleParams | None = None,
                 actuators: ActuatorParams | None = None, camera: StereoCamera | None = None,
                 spec: Any = None, **overrides: Any) -> None:
        self.spec = spec
        self.settings = resolve_settings(self.settings_type, settings, overrides, self.id)
        self.vehicle = vehicle or VehicleParams()
        self.actuators = actuators or ActuatorParams()
        self.camera = camera or StereoCamera()
        self.mode = self.modes[0]
        self.rng = np.random.default_rng(0)
        self.raw_command: Command | None = None  # _act's latest output, before act's clip

    @property
    def id(self) -> str:
        """The registry id (from the spec it was made from), else the class name."""
        return self.spec.id if self.spec is not None else type(self).__name__

    @property
    def target_gap_m(self) -> float:
        """Camera-to-pedestrian distance to keep, m."""
        return self.settings.target_gap_m

    @property
    def control_rate_hz(self) -> float:
        """Rate at which ``act`` is called, Hz."""
        return self.settings.control_rate_hz

    @property
    def control_period_s(self) -> float:
        """Time between two calls of ``act``, s."""
        return 1.0 / self.control_rate_hz

    def reset(self, seed: int) -> None:
        """Start an episode: reseed, return to the first mode, call ``_reset``."""
        self.rng = np.random.default_rng(seed)
        self.mode = self.modes[0]
        self._reset()

    def _reset(self) -> None:  # noqa: B027 - an optional hook, not an abstract one
        """Clear per-episode state (override when the follower has some)."""

    def act(self, obs: Observation) -> Command:
        """Validate the observation, ask ``_act``, check and clip its command.

        Raises
        ------
        ObservationError
            If ``obs`` is not an :class:`Observation` or lacks a declared sensor.
        FollowerError
            If ``_act`` returns something that is not a finite command.
        """
        if not isinstance(obs, Observation):
            raise ObservationError(f"{self.id}: act() needs an Observation, got {type(obs).__name__}")
        if Sensor.PRIVILEGED_TRUTH in self.sensors and obs.truth is None:
            raise ObservationError(f"{self.id}: declares the privileged truth but the observation has none")
        if Sensor.STEREO_CAMERA in self.sensors and obs.stereo_frame is None:
            raise ObservationError(f"{self.id}: declares the stereo camera but the observation has no frame")
        command = self.raw_command = self._act(obs)
        if not isinstance(command, Command):
            raise FollowerError(f"{self.id}: _act returned {type(command).__name__}, not a Command")
        if not (math.isfinite(command.steering) and math.isfinite(command.throttle)):
            raise FollowerError(f"{self.id}: _act returned a non-finite command {command!r}")
        if self.mode not in self.modes:
            raise FollowerError(f"{self.id}: mode {self.mode!r} is not one of {self.modes}")
        return saturate(command)

    @abc.abstractmethod
    def _act(self, obs: Observation) -> Command:
        """The strategy itself: a command for this observation, within the RC ranges.

        ``act`` clips it once more as a last guard, but :func:`~followers.check.check_follower`
        checks ``_act``'s own output: a law that saturates says so (``saturate``).
        """
