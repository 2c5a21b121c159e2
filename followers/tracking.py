"""Pedestrian tracking shared by the classical followers.

:class:`DeadReckoning` integrates the follower's own odometry into a pose in
an odometry frame that starts at the origin; :class:`PedestrianTracker`
tracks the pedestrian in that frame with a filterpy :class:`KalmanFilter`
(constant velocity, white-acceleration process noise).  Range-bearing
detections are converted to Cartesian points with the pose at the frame's
time stamp (so detector latency is compensated) and a covariance from the
stereo range noise model; outliers are gated by their Mahalanobis distance;
missed detections only predict; the track is declared lost after a time
without detections or when its position uncertainty grows too large, and it
is re-initialised on the next detection.
"""

from __future__ import annotations

import collections
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from filterpy.kalman import KalmanFilter

from vehicle_model.camera import StereoCamera
from vehicle_model.sensors import Detection, Observation, SensorParams
from vehicle_model.validation import require_positive

_H = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]])


def _largest_std(cov: np.ndarray) -> float:
    """Largest standard deviation of the position block ``cov[:2, :2]``, m (its largest eigenvalue's root).

    The closed form of a symmetric 2 x 2 matrix's larger eigenvalue (a
    twentieth of LAPACK's time on so small a matrix).
    """
    a, b, c = float(cov[0, 0]), float(cov[0, 1]), float(cov[1, 1])
    return math.sqrt(max(0.5 * (a + c) + math.hypot(0.5 * (a - c), b), 0.0))


def new_filter(z: np.ndarray, cov: np.ndarray, velocity_std_mps: float) -> KalmanFilter:
    """A constant-velocity filter started at the point ``z`` (covariance ``cov``), at rest, velocity uncertain."""
    kf = KalmanFilter(dim_x=4, dim_z=2)
    kf.x = np.array([z[0], z[1], 0.0, 0.0])
    kf.P = np.zeros((4, 4))
    kf.P[:2, :2] = cov
    kf.P[2, 2] = kf.P[3, 3] = velocity_std_mps ** 2
    kf.H = _H
    return kf


@dataclass(frozen=True)
class TrackerParams:
    """Tuning of the pedestrian tracker.

    Attributes
    ----------
    accel_noise_mps2
        Standard deviation of the pedestrian's white acceleration, m/s^2
        (spectral density of the constant-velocity model's process noise).
    init_velocity_std_mps
        Velocity uncertainty of a new track, m/s.
    min_range_sigma_m, min_bearing_sigma_rad
        Floors on the measurement noise (the body is not a point), m and rad.
    gate_chi2
        Mahalanobis gate on the squared innovation (9.21: 99% for 2 dof).
    reinit_after_rejections
        Consecutive gated detections after which the track restarts at the
        new detection (the pedestrian really did jump aside).
    lost_after_s
        Time without an accepted detection after which the track is lost, s.
    max_position_std_m
        Track lost when the position's largest standard deviation exceeds this, m.
    history_s
        Length of the kept path of estimates, s.
    """

    accel_noise_mps2: float = 1.0
    init_velocity_std_mps: float = 1.5
    min_range_sigma_m: float = 0.05
    min_bearing_sigma_rad: float = 0.01
    gate_chi2: float = 9.21
    reinit_after_rejections: int = 4
    lost_after_s: float = 1.0
    max_position_std_m: float = 1.5
    history_s: float = 6.0

    def __post_init__(self) -> None:
        require_positive(self, "accel_noise_mps2", "init_velocity_std_mps", "min_range_sigma_m",
                         "min_bearing_sigma_rad", "gate_chi2", "reinit_after_rejections",
                         "lost_after_s", "max_position_std_m", "history_s")


class DeadReckoning:
    """The follower's pose from its own odometry, in a frame that starts at the origin."""

    def __init__(self, history: int = 64) -> None:
        self._poses: collections.deque[tuple[float, float, float, float]] = collections.deque(maxlen=history)
        self.reset()

    def reset(self) -> None:
        """Back to the origin, facing +x, with no history."""
        self.x = self.y = self.yaw = 0.0
        self._last: tuple[float, float, float] | None = None
        self._poses.clear()

    def update(self, t_s: float, speed_mps: float, yaw_rate_radps: float) -> None:
        """Integrate to ``t_s`` along the arc of the mean of the previous and the new reading.

        The arc is exact for constant speed and yaw rate.
        """
        if self._last is not None:
            t0, v0, w0 = self._last
            dt = t_s - t0
            v, w = 0.5 * (v0 + speed_mps), 0.5 * (w0 + yaw_rate_radps)
            turn = w * dt
            # chord of the arc: length v dt sinc(turn/2), along the mean heading
            chord = v * dt * (math.sin(turn / 2) / (turn / 2) if abs(turn) > 1e-9 else 1.0)
            mid = self.yaw + 0.5 * turn
            self.x += chord * math.cos(mid)
            self.y += chord * math.sin(mid)
            self.yaw += turn
        self._last = (t_s, speed_mps, yaw_rate_radps)
        self._poses.append((t_s, self.x, self.y, self.yaw))

    def pose_at(self, t_s: float) -> tuple[float, float, float]:
        """The recorded pose nearest to ``t_s`` (the newest if none is older)."""
        best = self._poses[-1]
        for pose in reversed(self._poses):
            if abs(pose[0] - t_s) < abs(best[0] - t_s):
                best = pose
            if pose[0] < t_s:
                break
        return best[1], best[2], best[3]


@dataclass(frozen=True)
class TargetView:
    """The tracked pedestrian as the follower sees it now.

    Attributes
    ----------
    position, velocity
        Estimate in the odometry frame, m and m/s, shape (2,).
    forward, left
        Position relative to the camera mount in the vehicle frame, m.
    range_m, bearing_rad
        The same as range and bearing (bearing positive left).
    position_std_m
        Largest standard deviation of the position estimate, m.
    """

    position: np.ndarray
    velocity: np.ndarray
    forward: float
    left: float
    range_m: float
    bearing_rad: float
    position_std_m: float

    @property
    def speed_mps(self) -> float:
        """Estimated walking speed, m/s."""
        return float(np.hypot(*self.velocity))


@dataclass
class TrackStats:
    """Counters of what the tracker did in an episode."""

    accepted: int = 0
    rejected: int = 0
    initialisations: int = 0


class PedestrianTracker:
    """Kalman tracker of the pedestrian's position and velocity.

    Parameters
    ----------
    params
        Tracker tuning.
    sensors
        The follower's nominal sensor model (range noise law, camera geometry).
    """

    def __init__(self, params: TrackerParams | None = None, sensors: SensorParams | None = None) -> None:
        self.params = params or TrackerParams()
        self.sensors = sensors or SensorParams()
        self.odometry = DeadReckoning()
        self._history: collections.deque[tuple[float, float, float]] = collections.deque()
        self._transitions: dict[float, tuple[np.ndarray, np.ndarray]] = {}
        self.reset()

    @property
    def camera(self) -> StereoCamera:
        """The camera geometry the detections refer to."""
        return self.sensors.camera

    def reset(self) -> None:
        """Forget the pedestrian and the vehicle's pose."""
        self.odometry.reset()
        self.kf: Any = None  # a filterpy KalmanFilter once the first detection arrives
        self._revision = 0  # counts changes of the filter, for the cached prediction
        self._prediction: tuple[tuple[float, int], np.ndarray, np.ndarray, float | None] | None = None
        self.t_filter = 0.0
        self.t_last_accepted = -math.inf
        self.last_bearing_rad = 0.0
        self.last_range_m = math.inf
        self._rejections = 0
        self._history.clear()
        self.stats = TrackStats()

    # -- filter ------------------------------------------------------------
    def _transition(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """Transition matrix and process noise over ``dt`` s (read-only arrays, cached: few distinct ``dt``)."""
        cached = self._transitions.get(dt)
        if cached is None:
            q = self.params.accel_noise_mps2 ** 2
            a, b, c = q * (dt ** 3 / 3), q * (dt ** 2 / 2), q * dt
            f = np.array([[1.0, 0.0, dt, 0.0], [0.0, 1.0, 0.0, dt], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]])
            noise = np.array([[a, 0.0, b, 0.0], [0.0, a, 0.0, b], [b, 0.0, c, 0.0], [0.0, b, 0.0, c]])
            f.flags.writeable = noise.flags.writeable = False
            if len(self._transitions) > 64:
                self._transitions.clear()
            cached = self._transitions[dt] = (f, noise)
        return cached

    def measurement(self, detection: Detection) -> tuple[np.ndarray, np.ndarray]:
        """A detection as a point in the odometry frame and its 2x2 covariance.

        The range and bearing standard deviations are the detection's own when
        it carries them (a learned detector's prediction), else the sensor
        model's; both are floored.
        """
        x, y, yaw = self.odometry.pose_at(detection.stamp_s)
        mx, my = self.camera.mount_position(x, y, yaw)
        r, angle = detection.range_m, yaw + detection.bearing_rad
        c, s = math.cos(angle), math.sin(angle)
        model_r = self.sensors.range_sigma_m(r) if detection.range_sigma_m is None else detection.range_sigma_m
        model_b = (self.sensors.noise_scale * self.sensors.bearing_noise_rad if detection.bearing_sigma_rad is None
                   else detection.bearing_sigma_rad)
        sigma_r = max(model_r, self.params.min_range_sigma_m)
        sigma_b = max(model_b, self.params.min_bearing_sigma_rad)
        jac = np.array([[c, -r * s], [s, r * c]])
        # the floor keeps the covariance invertible for a detection at (almost) zero range
        cov = jac @ np.diag([sigma_r ** 2, sigma_b ** 2]) @ jac.T + np.eye(2) * self.params.min_range_sigma_m ** 2
        return np.array([mx + r * c, my + r * s]), cov

    def _initialise(self, z: np.ndarray, cov: np.ndarray, t_s: float) -> None:
        self.kf, self.t_filter = new_filter(z, cov, self.params.init_velocity_std_mps), t_s
        self._revision += 1
        self._history.clear()
        self.stats.initialisations += 1

    def update(self, obs: Observation) -> None:
        """Advance the dead reckoning to ``obs.t_s`` and fuse the detection, if any."""
        self.odometry.update(obs.t_s, obs.odometry.speed_mps, obs.odometry.yaw_rate_radps)
        det = obs.detection
        if det is None or not (math.isfinite(det.range_m) and math.isfinite(det.bearing_rad)):
            return
        if det.range_m <= 0:
            return
        z, cov = self.measurement(det)
        stamp = min(det.stamp_s, obs.t_s)
        if self.kf is None or self.lost(obs.t_s):
            self._accept_initial(z, cov, stamp, det)
            return
        self._predict_to(stamp)
        innovation = z - _H @ self.kf.x
        s = _H @ self.kf.P @ _H.T + cov
        if float(innovation @ np.linalg.solve(s, innovation)) > self.params.gate_chi2:
            self.stats.rejected += 1
            self._rejections += 1
            if self._rejections >= self.params.reinit_after_rejections:
                self._accept_initial(z, cov, stamp, det)
            return
        self._correct(z, cov, stamp, det)

    def _predict_to(self, stamp: float) -> None:
        """Move the filter on to ``stamp`` (never back)."""
        f, q = self._transition(max(stamp - self.t_filter, 0.0))
        self.kf.predict(F=f, Q=q)
        self._revision += 1
        self.t_filter = max(self.t_filter, stamp)

    def _correct(self, z: np.ndarray, cov: np.ndarray, stamp: float, det: Detection) -> None:
        """Fuse the point ``z`` (covariance ``cov``) of ``det`` into the predicted filter."""
        self.kf.update(z, R=cov)
        self._revision += 1
        self._accepted(stamp, det)

    def _accept_initial(self, z: np.ndarray, cov: np.ndarray, stamp: float, det: Detection) -> None:
        self._initialise(z, cov, stamp)
        self._accepted(stamp, det)

    def _accepted(self, stamp: float, det: Detection) -> None:
        self.stats.accepted += 1
        self._rejections = 0
        self.t_last_accepted = stamp
        self.last_bearing_rad = det.bearing_rad
        self.last_range_m = det.range_m
        self._history.append((stamp, float(self.kf.x[0]), float(self.kf.x[1])))
        while self._history and self._history[0][0] < stamp - self.params.history_s:
            self._history.popleft()

    # -- queries -----------------------------------------------------------
    @property
    def initialised(self) -> bool:
        """Whether a track exists at all."""
        return self.kf is not None

    def predicted(self, t_s: float) -> tuple[np.ndarray, np.ndarray]:
        """State (4,) and covariance (4, 4) predicted to ``t_s`` (the filter is not changed).

        The result is kept until the filter changes, so asking again at the
        same time (``lost`` then ``view`` in one tick) costs nothing; the
        arrays are read-only.
        """
        key = (t_s, self._revision)  # t_filter only moves with a revision
        if self._prediction is None or self._prediction[0] != key:
            f, q = self._transition(max(t_s - self.t_filter, 0.0))
            state, cov = f @ self.kf.x, f @ self.kf.P @ f.T + q
            state.flags.writeable = cov.flags.writeable = False
            self._prediction = (key, state, cov, None)
        return self._prediction[1], self._prediction[2]

    def _predicted_std(self, t_s: float) -> float:
        _, cov = self.predicted(t_s)
        assert self._prediction is not None
        key, state, _, std = self._prediction
        if std is None:
            std = _largest_std(cov)
            self._prediction = (key, state, cov, std)
        return std

    def lost(self, t_s: float) -> bool:
        """No track, no detection for ``lost_after_s``, or the position too uncertain."""
        if self.kf is None:
            return True
        if t_s - self.t_last_accepted > self.params.lost_after_s:
            return True
        return self._predicted_std(t_s) > self.params.max_position_std_m

    def view(self, t_s: float) -> TargetView:
        """The pedestrian predicted to ``t_s``, relative to the vehicle now."""
        state, _ = self.predicted(t_s)
        std = self._predicted_std(t_s)
        fwd, left = self.camera.relative(self.odometry.x, self.odometry.y, self.odometry.yaw, state[0], state[1])
        rng, bearing = self.camera.range_bearing(fwd, left)
        return TargetView(state[:2].copy(), state[2:].copy(), fwd, left, rng, bearing, std)

    def forecast(self, t_s: float, steps: int, dt: float) -> np.ndarray:
        """Constant-velocity forecast, shape ``(steps + 1, 2)``, from ``t_s`` every ``dt`` s."""
        state, _ = self.predicted(t_s)
        times = np.arange(steps + 1)[:, None] * dt
        return state[None, :2] + times * state[None, 2:]

    def path(self) -> np.ndarray:
        """Recent estimates ``(t, x, y)``, oldest first, shape ``(K, 3)``."""
        return np.array(self._history, dtype=float).reshape(-1, 3)
