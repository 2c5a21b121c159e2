"""What the vehicle can sense: odometry, a stereo person detector, the camera.

A follower only ever sees an :class:`Observation`.  The detector gives range
and bearing to each person it sees, with stereo-like range noise (the depth
error of a stereo pair grows with the square of the depth:
sigma_z = z^2 sigma_d / (f b)), bearing noise, random dropouts, extinction
in haze and a latency, and a noisy appearance descriptor per detection.  It
never says which person is the leader: ``Observation.detections`` lists
everyone detected, nearest first, and ``Observation.detection`` is the
nearest (in a scene with the leader alone, the leader, as always).

A person counts as seen when their detection point is inside the camera's
fields of view and depth range, or, with :attr:`SensorParams.occlusion` on,
when enough of their body is unoccluded and in view
(:mod:`vehicle_model.visibility`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

import numpy as np

from vehicle_model.camera import StereoCamera
from vehicle_model.errors import ConfigError
from vehicle_model.pedestrian import Appearance, PedestrianState
from vehicle_model.validation import require_in_range, require_non_negative


class Sensor(str, Enum):
    """Sensors a follower can declare; the world produces only what is declared."""

    ODOMETRY = "odometry"
    DETECTOR = "detector"
    STEREO_CAMERA = "stereo_camera"
    PRIVILEGED_TRUTH = "privileged_truth"


@dataclass(frozen=True)
class SensorParams:
    """Noise, dropout and latency of the sensors, and the camera they use.

    Attributes
    ----------
    camera
        Stereo camera geometry (field of view, depth range, baseline).
    speed_noise_mps
        Standard deviation of the odometry speed, m/s.
    yaw_rate_noise_radps
        Standard deviation of the odometry yaw rate, rad/s.
    disparity_noise_px
        Standard deviation of the stereo disparity, px; gives the range noise
        ``z^2 * disparity_noise_px / (fx * baseline)``.
    range_noise_floor_m
        Range noise independent of range (segmentation of the body), m.
    bearing_noise_rad
        Standard deviation of the bearing, rad.
    dropout_prob
        Probability that a visible pedestrian is not detected in a frame.
    latency_s
        Age of a detection when it reaches the follower, s (rounded to whole
        control periods).
    haze_extinction_per_m
        Extinction coefficient of haze or smoke, 1/m: a pedestrian at range r
        is detected with probability ``(1 - dropout_prob) exp(-k r)``.
    noise_scale
        Factor on every noise standard deviation (a sweep condition).
    occlusion
        Ray-cast visibility: people hide each other and clutter hides people
        (off: a person is seen when the detection point is in view, as in
        every v1 scenario).
    descriptor_noise
        Standard deviation of each component of a detection's appearance
        descriptor (components are colours in 0-1 and half the height in m).
    designate_leader
        The operator points the follower at its leader when the episode
        starts, as a tap on the camera's image would: every observation
        carries the bearing from the camera at which the leader stood then
        (:attr:`Observation.designated_bearing_rad`).  Off, a follower takes
        the person in front of the car at the start for the leader.
    """

    camera: StereoCamera = field(default_factory=StereoCamera)
    speed_noise_mps: float = 0.02
    yaw_rate_noise_radps: float = 0.01
    disparity_noise_px: float = 0.3
    range_noise_floor_m: float = 0.02
    bearing_noise_rad: float = 0.01
    dropout_prob: float = 0.05
    latency_s: float = 0.0667
    haze_extinction_per_m: float = 0.0
    noise_scale: float = 1.0
    occlusion: bool = False
    descriptor_noise: float = 0.03
    designate_leader: bool = False

    def __post_init__(self) -> None:
        require_non_negative(self, "speed_noise_mps", "yaw_rate_noise_radps", "disparity_noise_px",
                             "range_noise_floor_m", "bearing_noise_rad", "latency_s",
                             "haze_extinction_per_m", "noise_scale", "descriptor_noise")
        for name in ("occlusion", "designate_leader"):
            if not isinstance(getattr(self, name), bool):
                raise ConfigError(f"SensorParams.{name} must be true or false, got {getattr(self, name)!r}")
        require_in_range(self, "dropout_prob", 0.0, 1.0)

    def range_sigma_m(self, range_m: Any) -> Any:
        """Standard deviation of the detector's range at a given range, m."""
        cam = self.camera
        return self.noise_scale * (self.range_noise_floor_m
                                   + range_m * range_m * self.disparity_noise_px / (cam.fx_px * cam.baseline_m))

    def detection_probability(self, range_m: Any, ops_exp: Any = np.exp) -> Any:
        """Probability that a pedestrian in view at ``range_m`` is detected."""
        return (1.0 - self.dropout_prob) * ops_exp(-self.haze_extinction_per_m * range_m)

    def latency_steps(self, control_period_s: float) -> int:
        """Latency in whole control periods."""
        return int(round(self.latency_s / control_period_s))


@dataclass(frozen=True)
class Odometry:
    """Wheel/IMU odometry: forward speed (m/s) and yaw rate (rad/s), noisy."""

    speed_mps: float
    yaw_rate_radps: float


@dataclass(frozen=True)
class Detection:
    """One detection of a person by the stereo detector.

    Attributes
    ----------
    range_m
        Horizontal distance from the camera mount, m.
    bearing_rad
        Angle from the optical axis, rad, positive to the left.
    stamp_s
        Time the frame was taken, s (earlier than the observation's time by
        the detector latency).
    range_sigma_m, bearing_sigma_rad
        The detector's own standard deviation of this reading, m and rad
        (a learned detector predicts them; None: the tracker uses its
        sensor model's noise law).
    descriptor
        Noisy appearance descriptor of the person
        (:attr:`~vehicle_model.pedestrian.Appearance.descriptor` plus
        noise), or None where the detector gives none.
    """

    range_m: float
    bearing_rad: float
    stamp_s: float
    range_sigma_m: float | None = None
    bearing_sigma_rad: float | None = None
    descriptor: tuple[float, ...] | None = None


@dataclass(frozen=True)
class VehicleTruth:
    """True vehicle state: pose (m, rad), speed (m/s), yaw rate (rad/s), wheel angle (rad)."""

    x: float
    y: float
    yaw: float
    speed: float
    yaw_rate: float
    steer_rad: float


@dataclass(frozen=True)
class Truth:
    """The simulator's true state; only followers declaring PRIVILEGED_TRUTH get it."""

    vehicle: VehicleTruth
    pedestrian: PedestrianState
    #: The other people in the scene (the leader is ``pedestrian``).
    others: tuple[PedestrianState, ...] = ()


@dataclass(frozen=True)
class Observation:
    """What a follower receives each control period.

    Attributes
    ----------
    t_s
        Time, s.
    odometry
        Noisy speed and yaw rate.
    detection
        The nearest of ``detections``, or ``None`` when nobody was detected.
    stereo_frame
        ``(6, H, W)`` uint8 left+right RGB, only for followers that declare the
        stereo camera.
    truth
        True state, only for privileged followers (the expert driver).
    detections
        Every person detected in the latest frame, nearest first (no
        identities).  Left empty, it is ``(detection,)`` when there is one.
    designated_bearing_rad
        Where the operator pointed the follower at its leader when the
        episode started: the bearing from the camera then, rad (positive to
        the left); ``None`` when nobody did (the leader is the person in front).
    """

    t_s: float
    odometry: Odometry
    detection: Detection | None = None
    stereo_frame: np.ndarray | None = None
    truth: Truth | None = None
    detections: tuple[Detection, ...] = ()
    designated_bearing_rad: float | None = None

    def __post_init__(self) -> None:
        if not self.detections and self.detection is not None:
            object.__setattr__(self, "detections", (self.detection,))


def in_detector_view(camera: StereoCamera, x: float, y: float, yaw: float, person: PedestrianState,
                     point_height_m: float) -> bool:
    """Whether ``person`` is present with the detection point inside the views and depth range (no occlusion).

    ``x, y, yaw`` is the vehicle's pose (m, rad); ``point_height_m`` the height the detector must see, m.
    """
    fwd, left = camera.relative(x, y, yaw, person.x, person.y)
    return bool(person.present and camera.in_view(fwd, left, point_height_m))


def measure_detection(params: SensorParams, vehicle: VehicleTruth, pedestrian: PedestrianState,
                      point_height_m: float, t_s: float, rng: np.random.Generator, *,
                      seen: bool | None = None, descriptor: tuple[float, ...] | None = None) -> Detection | None:
    """One detector reading of one person (three draws from ``rng``, always).

    The same number of draws whatever the outcome keeps the random stream, and
    so every later draw, independent of whether the person was visible.
    ``seen`` (the ray-cast visibility) replaces the test of the detection
    point against the view when given; ``descriptor`` goes into the detection.
    """
    u, n_range, n_bearing = rng.random(), rng.standard_normal(), rng.standard_normal()
    if not pedestrian.present:
        return None
    cam = params.camera
    fwd, left = cam.relative(vehicle.x, vehicle.y, vehicle.yaw, pedestrian.x, pedestrian.y)
    if not (cam.in_view(fwd, left, point_height_m) if seen is None else seen):
        return None
    rng_m, bearing = cam.range_bearing(fwd, left)
    if u >= params.detection_probability(rng_m, math.exp):
        return None
    return Detection(rng_m + params.range_sigma_m(rng_m) * n_range,
                     bearing + params.noise_scale * params.bearing_noise_rad * n_bearing, t_s,
                     descriptor=descriptor)


def measure_descriptor(params: SensorParams, look: Appearance, rng: np.random.Generator) -> tuple[float, ...]:
    """A noisy appearance descriptor of ``look`` (one draw per component from ``rng``, always)."""
    true = look.descriptor
    noise = rng.standard_normal(len(true)) * (params.noise_scale * params.descriptor_noise)
    return tuple(float(v) for v in np.asarray(true) + noise)


def measure_odometry(params: SensorParams, speed: float, yaw_rate: float,
                     rng: np.random.Generator) -> Odometry:
    """One odometry reading (two draws from ``rng``)."""
    s = params.noise_scale
    return Odometry(speed + s * params.speed_noise_mps * rng.standard_normal(),
                    yaw_rate + s * params.yaw_rate_noise_radps * rng.standard_normal())
