"""Episode metrics: pure functions of a :class:`~eval.episode.trajectory.Trajectory`.

Distances are measured from the camera mount (what the detector measures
and what the followers' target gap means) to the pedestrian's centre, on
the ground plane.  Steps where the pedestrian has left the scene
(``ped_present`` false) do not count toward distance, bearing and view
metrics; a metric with no step to count is NaN.  "The pedestrian" is the
leader; the other people in a scene count only where a metric says so
(collisions with them are counted apart from those with the leader).

The distance-keeping errors count from the first step at which the gap is
within :data:`ACQUIRE_TOLERANCE_M` of the target: a scenario that starts
with the pedestrian 8 m away measures how well the gap is kept, not how far
away the start was.  A follower that never closes the gap gets NaN there
and fails ``follow``.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from eval.episode.trajectory import Trajectory
from vehicle_model.backend import NUMPY
from vehicle_model.crowd import STOPPED_SPEED_MPS
from vehicle_model.geometry import body_clearance
from vehicle_model.pedestrian import appearance
from vehicle_model.visibility import VISIBLE_FRACTION, leader_fractions

#: Thresholds of the ``follow`` success kind.
FOLLOW_MIN_IN_VIEW = 0.8
FOLLOW_MAX_DISTANCE_ERROR_RMS_M = 1.0
#: Gap error at which distance keeping starts to count, m.
ACQUIRE_TOLERANCE_M = 0.25


def _relative(traj: Trajectory) -> tuple[np.ndarray, np.ndarray]:
    cam = traj.config.sensors.camera
    return cam.relative(traj.vehicle_x, traj.vehicle_y, traj.vehicle_yaw, traj.ped_x, traj.ped_y, NUMPY)


def gap_m(traj: Trajectory) -> np.ndarray:
    """Camera-to-pedestrian distance per step, m."""
    fwd, left = _relative(traj)
    return np.hypot(fwd, left)


def bearing_rad(traj: Trajectory) -> np.ndarray:
    """True bearing of the pedestrian from the optical axis per step, rad (left positive)."""
    fwd, left = _relative(traj)
    return np.arctan2(left, fwd)


def in_view(traj: Trajectory) -> np.ndarray:
    """Per step: the pedestrian is present and inside the detector's field of view and range."""
    fwd, left = _relative(traj)
    height = appearance(traj.pedestrian_id).detection_height_m
    return traj.ped_present & traj.config.sensors.camera.in_view(fwd, left, height, NUMPY)


def clearance_m(traj: Trajectory) -> np.ndarray:
    """Gap between the vehicle body and the pedestrian's disc per step, m (< 0: contact)."""
    radius = appearance(traj.pedestrian_id).body_radius_m
    return body_clearance(traj.vehicle_x, traj.vehicle_y, traj.vehicle_yaw, traj.ped_x, traj.ped_y,
                          radius, traj.config.vehicle, NUMPY)


def _rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(values ** 2))) if values.size else math.nan


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Half-open index ranges where ``mask`` is true."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(np.int8), [0]])))
    return list(zip(edges[::2], edges[1::2]))


def _keeping_errors(traj: Trajectory) -> np.ndarray:
    """Gap errors (m) of present steps from the first time the gap was within tolerance."""
    err = gap_m(traj) - traj.target_gap_m
    close = np.flatnonzero((np.abs(err) <= ACQUIRE_TOLERANCE_M) & traj.ped_present)
    if close.size == 0:
        return err[:0]
    return err[close[0]:][traj.ped_present[close[0]:]]


def distance_error_rms_m(traj: Trajectory) -> float:
    """RMS of (gap - target gap) once the gap was first closed, m."""
    return _rms(_keeping_errors(traj))


def distance_error_max_m(traj: Trajectory) -> float:
    """Largest |gap - target gap| once the gap was first closed, m."""
    err = np.abs(_keeping_errors(traj))
    return float(err.max()) if err.size else math.nan


def bearing_error_rms_rad(traj: Trajectory) -> float:
    """RMS of the pedestrian's bearing from the optical axis, rad (present steps)."""
    return _rms(bearing_rad(traj)[traj.ped_present])


def in_view_fraction(traj: Trajectory) -> float:
    """Share of present steps with the pedestrian in the field of view."""
    present = traj.ped_present
    return float(in_view(traj)[present].mean()) if present.any() else math.nan


def _losses(traj: Trajectory) -> list[tuple[int, int]]:
    """Out-of-view runs (while present) that follow a time in view."""
    visible, present = in_view(traj), traj.ped_present
    seen_before = np.cumsum(visible) > 0
    return [(a, b) for a, b in _runs(present & ~visible & seen_before)]


def loss_events(traj: Trajectory) -> int:
    """Times the pedestrian left the field of view after having been in it."""
    return len(_losses(traj))


def reacquire_time_max_s(traj: Trajectory) -> float:
    """Longest time out of view that ended with the pedestrian back in view, s (0: none)."""
    visible = in_view(traj)
    times = [(b - a) * traj.dt_s for a, b in _losses(traj) if b < len(traj) and visible[b]]
    return float(max(times)) if times else 0.0


def min_distance_m(traj: Trajectory) -> float:
    """Smallest camera-to-pedestrian distance with the pedestrian present, m."""
    g = gap_m(traj)[traj.ped_present]
    return float(g.min()) if g.size else math.nan


def collisions(traj: Trajectory) -> int:
    """Number of times the moving vehicle's body touched the leader (onsets).

    Contact while the car stands still (below :data:`STOPPED_SPEED_MPS`) does
    not count: the scripted pedestrian does not step around a parked car, and
    walking into it is not the follower's doing.
    """
    return len(_runs(touching_leader(traj)))


def touching_leader(traj: Trajectory) -> np.ndarray:
    """Per step, whether the moving vehicle's body touches the leader (what :func:`collisions` counts)."""
    moving = traj.vehicle_speed > STOPPED_SPEED_MPS
    return (clearance_m(traj) <= 0.0) & traj.ped_present & moving


def others_clearance_m(traj: Trajectory) -> np.ndarray:
    """Gap between the vehicle body and each other person's disc, ``(N, M)``, m (< 0: contact)."""
    radii = np.array([appearance(i).body_radius_m for i in traj.other_ids])
    others = traj.others
    return body_clearance(traj.vehicle_x[:, None], traj.vehicle_y[:, None], traj.vehicle_yaw[:, None],
                          others["x"], others["y"], radii[None, :], traj.config.vehicle, NUMPY)


def collisions_others(traj: Trajectory) -> int:
    """Times the moving vehicle's body touched someone other than the leader (onsets, summed over people)."""
    touching = touching_others(traj)
    return sum(len(_runs(touching[:, j])) for j in range(touching.shape[1]))


def touching_others(traj: Trajectory) -> np.ndarray:
    """Per step and other person, whether the moving vehicle's body touches them, ``(N, M)``."""
    if not traj.other_ids:
        return np.zeros((len(traj.vehicle_speed), 0), dtype=bool)
    moving = (traj.vehicle_speed > STOPPED_SPEED_MPS)[:, None]
    return (others_clearance_m(traj) <= 0.0) & traj.others["present"] & moving


def emergency_stop(traj: Trajectory) -> bool:
    """Whether the follower commanded an emergency stop."""
    return bool(traj.cmd_estop.any())


def success(traj: Trajectory) -> bool:
    """Success by the scenario's kind (``follow``, ``controlled_stop``, ``no_collision``).

    Never with a collision (with anyone) or an identity switch.
    """
    if collisions(traj) > 0 or collisions_others(traj) > 0 or identity_switches(traj) > 0:
        return False
    if traj.success_kind == "no_collision":
        return True
    if traj.success_kind == "controlled_stop":
        return bool(traj.vehicle_speed[-1] < STOPPED_SPEED_MPS)
    return (not emergency_stop(traj) and in_view_fraction(traj) >= FOLLOW_MIN_IN_VIEW
            and distance_error_rms_m(traj) <= FOLLOW_MAX_DISTANCE_ERROR_RMS_M)


#: A person nearer than this to the point one target gap ahead of the camera is the one being followed, m.
FOLLOWED_WITHIN_M = 1.0
#: Time following someone other than the leader that makes an identity switch, s.
SWITCH_MIN_S = 0.5


def followed_person(traj: Trajectory) -> np.ndarray:
    """Who the car follows per step: 0 the leader, ``j + 1`` other person ``j``, -1 nobody.

    The person followed is the one nearest the point one target gap ahead of
    the camera, if within :data:`FOLLOWED_WITHIN_M`.
    """
    cam = traj.config.sensors.camera
    mx, my = cam.mount_position(traj.vehicle_x, traj.vehicle_y, traj.vehicle_yaw, NUMPY)
    tx = mx + traj.target_gap_m * np.cos(traj.vehicle_yaw)
    ty = my + traj.target_gap_m * np.sin(traj.vehicle_yaw)
    xs = np.column_stack([traj.ped_x, traj.others["x"]])
    ys = np.column_stack([traj.ped_y, traj.others["y"]])
    present = np.column_stack([traj.ped_present, traj.others["present"]])
    distance = np.where(present, np.hypot(xs - tx[:, None], ys - ty[:, None]), np.inf)
    nearest = np.argmin(distance, axis=1)
    return np.where(distance[np.arange(len(traj)), nearest] <= FOLLOWED_WITHIN_M, nearest, -1)


def _wrong_runs(traj: Trajectory) -> list[tuple[int, int]]:
    if not traj.other_ids:
        return []
    return _runs(followed_person(traj) >= 1)


def identity_switches(traj: Trajectory) -> int:
    """Times the car spent at least :data:`SWITCH_MIN_S` on end following someone other than the leader."""
    shortest = SWITCH_MIN_S / traj.dt_s - 1e-9
    return sum(1 for a, b in _wrong_runs(traj) if b - a >= shortest)


def wrong_person_s(traj: Trajectory) -> float:
    """Time spent following someone other than the leader, s."""
    return float(sum(b - a for a, b in _wrong_runs(traj)) * traj.dt_s)


def leader_occluded_s(traj: Trajectory) -> float:
    """Time the leader was inside the view but hidden from the detector, s.

    Ray-cast as the detector's occlusion model sees it
    (:mod:`vehicle_model.visibility`: other people and clutter hide the
    leader).  Computed where the scene holds others or the sensors model
    occlusion; elsewhere 0 (the detector saw through everything).
    """
    if not traj.other_ids and not traj.config.sensors.occlusion:
        return 0.0
    others = traj.others
    fractions = leader_fractions(traj.config.sensors.camera, (traj.vehicle_x, traj.vehicle_y, traj.vehicle_yaw),
                                 (traj.ped_x, traj.ped_y), appearance(traj.pedestrian_id),
                                 (others["x"], others["y"], others["present"]),
                                 [appearance(i) for i in traj.other_ids], np.flatnonzero(in_view(traj)), traj.clutter)
    return float(int((fractions < VISIBLE_FRACTION).sum()) * traj.dt_s)


def min_distance_anyone_m(traj: Trajectory) -> float:
    """Smallest camera-to-person distance over the leader and everyone else present, m."""
    fwd, left = traj.config.sensors.camera.relative(traj.vehicle_x[:, None], traj.vehicle_y[:, None],
                                                    traj.vehicle_yaw[:, None], traj.others["x"], traj.others["y"],
                                                    NUMPY)
    others = np.where(traj.others["present"], np.hypot(fwd, left), np.inf)
    leader = np.where(traj.ped_present, gap_m(traj), np.inf)
    nearest = float(min(leader.min(initial=np.inf), others.min(initial=np.inf)))
    return nearest if math.isfinite(nearest) else math.nan


def rate_rms(values: np.ndarray, dt_s: float) -> float:
    """RMS rate of change of a series sampled every ``dt_s``, per second (NaN for fewer than two values)."""
    return _rms(np.diff(np.asarray(values, dtype=float)) / dt_s)


def percentile_ms(compute_s: np.ndarray, q: float) -> float:
    """The ``q``-th percentile of compute times given in s, in ms (NaN for none)."""
    compute_s = np.asarray(compute_s, dtype=float)
    return float(np.percentile(compute_s, q) * 1e3) if compute_s.size else math.nan


def count_over(compute_s: np.ndarray, period_s: float) -> int:
    """How many compute times (s) exceed the control period ``period_s``."""
    return int((np.asarray(compute_s, dtype=float) > period_s).sum())


def onsets(mask: np.ndarray) -> int:
    """How many runs of true steps ``mask`` holds."""
    return len(_runs(np.asarray(mask, dtype=bool)))


def steering_rate_rms(traj: Trajectory) -> float:
    """RMS rate of change of the steering command, RC units per second."""
    return rate_rms(traj.cmd_steering, traj.dt_s)


def jerk_rms(traj: Trajectory) -> float:
    """RMS longitudinal jerk of the vehicle, m/s^3."""
    return rate_rms(traj.accel_mps2, traj.dt_s)


def compute_ms_p50(traj: Trajectory) -> float:
    """Median compute time of the follower per step, ms."""
    return percentile_ms(traj.compute_s, 50)


def compute_ms_p99(traj: Trajectory) -> float:
    """99th percentile of the follower's compute time per step, ms."""
    return percentile_ms(traj.compute_s, 99)


def deadline_misses(traj: Trajectory) -> int:
    """Steps whose compute time exceeded the control period."""
    return count_over(traj.compute_s, traj.dt_s)


def _safety_onsets(traj: Trajectory, least: int) -> int:
    return onsets(np.asarray(traj.safety["action"]) >= least) if traj.safety else 0


def safety_interventions(traj: Trajectory) -> int:
    """Times the safety filter under the follower overruled it (runs of steps it cut the throttle or braked)."""
    return _safety_onsets(traj, 1)


def safety_brakes(traj: Trajectory) -> int:
    """Times the safety filter applied the emergency brake (runs of braking steps)."""
    return _safety_onsets(traj, 2)


def path_length_m(traj: Trajectory) -> float:
    """Distance the vehicle drove, m."""
    return float(np.hypot(np.diff(traj.vehicle_x), np.diff(traj.vehicle_y)).sum())


METRICS: dict[str, Callable[[Trajectory], float | int | bool]] = {
    f.__name__: f for f in (
        distance_error_rms_m, distance_error_max_m, bearing_error_rms_rad, in_view_fraction,
        loss_events, reacquire_time_max_s, min_distance_m, collisions, collisions_others, emergency_stop, success,
        steering_rate_rms, jerk_rms, compute_ms_p50, compute_ms_p99, deadline_misses, path_length_m,
        identity_switches, wrong_person_s, leader_occluded_s, min_distance_anyone_m, safety_interventions,
        safety_brakes,
    )
}


def compute_metrics(traj: Trajectory) -> dict[str, float | int | bool]:
    """Every metric of :data:`METRICS` for one trajectory."""
    return {name: fn(traj) for name, fn in METRICS.items()}
