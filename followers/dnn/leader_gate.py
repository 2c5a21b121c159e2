"""The leader gate: the stated departure of ``dnn-hierarchy-v3`` -- the RN sees the image only around the leader.

The paper's networks follow whatever person-like thing the frame shows, so
among other people (and beside a person-sized pole) they follow whoever is
most salient.  Telling the leader from the others needs an identity the
paper's networks do not have.  The gate gives it to the RN's *input* only:

1. detector v2 (onnxruntime, :mod:`followers.vision.people_detector`) reports
   every person in the frame with an appearance descriptor;
2. :class:`~followers.leader_tracking.LeaderTracker` -- the multi-person
   tracker of the ``*-v2`` followers, with the vision-v2 followers'
   descriptor noise (:data:`followers.registry.VISION_V2_PEOPLE`) -- keeps the leader: the
   person in front of the car at the start, through crossings, occlusions
   and re-identification, on the car's odometry;
3. in each eye's image the gate keeps the columns within ``half_width_m`` of
   the leader's predicted position at its depth (at least
   ``min_half_width_px``) and fills the rest with ``fill_dn``.

The MCN still sees the whole frame (it says whether a person is in view, as
in the paper), the supervisor is the paper's, and no range, bearing or
command of the detector or the tracker reaches either: the networks drive.
While the tracker has no leader, or its leader is *gone* (lost and not
behind anyone), the gate is open and the RN sees the whole frame, as the
paper's does.  :func:`log_bands` runs the same gate over a recorded drive
log, so the RN trains on the inputs it will see.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from followers.leader_tracking import LeaderTracker, PeopleTrackerParams
from followers.registry import VISION_V2_PEOPLE
from followers.tracking import TrackerParams
from vehicle_model.camera import StereoCamera
from vehicle_model.errors import ConfigError
from vehicle_model.geometry import wrap_angle
from vehicle_model.sensors import Observation, Odometry, SensorParams
from vehicle_model.validation import require_in_range, require_positive

_VISION_V2_PEOPLE: dict[str, Any] = dict(VISION_V2_PEOPLE)
#: A band of :func:`log_bands` for a frame whose gate is open.
OPEN = -1
#: Height above the ground at which the leader's column is taken, m (a person's middle).
BAND_POINT_HEIGHT_M = 0.9


@dataclass(frozen=True)
class LeaderGateSettings:
    """What the gate sees with and how wide it keeps the leader.

    Attributes
    ----------
    enabled
        False: the gate stays open (the paper's RN input; the ablation).
    detector
        ``"shipped"`` (detector v2's shipped export) or a detector-v2 export folder.
    detector_threads
        onnxruntime threads of the detector.
    in_view_threshold
        A strip counts as a person from this probability.
    max_relative_range_sigma, max_bearing_sigma_rad
        A detection whose predicted spread is wider is dropped (as the vision followers do).
    half_width_m
        Half the width kept around the leader's predicted position, m.
    min_half_width_px
        Narrowest half-width kept, px.
    fill_dn
        Value of the masked pixels, DN (0-255).
    tracker
        The leader filter (the single-target tracker's tuning).
    people
        Association, track management and re-identification.
    """

    enabled: bool = True
    detector: str = "shipped"
    detector_threads: int = 1
    in_view_threshold: float = 0.5
    max_relative_range_sigma: float = 0.5
    max_bearing_sigma_rad: float = 0.2
    half_width_m: float = 0.5
    min_half_width_px: int = 6
    fill_dn: int = 0
    tracker: TrackerParams = field(default_factory=TrackerParams)
    people: PeopleTrackerParams = field(default_factory=lambda: dataclasses.replace(PeopleTrackerParams(),
                                                                                **_VISION_V2_PEOPLE))

    def __post_init__(self) -> None:
        require_positive(self, "detector_threads", "half_width_m", "max_relative_range_sigma",
                         "max_bearing_sigma_rad")
        require_in_range(self, "in_view_threshold", 0.0, 1.0)
        require_in_range(self, "fill_dn", 0, 255)
        if isinstance(self.min_half_width_px, bool) or not isinstance(self.min_half_width_px, int) \
                or self.min_half_width_px < 1:
            raise ConfigError(f"LeaderGateSettings.min_half_width_px must be an integer >= 1, "
                              f"got {self.min_half_width_px!r}")


def band_columns(camera: StereoCamera, forward_m: float, left_m: float, half_width_m: float,
                 min_half_width_px: int) -> np.ndarray:
    """The columns kept in each eye around a point ``forward_m`` ahead and ``left_m`` to the left of the mount.

    Parameters
    ----------
    camera
        The frames' camera (at their resolution).
    forward_m, left_m
        The leader's position relative to the camera mount, m.
    half_width_m
        Half the width kept, m (at the point's depth).
    min_half_width_px
        Narrowest half-width, px.

    Returns
    -------
    numpy.ndarray
        ``[left_lo, left_hi, right_lo, right_hi]``: half-open column ranges clipped to the image (an
        empty range where the point is outside an eye's image or behind it).
    """
    band = np.zeros(4, dtype=np.int64)
    for k, eye in enumerate(("left", "right")):
        u, _, depth = camera.project(forward_m, left_m, BAND_POINT_HEIGHT_M, eye)
        if not (depth > 1e-6 and math.isfinite(u)):
            continue  # behind the eye: nothing of the leader is in this image
        half = max(float(min_half_width_px), camera.fx_px * half_width_m / depth)
        lo, hi = math.floor(u - half), math.ceil(u + half)
        band[2 * k] = min(max(lo, 0), camera.width_px)
        band[2 * k + 1] = min(max(hi, band[2 * k]), camera.width_px)
    return band


def apply_bands(frames: np.ndarray, bands: np.ndarray, fill_dn: int = 0) -> np.ndarray:
    """Copies of ``frames`` ``(B, 6, H, W)`` with every column outside each frame's band filled.

    ``bands`` is ``(B, 4)``; a row whose first entry is :data:`OPEN` leaves its frame whole.
    """
    frames = np.asarray(frames)
    bands = np.asarray(bands)
    if frames.ndim != 4 or frames.shape[1] != 6 or bands.shape != (len(frames), 4):
        raise ConfigError(f"apply_bands takes (B, 6, H, W) frames and (B, 4) bands, got {frames.shape} and "
                          f"{bands.shape}")
    out = frames.copy()
    columns = np.arange(frames.shape[3])
    for b, (l0, l1, r0, r1) in enumerate(bands):
        if l0 == OPEN:
            continue
        out[b, :3, :, (columns < l0) | (columns >= l1)] = fill_dn
        out[b, 3:, :, (columns < r0) | (columns >= r1)] = fill_dn
    return out


class LeaderGate:
    """Detector v2 and the leader tracker over one episode's frames; each frame's band.

    Parameters
    ----------
    settings
        The gate.
    frame_hw
        The frames' height and width, px.
    sensors
        The nominal sensor model (its camera's geometry; the detections' noise law).
    detector
        An open detector v2 to share (None: open ``settings.detector``).
    """

    def __init__(self, settings: LeaderGateSettings, frame_hw: tuple[int, int], sensors: SensorParams | None = None,
                 detector: Any = None) -> None:
        from followers.vision.people_detector import load_people_detector

        self.settings = settings
        sensors = sensors or SensorParams()
        self.camera = sensors.camera.scaled(frame_hw[1], frame_hw[0])
        self.detector = detector or load_people_detector(settings.detector, settings.detector_threads)
        if tuple(self.detector.config.input_hw) != tuple(frame_hw):
            raise ConfigError(f"the leader gate's detector takes {self.detector.config.input_hw} frames, the "
                              f"networks {tuple(frame_hw)}")
        self.tracker = LeaderTracker(settings.tracker, sensors, settings.people)

    def reset(self) -> None:
        """Start an episode: nobody tracked, the leader not yet picked."""
        self.tracker.reset()

    def bands(self, frames: np.ndarray, observations: Sequence[Observation]) -> np.ndarray:
        """The band of each of several consecutive frames of this episode ``(T, 4)`` (:data:`OPEN` rows: open).

        ``observations`` give each frame's time, odometry and the operator's designated bearing; one
        detector call serves all the frames.
        """
        from followers.vision.people_detector import decode_people, people_detections

        s = self.settings
        out = np.full((len(frames), 4), OPEN, dtype=np.int64)
        if not s.enabled or not len(frames):
            return out
        raw = np.asarray(self.detector.raw(np.ascontiguousarray(frames, dtype=np.uint8)))
        for n, (outputs, obs) in enumerate(zip(raw, observations)):
            found = people_detections(decode_people(outputs, s.in_view_threshold), obs.t_s,
                                      s.max_relative_range_sigma, s.max_bearing_sigma_rad)
            self.tracker.update(Observation(obs.t_s, obs.odometry, found[0] if found else None,
                                            detections=tuple(found),
                                            designated_bearing_rad=obs.designated_bearing_rad))
            t = obs.t_s
            if self.tracker.kf is None or (self.tracker.lost(t) and not self.tracker.hidden(t)):
                continue
            view = self.tracker.view(t)
            out[n] = band_columns(self.camera, view.forward, view.left, s.half_width_m, s.min_half_width_px)
        return out


def log_bands(log: Any, settings: LeaderGateSettings, detector: Any = None, batch: int = 128) -> np.ndarray:
    """The gate's band of every frame of a drive log, as at run time: ``(N, 4)`` int16 (:data:`OPEN` rows: open).

    The odometry is the log's true speed and yaw rate (the yaw's change over each control period); the
    run-time odometry adds its noise to the same quantities.
    """
    series = log.series
    t = np.asarray(series["t_s"], dtype=np.float64)
    yaw = np.asarray(series["vehicle_pose"], dtype=np.float64)[:, 2]
    yaw_rate = np.zeros(len(t))
    if len(t) > 1:
        yaw_rate[1:] = [wrap_angle(b - a) / max(t1 - t0, 1e-9) for a, b, t0, t1 in zip(yaw, yaw[1:], t, t[1:])]
    speed = np.asarray(series["vehicle_speed"], dtype=np.float64)
    gate = LeaderGate(settings, tuple(log.frames.shape[2:]), detector=detector)
    gate.reset()
    out = np.empty((len(t), 4), dtype=np.int64)
    for start in range(0, len(t), batch):
        stop = min(start + batch, len(t))
        observations = [Observation(float(t[n]), Odometry(float(speed[n]), float(yaw_rate[n])))
                        for n in range(start, stop)]
        out[start:stop] = gate.bands(np.asarray(log.frames[start:stop]), observations)
    return out.astype(np.int16)
