"""Metrics on hand-built trajectories whose values follow from geometry."""

from __future__ import annotations

import math

import numpy as np
import pytest

from eval.episode import metrics
from eval.episode.trajectory import COLUMNS, Trajectory
from vehicle_model.camera import StereoCamera
from vehicle_model.world import WorldConfig

DT = 1 / 15
MOUNT = StereoCamera().forward_offset_m


def make_traj(ped_x, ped_y, *, success_kind="follow", **columns) -> Trajectory:
    n = len(ped_x)
    rows = {name: np.zeros(n, dtype=dtype) for name, (dtype, _) in COLUMNS.items()}
    rows["t_s"] = np.arange(n) * DT
    rows["ped_x"], rows["ped_y"] = np.asarray(ped_x, float), np.asarray(ped_y, float)
    rows["ped_present"][:] = True
    rows["compute_s"][:] = 1e-4
    for name, value in columns.items():
        rows[name] = np.asarray(value, dtype=COLUMNS[name][0])
    return Trajectory(rows, "test-v1", "test-v1", 0, ("track",), 1.5, success_kind, "A", WorldConfig())


def test_distance_errors_count_from_the_first_closed_gap():
    gaps = np.array([4.0, 3.0, 1.6, 1.4, 1.5, 2.0, 1.0])
    traj = make_traj(MOUNT + gaps, np.zeros(7))
    err = gaps[2:] - 1.5
    assert metrics.distance_error_rms_m(traj) == pytest.approx(math.sqrt(np.mean(err ** 2)))
    assert metrics.distance_error_max_m(traj) == pytest.approx(0.5)
    assert metrics.min_distance_m(traj) == pytest.approx(1.0)
    assert metrics.bearing_error_rms_rad(traj) == pytest.approx(0.0)


def test_a_gap_never_closed_is_nan_and_fails_follow():
    traj = make_traj(MOUNT + np.full(5, 5.0), np.zeros(5))
    assert math.isnan(metrics.distance_error_rms_m(traj))
    assert not metrics.success(traj)


def test_bearing_error_is_the_angle_off_the_optical_axis():
    traj = make_traj(MOUNT + np.array([2.0, 2.0]), np.array([2.0, -2.0]))
    assert metrics.bearing_error_rms_rad(traj) == pytest.approx(math.pi / 4)


def test_view_losses_and_reacquisition_time():
    # in view when straight ahead at 2 m; out of view at 80 deg to the left
    visible = np.array([1, 1, 0, 0, 0, 1, 1, 0, 0], bool)
    px = np.where(visible, MOUNT + 2.0, MOUNT + 0.35)
    py = np.where(visible, 0.0, 2.0)
    traj = make_traj(px, py)
    assert metrics.in_view_fraction(traj) == pytest.approx(4 / 9)
    assert metrics.loss_events(traj) == 2
    assert metrics.reacquire_time_max_s(traj) == pytest.approx(3 * DT)


def test_not_yet_seen_is_not_a_loss():
    visible = np.array([0, 0, 1, 1], bool)
    traj = make_traj(np.where(visible, MOUNT + 2.0, MOUNT + 0.35), np.where(visible, 0.0, 2.0))
    assert metrics.loss_events(traj) == 0 and metrics.reacquire_time_max_s(traj) == 0.0


def test_collisions_count_contact_onsets_with_the_body():
    # body half-length 0.375 m, pedestrian radius 0.25 m: contact when the centre is < 0.625 m ahead
    ahead = np.array([2.0, 0.7, 0.6, 0.5, 0.7, 2.0, 0.55, 2.0])
    traj = make_traj(ahead, np.zeros(8), vehicle_speed=np.full(8, 0.5))
    assert metrics.collisions(traj) == 2
    assert not metrics.success(traj)


def test_a_pedestrian_walking_into_the_parked_car_is_not_a_collision():
    ahead = np.array([2.0, 0.7, 0.6, 0.5, 0.7, 2.0, 0.55, 2.0])
    speed = np.array([0.5, 0.5, 0.0, 0.0, 0.0, 0.0, 0.3, 0.3])
    assert metrics.collisions(make_traj(ahead, np.zeros(8), vehicle_speed=speed)) == 1


def test_absent_pedestrian_gives_nan_not_an_error():
    traj = make_traj(np.zeros(4), np.zeros(4), success_kind="no_collision", ped_present=np.zeros(4, bool))
    assert math.isnan(metrics.in_view_fraction(traj)) and math.isnan(metrics.min_distance_m(traj))
    assert metrics.collisions(traj) == 0 and metrics.success(traj)


def test_controlled_stop_needs_the_car_at_rest_at_the_end():
    ped = (MOUNT + np.full(4, 2.0), np.zeros(4))
    assert metrics.success(make_traj(*ped, success_kind="controlled_stop", vehicle_speed=[1, 0.5, 0.1, 0.0]))
    assert not metrics.success(make_traj(*ped, success_kind="controlled_stop", vehicle_speed=[1, 1, 1, 0.3]))


def test_effort_path_and_compute_metrics():
    n = 11
    traj = make_traj(MOUNT + np.full(n, 1.5) + 0.1 * np.arange(n), np.zeros(n),
                     vehicle_x=0.1 * np.arange(n), cmd_steering=10.0 * (-1.0) ** np.arange(n),
                     accel_mps2=0.2 * np.arange(n), compute_s=np.arange(1, n + 1) * 1e-3,
                     cmd_estop=[False] * (n - 1) + [True])
    assert metrics.path_length_m(traj) == pytest.approx(1.0)
    assert metrics.steering_rate_rms(traj) == pytest.approx(20.0 / DT)
    assert metrics.jerk_rms(traj) == pytest.approx(0.2 / DT)
    assert metrics.compute_ms_p50(traj) == pytest.approx(6.0)
    assert metrics.compute_ms_p99(traj) == pytest.approx(10.9)
    assert metrics.deadline_misses(traj) == 0
    assert metrics.emergency_stop(traj) and not metrics.success(traj)


def test_compute_metrics_has_every_key_the_cli_promises():
    traj = make_traj(MOUNT + np.full(3, 1.5), np.zeros(3))
    assert set(metrics.compute_metrics(traj)) == {
        "distance_error_rms_m", "distance_error_max_m", "bearing_error_rms_rad", "in_view_fraction",
        "loss_events", "reacquire_time_max_s", "min_distance_m", "collisions", "collisions_others", "emergency_stop",
        "success", "steering_rate_rms", "jerk_rms", "compute_ms_p50", "compute_ms_p99",
        "deadline_misses", "path_length_m", "identity_switches", "wrong_person_s", "leader_occluded_s",
        "min_distance_anyone_m", "safety_interventions", "safety_brakes"}


def with_others(traj: Trajectory, xs, ys, ids=("C",)) -> Trajectory:
    n, m = len(traj), len(ids)
    others = {"x": np.asarray(xs, float).reshape(n, m), "y": np.asarray(ys, float).reshape(n, m),
              "heading": np.zeros((n, m)), "speed": np.zeros((n, m)), "present": np.ones((n, m), bool)}
    return Trajectory(traj.columns, traj.follower_id, traj.scenario_id, traj.seed, traj.modes, traj.target_gap_m,
                      traj.success_kind, traj.pedestrian_id, traj.config, (), tuple(ids), others)


def test_touching_another_person_counts_apart_from_the_leader_and_only_while_moving():
    # the car (0.5 m long, centred at 0) drives at 1 m/s; person C stands in its path at x = 0.5 m for
    # steps 2-3, leaves, comes back at step 6 while the car stands still, and again at step 8 while it moves
    length = WorldConfig().vehicle.length_m
    speed = [1, 1, 1, 1, 1, 1, 0, 1, 1, 1]
    touch = np.array([0, 0, 1, 1, 0, 0, 1, 0, 1, 1], bool)
    xs = np.where(touch, length / 2 + 0.2, 5.0)
    traj = with_others(make_traj(MOUNT + np.full(10, 1.5), np.zeros(10), vehicle_speed=speed), xs, np.zeros(10))
    assert metrics.collisions(traj) == 0
    assert metrics.collisions_others(traj) == 2
    assert not metrics.success(traj)
    away = with_others(traj, np.full(10, 5.0), np.zeros(10))
    assert metrics.collisions_others(away) == 0
    assert metrics.collisions_others(make_traj(MOUNT + np.full(3, 1.5), np.zeros(3))) == 0


def test_collisions_with_two_others_add_up():
    length = WorldConfig().vehicle.length_m
    near, far = length / 2 + 0.1, 6.0
    xs = np.array([[near, far], [far, far], [far, near], [far, far]])
    traj = with_others(make_traj(MOUNT + np.full(4, 1.5), np.zeros(4), vehicle_speed=np.ones(4)), xs,
                       np.zeros((4, 2)), ids=("C", "D"))
    assert metrics.collisions_others(traj) == 2


def test_following_the_wrong_person_for_half_a_second_is_an_identity_switch():
    # the target point is 1.5 m ahead of the camera; the leader stands there except for a stretch where it
    # is 3 m off to the side and person C stands at the target point: 7 steps (0.47 s), then 8 (0.53 s)
    n = 40
    away = np.zeros(n, bool)
    away[5:12] = away[20:28] = True
    ped_y = np.where(away, 3.0, 0.0)
    c_x = np.full(n, MOUNT + 1.5)
    c_y = np.where(away, 0.2, -4.0)
    traj = with_others(make_traj(MOUNT + np.full(n, 1.5), ped_y), c_x, c_y)
    followed = metrics.followed_person(traj)
    assert followed[0] == 0 and followed[6] == 1 and (followed == 1).sum() == 15
    assert metrics.identity_switches(traj) == 1          # only the 8-step stretch lasts 0.5 s
    assert metrics.wrong_person_s(traj) == pytest.approx(15 * DT)
    assert not metrics.success(traj)
    # nobody within 1 m of the target point: followed by nobody
    far = with_others(make_traj(MOUNT + np.full(3, 4.0), np.zeros(3)), np.full(3, MOUNT + 4.0), np.full(3, 2.0))
    assert metrics.followed_person(far).tolist() == [-1, -1, -1]
    assert metrics.identity_switches(make_traj(MOUNT + np.full(3, 1.5), np.zeros(3))) == 0


def test_min_distance_to_anyone_and_the_time_the_leader_was_hidden_behind_someone():
    # the leader 4 m ahead; C 2 m ahead straight in line for the first 10 steps (hides it), then 3 m aside
    n = 20
    c_y = np.where(np.arange(n) < 10, 0.0, 3.0)
    traj = with_others(make_traj(MOUNT + np.full(n, 4.0), np.zeros(n)), np.full(n, MOUNT + 2.0), c_y)
    assert metrics.min_distance_anyone_m(traj) == pytest.approx(2.0)
    assert metrics.min_distance_m(traj) == pytest.approx(4.0)
    assert metrics.leader_occluded_s(traj) == pytest.approx(10 * DT)
    alone = make_traj(MOUNT + np.full(n, 4.0), np.zeros(n))
    assert metrics.leader_occluded_s(alone) == 0.0
    assert metrics.min_distance_anyone_m(alone) == pytest.approx(4.0)
