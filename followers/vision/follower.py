"""Classical controllers that see through the camera: the ``*-vision-v1`` and ``*-vision-v2`` followers.

Each is its classical twin (same tracker, lost-target policy and control
law, same tunables) whose detections come from the learned stereo detector
on the camera frame instead of the simulated detector: it declares the
stereo camera (and odometry), runs :class:`~followers.vision.detector.CameraDetector`
on every frame, and hands the tracker a detection carrying the detector's
predicted standard deviations, which the tracker uses as its measurement
noise.

The detector runs inside the follower rather than as a world sensor
(a ``Sensor`` member): on the car there is no detector but the one the
follower brings, so the follower reads the same frames there as here; the
world (``vehicle_model``) stays free of learned models and of their weights;
and each follower can carry its own detector (``detector=`` a folder) while
the simulated detector stays the reference it is compared with.

The ``*-vision-v2`` followers (``pursuit-kf-vision-v2``, ``mpc-vision-v2``,
``l-psi-vision-v2``) are the multi-person versions (``pursuit-kf-v2``,
``mpc-v3``, ``l-psi-v2``) on detector v2, which reports every person with
an appearance descriptor computed from the pixels
(:mod:`followers.vision.people_detector`); their ``detector`` setting names
a detector-v2 export folder (``shipped``: ``detector-compact-v2``).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar, Sequence

import numpy as np

from followers.contract import FollowerSettings, batch_frames
from followers.l_psi import LPsiFollower, LPsiSettings
from followers.leader_followers import (
    LPsiV2Follower,
    LPsiV2Settings,
    MpcV3Follower,
    MpcV3Settings,
    PursuitV2Follower,
    PursuitV2Settings,
)
from followers.mpc import MpcFollower, MpcFollowerSettings
from followers.pursuit import PursuitFollower, PursuitSettings
from followers.tunables import Tunable
from followers.vision.detector import decode_outputs, detection_of
from vehicle_model.actuators import Command
from vehicle_model.errors import ConfigError
from vehicle_model.sensors import Detection, Observation, Sensor
from vehicle_model.validation import require_positive

if TYPE_CHECKING:  # the renderer pulls in numba; importing a follower module does not need it
    from vehicle_model.render import RenderSettings


@dataclass(frozen=True)
class CameraPerception:
    """Tunables of the camera perception (mixed into each vision follower's settings).

    Attributes
    ----------
    detector
        ``"shipped"`` or a detector export folder (``ftl export --detector``).
    in_view_threshold
        Probability above which a frame gives a detection.
    detector_threads
        onnxruntime intra-op threads.
    max_relative_range_sigma, max_bearing_sigma_rad
        A detection whose predicted spread is wider than this (range sigma
        over range; bearing sigma, rad) is dropped: the detector says it does
        not know where the pedestrian is (a view filled by clutter it was
        not trained on gives sigmas of 100%+ and 0.5 rad; a real detection
        a few percent and hundredths of a radian).
    """

    TUNABLES: ClassVar[dict[str, Tunable]] = {
        "in_view_threshold": Tunable(0.2, 0.9),
        "max_relative_range_sigma": Tunable(0.1, 1.0, log=True),
        "max_bearing_sigma_rad": Tunable(0.05, 0.5, log=True),
    }

    detector: str = "shipped"
    in_view_threshold: float = 0.5
    detector_threads: int = 1
    max_relative_range_sigma: float = 0.5
    max_bearing_sigma_rad: float = 0.2

    def check_perception(self) -> None:
        """Validate the perception's fields (each vision settings class calls it from ``__post_init__``).

        Raises
        ------
        ConfigError
            Naming the class, the field and the value.
        """
        name = type(self).__name__
        if not 0.0 < self.in_view_threshold < 1.0:
            raise ConfigError(f"{name}.in_view_threshold must be in (0, 1), got {self.in_view_threshold!r}")
        if isinstance(self.detector_threads, bool) or not isinstance(self.detector_threads, int) \
                or self.detector_threads < 1:
            raise ConfigError(f"{name}.detector_threads must be an integer >= 1, got {self.detector_threads!r}")
        require_positive(self, "max_relative_range_sigma", "max_bearing_sigma_rad")


class CameraPerceptionMixin:
    """Replaces the simulated detector by the learned one on the frame; put before a classical follower.

    v1's: the single-person detector (:class:`~followers.vision.detector.CameraDetector`)
    gives the observation's ``detection``.  A subclass changes what is
    loaded (:meth:`_load_detector`) and what one frame's raw outputs become
    (:meth:`_perceive`).
    """

    sensors: ClassVar[frozenset[Sensor]] = frozenset({Sensor.ODOMETRY, Sensor.STEREO_CAMERA})
    settings: Any

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        from vehicle_model.render import RenderSettings

        self.detector = self._load_detector(self.settings)
        #: The detection the latest ``act`` used (the runner records it as the episode's detection).
        self.detection: Detection | None = None
        self._detected: np.ndarray | None = None  # the raw outputs act_batch handed over for the next _act
        h, w = self.detector.input_hw
        self.render_settings: RenderSettings | None = RenderSettings(height_px=h, width_px=w)

    @staticmethod
    def _load_detector(settings: Any) -> Any:
        from followers.vision.detector import load_detector

        return load_detector(settings.detector, settings.detector_threads)

    def _perceive(self, raw: np.ndarray, obs: Observation) -> Observation:
        """The observation the law sees, from one frame's raw detector outputs."""
        s = self.settings
        self.detection = detection_of(decode_outputs(raw[None])[0], obs.t_s, s.in_view_threshold,
                                      s.max_relative_range_sigma, s.max_bearing_sigma_rad)
        return dataclasses.replace(obs, detection=self.detection)

    def _reset(self) -> None:
        super()._reset()  # type: ignore[misc]
        self.detection = None
        self._detected = None

    @staticmethod
    def act_batch(followers: Sequence[Any], observations: Sequence[Observation]) -> list[Command]:
        """``act`` of several followers on their observations, with one detector call for all their frames.

        The followers must share one configuration (the first one's detector
        runs the batch); each keeps its own tracker and law.  The detector
        sees each frame alone (no layer mixes the batch), so the commands
        are those of ``[f.act(o) for f, o in zip(followers, observations)]``.
        """
        if not followers and not observations:
            return []
        outputs = followers[0].detector.raw(batch_frames(followers, observations))
        commands = []
        for follower, obs, output in zip(followers, observations, outputs):
            follower._detected = output
            try:
                commands.append(follower.act(obs))
            finally:  # a verdict act() never reached must not be read by the next tick
                follower._detected = None
        return commands

    def _act(self, obs: Observation) -> Command:
        assert obs.stereo_frame is not None  # act() checked the declared camera
        raw, self._detected = self._detected, None
        if raw is None:
            raw = self.detector.raw(obs.stereo_frame[None])[0]
        return super()._act(self._perceive(raw, obs))  # type: ignore[misc]


class PeopleCameraPerceptionMixin(CameraPerceptionMixin):
    """Detector v2 on the frame gives every person (``detections``, nearest first, and ``detection``, the nearest).

    Put before a multi-person follower (``pursuit-kf-v2``, ``mpc-v3``,
    ``l-psi-v2``): its tracker reads the people with the network's standard
    deviations and appearance descriptors, exactly as it reads the
    simulated detector's.
    """

    @staticmethod
    def _load_detector(settings: Any) -> Any:
        from followers.vision.people_detector import load_people_detector

        return load_people_detector(settings.detector, settings.detector_threads)

    def _perceive(self, raw: np.ndarray, obs: Observation) -> Observation:
        from followers.vision.people_detector import decode_people, people_detections

        s = self.settings
        found = people_detections(decode_people(raw, s.in_view_threshold), obs.t_s, s.max_relative_range_sigma,
                                  s.max_bearing_sigma_rad)
        self.detection = found[0] if found else None
        return dataclasses.replace(obs, detections=tuple(found), detection=self.detection)


@dataclass(frozen=True)
class PursuitVisionSettings(PursuitSettings, CameraPerception):
    """``pursuit-kf-v1``'s tunables and the camera perception's."""

    def __post_init__(self) -> None:
        super().__post_init__()
        self.check_perception()


@dataclass(frozen=True)
class MpcVisionSettings(MpcFollowerSettings, CameraPerception):
    """``mpc-v1``'s tunables and the camera perception's."""

    def __post_init__(self) -> None:
        super().__post_init__()
        self.check_perception()


@dataclass(frozen=True)
class LPsiVisionSettings(LPsiSettings, CameraPerception):
    """``l-psi-v1``'s tunables and the camera perception's."""

    def __post_init__(self) -> None:
        super().__post_init__()
        self.check_perception()


class PursuitVisionFollower(CameraPerceptionMixin, PursuitFollower):
    """``pursuit-kf-v1`` on the camera detector."""

    settings_type: ClassVar[type[FollowerSettings]] = PursuitVisionSettings


class MpcVisionFollower(CameraPerceptionMixin, MpcFollower):
    """``mpc-v1`` on the camera detector."""

    settings_type: ClassVar[type[FollowerSettings]] = MpcVisionSettings


class LPsiVisionFollower(CameraPerceptionMixin, LPsiFollower):
    """``l-psi-v1`` on the camera detector."""

    settings_type: ClassVar[type[FollowerSettings]] = LPsiVisionSettings


@dataclass(frozen=True)
class PursuitVisionV2Settings(PursuitV2Settings, CameraPerception):
    """``pursuit-kf-v2``'s tunables and the camera perception's (its ``detector``: a detector-v2 folder)."""

    def __post_init__(self) -> None:
        super().__post_init__()
        self.check_perception()


@dataclass(frozen=True)
class MpcVisionV2Settings(MpcV3Settings, CameraPerception):
    """``mpc-v3``'s tunables and the camera perception's."""

    def __post_init__(self) -> None:
        super().__post_init__()
        self.check_perception()


@dataclass(frozen=True)
class LPsiVisionV2Settings(LPsiV2Settings, CameraPerception):
    """``l-psi-v2``'s tunables and the camera perception's."""

    def __post_init__(self) -> None:
        super().__post_init__()
        self.check_perception()


class PursuitVisionV2Follower(PeopleCameraPerceptionMixin, PursuitV2Follower):
    """``pursuit-kf-v2`` on detector v2."""

    settings_type: ClassVar[type[FollowerSettings]] = PursuitVisionV2Settings


class MpcVisionV2Follower(PeopleCameraPerceptionMixin, MpcV3Follower):
    """``mpc-v3`` on detector v2."""

    settings_type: ClassVar[type[FollowerSettings]] = MpcVisionV2Settings


class LPsiVisionV2Follower(PeopleCameraPerceptionMixin, LPsiV2Follower):
    """``l-psi-v2`` on detector v2."""

    settings_type: ClassVar[type[FollowerSettings]] = LPsiVisionV2Settings
