"""The pedestrian tracker on synthetic tracks, and the follower's dead reckoning."""

from __future__ import annotations

import math

import numpy as np
import pytest

from followers.tracking import DeadReckoning, PedestrianTracker, TrackerParams
from vehicle_model.pedestrian import PedestrianState
from vehicle_model.sensors import Detection, Observation, Odometry, SensorParams, VehicleTruth, measure_detection

DT = 1 / 15
SENSORS = SensorParams(dropout_prob=0.0, latency_s=0.0)
PARKED = VehicleTruth(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


def walking(t: float) -> PedestrianState:
    """Walks across in front of a parked car: from (4, -2) north-east at 1 m/s."""
    return PedestrianState(4.0 + 0.6 * t, -2.0 + 0.8 * t, math.atan2(0.8, 0.6), 1.0, True)


def feed(tracker: PedestrianTracker, steps: int, rng: np.random.Generator, *, t0: float = 0.0,
         detect: bool = True) -> list[tuple[float, np.ndarray, np.ndarray]]:
    """Observations of the walking pedestrian from the parked car; returns (t, position error, velocity)."""
    out = []
    for k in range(steps):
        t = t0 + k * DT
        det = measure_detection(SENSORS, PARKED, walking(t), 0.7, t, rng) if detect else None
        tracker.update(Observation(t, Odometry(0.0, 0.0), det))
        if tracker.initialised:
            truth, view = walking(t), tracker.view(t)
            out.append((t, view.position - np.array([truth.x, truth.y]), view.velocity))
    return out


def test_estimate_converges_below_the_measurement_noise():
    tracker = PedestrianTracker(sensors=SENSORS)
    errors = feed(tracker, 120, np.random.default_rng(3))  # 8 s, the pedestrian stays within 10 m
    settled = np.array([e for t, e, _ in errors if t > 3.0])
    rms = math.sqrt(np.mean(np.sum(settled ** 2, axis=1)))
    # the detections themselves, converted to points, over the same steps
    raw = []
    for t, _, _ in errors:
        if t > 3.0:
            det = measure_detection(SENSORS, PARKED, walking(t), 0.7, t, np.random.default_rng(int(t * 1e3)))
            point, _ = tracker.measurement(det)
            raw.append(point - np.array([walking(t).x, walking(t).y]))
    raw_rms = math.sqrt(np.mean(np.sum(np.array(raw) ** 2, axis=1)))
    assert rms < raw_rms  # measured: 0.30 m against 0.45 m
    # the velocity is unbiased: its mean over a fresh run's settled part is the true one
    velocities = [v for t, _, v in feed(PedestrianTracker(sensors=SENSORS), 120, np.random.default_rng(8))
                  if t > 3.0]
    assert np.mean(velocities, axis=0) == pytest.approx([0.6, 0.8], abs=0.08)


def test_coasting_grows_the_covariance_until_the_track_is_lost():
    tracker = PedestrianTracker(sensors=SENSORS)
    rng = np.random.default_rng(4)
    feed(tracker, 60, rng)
    t_last = 59 * DT
    stds = [tracker.view(t_last + k * DT).position_std_m for k in range(1, 30)]
    assert all(b > a for a, b in zip(stds, stds[1:]))
    assert not tracker.lost(t_last + 0.5 * tracker.params.lost_after_s)
    assert tracker.lost(t_last + 1.01 * tracker.params.lost_after_s)


def test_gating_rejects_an_injected_outlier():
    tracker = PedestrianTracker(sensors=SENSORS)
    rng = np.random.default_rng(5)
    feed(tracker, 60, rng)
    t = 60 * DT
    before = tracker.view(t).position
    true = walking(t)
    rng_m, bearing = math.hypot(true.x - 0.3, true.y) + 3.0, math.atan2(true.y, true.x - 0.3) + 0.3
    tracker.update(Observation(t, Odometry(0.0, 0.0), Detection(rng_m, bearing, t)))
    assert tracker.stats.rejected == 1
    assert np.hypot(*(tracker.view(t).position - before)) < 0.1


def test_repeated_consistent_jumps_reinitialise_the_track():
    params = TrackerParams()
    tracker = PedestrianTracker(params, SENSORS)
    feed(tracker, 45, np.random.default_rng(6))
    t0 = 45 * DT
    for k in range(params.reinit_after_rejections):
        tracker.update(Observation(t0 + k * DT, Odometry(0.0, 0.0), Detection(6.0, 0.5, t0 + k * DT)))
    assert tracker.stats.initialisations == 2
    assert tracker.view(t0 + 4 * DT).bearing_rad == pytest.approx(0.5, abs=0.05)


def test_forecast_is_constant_velocity():
    tracker = PedestrianTracker(sensors=SENSORS)
    feed(tracker, 90, np.random.default_rng(7))
    now = 89 * DT
    path = tracker.forecast(now, 20, 0.1)
    state, _ = tracker.predicted(now)
    np.testing.assert_allclose(np.diff(path, axis=0), np.tile(state[2:] * 0.1, (20, 1)), atol=1e-12)


def test_dead_reckoning_follows_a_circle_exactly_at_constant_speed_and_yaw_rate():
    odo = DeadReckoning()
    v, w = 1.2, 0.4
    for k in range(100):
        odo.update(k * DT, v, w)
    t = 99 * DT
    radius = v / w
    assert odo.yaw == pytest.approx(w * t)
    assert (odo.x, odo.y) == pytest.approx((radius * math.sin(w * t), radius * (1 - math.cos(w * t))), abs=1e-9)


def test_detections_are_placed_with_the_pose_of_their_frame_time():
    tracker = PedestrianTracker(sensors=SENSORS)
    for k in range(10):  # drive north-east at 1 m/s, no turning
        tracker.update(Observation(k * DT, Odometry(1.0, 0.0), None))
    stamp = 4 * DT
    point, _ = tracker.measurement(Detection(2.0, 0.0, stamp))
    x_then = 1.0 * stamp  # trapezoid of constant readings: exact
    assert point == pytest.approx([x_then + SENSORS.camera.forward_offset_m + 2.0, 0.0])


def test_a_detection_carrying_its_own_sigmas_sets_the_measurement_noise():
    tracker = PedestrianTracker()
    tracker.update(Observation(0.0, Odometry(0.0, 0.0)))
    floor = tracker.params.min_range_sigma_m
    own = tracker.measurement(Detection(2.0, 0.0, 0.0, range_sigma_m=0.3, bearing_sigma_rad=0.05))[1]
    # bearing 0: the range error lies along x, the bearing error (r sigma_b) along y, plus the floor on both
    assert own == pytest.approx(np.diag([0.3 ** 2 + floor ** 2, (2.0 * 0.05) ** 2 + floor ** 2]))
    model = tracker.measurement(Detection(2.0, 0.0, 0.0))[1]
    sigma_r = max(tracker.sensors.range_sigma_m(2.0), floor)
    assert model[0, 0] == pytest.approx(sigma_r ** 2 + floor ** 2)
    tiny = tracker.measurement(Detection(2.0, 0.0, 0.0, range_sigma_m=1e-6, bearing_sigma_rad=1e-6))[1]
    assert math.sqrt(tiny[0, 0]) >= floor  # the floors hold for an over-confident detector


def test_the_kept_prediction_is_the_constant_velocity_one_and_follows_every_update():
    tracker = PedestrianTracker(TrackerParams(accel_noise_mps2=0.7), sensors=SENSORS)
    rng = np.random.default_rng(5)
    feed(tracker, 20, rng)
    t = 19 * DT + 0.4
    state, cov = tracker.predicted(t)
    # the textbook constant-velocity prediction over dt, written out here
    dt, q = t - tracker.t_filter, 0.7 ** 2
    f = np.eye(4)
    f[0, 2] = f[1, 3] = dt
    noise = np.zeros((4, 4))
    for i, j in ((0, 2), (1, 3)):
        noise[i, i], noise[i, j], noise[j, i], noise[j, j] = q * dt ** 3 / 3, q * dt ** 2 / 2, q * dt ** 2 / 2, q * dt
    np.testing.assert_allclose(state, f @ tracker.kf.x, rtol=0, atol=1e-12)
    np.testing.assert_allclose(cov, f @ tracker.kf.P @ f.T + noise, rtol=0, atol=1e-12)
    with pytest.raises(ValueError):
        state[0] = 0.0  # what is kept for the next question cannot be changed by the one asking
    again, _ = tracker.predicted(t)
    assert again is state
    assert tracker.view(t).position_std_m == pytest.approx(math.sqrt(max(np.linalg.eigvalsh(cov[:2, :2]))))
    # a new detection changes the filter, so the same question gets a new answer
    before = state.copy()
    det = measure_detection(SENSORS, PARKED, walking(t), 0.7, t, rng)
    tracker.update(Observation(t, Odometry(0.0, 0.0), det))
    after, _ = tracker.predicted(t)
    assert not np.array_equal(after, before)
    np.testing.assert_allclose(after, tracker.kf.x, rtol=0, atol=1e-12)  # dt = 0 now
