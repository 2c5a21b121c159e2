"""Tracking the leader among other people: a track per person, data association, re-identification.

:class:`LeaderTracker` is a :class:`~followers.tracking.PedestrianTracker`
-- its filter is the leader's, and every query a follower makes (``lost``,
``view``, ``forecast``, ``path``) answers for the leader -- that also keeps
a constant-velocity Kalman track (filterpy) of everybody else the detector
reports.  Each frame:

1. every track is predicted to the frame's time stamp;
2. detections are associated to tracks by a linear assignment (scipy's
   Hungarian solver) on a cost of the squared Mahalanobis distance of the
   position plus ``appearance_weight`` times the squared distance of the
   appearance descriptor to the track's mean descriptor over
   ``descriptor_sigma``; a pair outside the position gate (``gate_chi2`` of
   the tracker's settings) or, for a track with a mean descriptor, outside
   ``descriptor_gate`` is never associated;
3. associated tracks are corrected, unassociated detections start tentative
   tracks, tracks without a detection for ``delete_after_s`` are deleted,
   and a track is confirmed after ``confirm_hits`` detections.

The leader is picked the first time a confirmed track lies within
``start_bearing_rad`` of the optical axis (the one nearest it): the person
in front of the car at the start -- or, where the operator pointed the
follower at its leader (:attr:`~vehicle_model.sensors.Observation.designated_bearing_rad`,
a scenario's ``sensors: {designate_leader: true}``), of that bearing.  Its
descriptor is captured then and refined only while it is associated with
nobody else near it.  A leader's track without
detections is not deleted: while another, nearer track covers its bearing
(:meth:`hidden`) the leader is *behind someone*, and when it is lost and not
hidden it is *gone* -- then a confirmed track whose mean descriptor lies
within ``reid_distance`` of the leader's, after ``reid_min_hits`` detections,
becomes the leader (re-identification).  The released single-target
tracker, by contrast, follows whatever detection is nearest.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from filterpy.kalman import KalmanFilter
from scipy.optimize import linear_sum_assignment

from followers.tracking import PedestrianTracker, TrackerParams, new_filter
from vehicle_model.geometry import wrap_angle
from vehicle_model.sensors import Detection, Observation, SensorParams
from vehicle_model.validation import require_non_negative, require_positive

_NEVER = 1e12  # the cost of a pair outside a gate


@dataclass(frozen=True)
class PeopleTrackerParams:
    """Tuning of the multi-person part of :class:`LeaderTracker`.

    Attributes
    ----------
    confirm_hits
        Detections after which a tentative track is confirmed.
    delete_after_s
        Time without a detection after which a track other than the leader's is deleted, s.
    appearance_weight
        Weight of the descriptor term in the association cost.
    descriptor_sigma
        Scale of descriptor differences in the cost (the descriptors' noise).
    descriptor_gate
        Largest descriptor distance at which a detection may join a track with a mean descriptor.
    reid_distance
        Mean-descriptor distance within which a track is taken for the lost leader.
    reid_min_hits
        Detections a track needs before it can be taken for the leader.
    start_bearing_rad
        The leader is picked among confirmed tracks within this bearing of the optical axis (or of the
        bearing the operator designated), rad.
    occluder_half_width_m
        Half the width a nearer person covers when judging whether the leader is behind them, m.
    hidden_depth_margin_m
        While the leader is behind someone, a detection nearer than the leader's predicted range by more
        than this is the one in front, never the leader, m.
    """

    confirm_hits: int = 3
    delete_after_s: float = 1.0
    appearance_weight: float = 1.0
    descriptor_sigma: float = 0.05
    descriptor_gate: float = 0.35
    reid_distance: float = 0.07
    reid_min_hits: int = 6
    start_bearing_rad: float = 0.8
    occluder_half_width_m: float = 0.45
    hidden_depth_margin_m: float = 0.3

    def __post_init__(self) -> None:
        require_positive(self, "confirm_hits", "delete_after_s", "descriptor_sigma", "descriptor_gate",
                         "reid_distance", "reid_min_hits", "start_bearing_rad", "occluder_half_width_m")
        require_non_negative(self, "appearance_weight", "hidden_depth_margin_m")


@dataclass
class _Track:
    """One person other than the leader: a filter, counts and the running mean of the descriptor."""

    ident: int
    kf: KalmanFilter
    t_filter: float
    t_last: float
    hits: int = 1
    descriptor_sum: np.ndarray | None = None
    descriptor_count: int = 0

    def add_descriptor(self, descriptor: tuple[float, ...] | None) -> None:
        if descriptor is None:
            return
        d = np.asarray(descriptor, dtype=float)
        self.descriptor_sum = d.copy() if self.descriptor_sum is None else self.descriptor_sum + d
        self.descriptor_count += 1

    @property
    def descriptor(self) -> np.ndarray | None:
        return None if self.descriptor_sum is None else self.descriptor_sum / self.descriptor_count


@dataclass
class PeopleStats:
    """What the multi-person part did in an episode."""

    tracks_started: int = 0
    leader_picked_at_s: float | None = None
    hidden_steps: int = 0
    #: When a re-identification gave the leader's filter to another track, s.
    switches: list[float] = field(default_factory=list)

    @property
    def reidentifications(self) -> int:
        """How many re-identifications there were."""
        return len(self.switches)


class LeaderTracker(PedestrianTracker):
    """The leader's tracker among everyone the detector reports.

    Parameters
    ----------
    params
        The leader filter's tuning (the single-target tracker's).
    sensors
        The follower's nominal sensor model.
    people
        Association, track management and re-identification.
    """

    def __init__(self, params: TrackerParams | None = None, sensors: SensorParams | None = None,
                 people: PeopleTrackerParams | None = None) -> None:
        self.people = people or PeopleTrackerParams()
        super().__init__(params, sensors)

    def reset(self) -> None:
        """Forget everyone, the leader included."""
        super().reset()
        self.others: list[_Track] = []
        self.leader_descriptor: np.ndarray | None = None
        self._leader_descriptor_count = 0
        self._next_ident = 0
        self._was_hidden = False
        self.people_stats = PeopleStats()

    # -- one frame -------------------------------------------------------
    def update(self, obs: Observation) -> None:
        """Advance the dead reckoning, associate every detection of ``obs`` and manage the tracks."""
        self.odometry.update(obs.t_s, obs.odometry.speed_mps, obs.odometry.yaw_rate_radps)
        detections = [d for d in obs.detections
                      if math.isfinite(d.range_m) and math.isfinite(d.bearing_rad) and d.range_m > 0]
        if detections:
            stamp = min(min(d.stamp_s for d in detections), obs.t_s)
            points = [self.measurement(d) for d in detections]
            self._associate(detections, points, stamp)
        self._was_hidden = self.kf is not None and self.hidden(obs.t_s)
        self.others = [t for t in self.others if obs.t_s - t.t_last <= self.people.delete_after_s]
        if self.kf is None:
            self._pick_leader(obs.t_s, obs.designated_bearing_rad)
        elif self.lost(obs.t_s) and not self.hidden(obs.t_s):
            self._reidentify(obs.t_s)
        if self.kf is not None and self.lost(obs.t_s) and self.hidden(obs.t_s):
            self.people_stats.hidden_steps += 1

    def _predicted_at(self, kf: KalmanFilter, t_filter: float, stamp: float) -> tuple[np.ndarray, np.ndarray]:
        f, q = self._transition(max(stamp - t_filter, 0.0))
        return f @ kf.x, f @ kf.P @ f.T + q

    def _cost(self, state: np.ndarray, cov: np.ndarray, mean_descriptor: np.ndarray | None,
              z: np.ndarray, r: np.ndarray, det: Detection) -> float:
        innovation = z - state[:2]
        d2 = float(innovation @ np.linalg.solve(cov[:2, :2] + r, innovation))
        if d2 > self.params.gate_chi2:
            return _NEVER
        if mean_descriptor is None or det.descriptor is None:
            return d2
        distance = float(np.linalg.norm(np.asarray(det.descriptor) - mean_descriptor))
        if distance > self.people.descriptor_gate:
            return _NEVER
        return d2 + self.people.appearance_weight * (distance / self.people.descriptor_sigma) ** 2

    def _associate(self, detections: list[Detection], points: list[tuple[np.ndarray, np.ndarray]],
                   stamp: float) -> None:
        rows: list[tuple[KalmanFilter, float, np.ndarray | None]] = []
        if self.kf is not None:
            rows.append((self.kf, self.t_filter, self.leader_descriptor))
        rows += [(t.kf, t.t_filter, t.descriptor) for t in self.others]
        cost = np.full((len(rows), len(detections)), _NEVER)
        for i, (kf, t_filter, descriptor) in enumerate(rows):
            state, cov = self._predicted_at(kf, t_filter, stamp)
            for j, (det, (z, r)) in enumerate(zip(detections, points)):
                cost[i, j] = self._cost(state, cov, descriptor, z, r, det)
        if self.kf is not None and self._was_hidden:  # the one in front of a hidden leader is not the leader
            leader_range = self._range_bearing_of(self.predicted(stamp)[0])[0]
            for j, det in enumerate(detections):
                if det.range_m < leader_range - self.people.hidden_depth_margin_m:
                    cost[0, j] = _NEVER
        pairs = [(i, j) for i, j in zip(*linear_sum_assignment(cost)) if cost[i, j] < _NEVER] if rows else []
        taken = {j for _, j in pairs}
        leader_row = 0 if self.kf is not None else None
        for i, j in pairs:
            z, r = points[j]
            if i == leader_row:
                self._predict_to(stamp)
                self._correct(z, r, stamp, detections[j])
                self._learn_leader(detections[j], z)
            else:
                self._correct_other(self.others[i - (leader_row is not None)], z, r, stamp, detections[j])
        for j, det in enumerate(detections):
            if j not in taken:
                self._start(points[j][0], points[j][1], stamp, det)

    def _correct_other(self, track: _Track, z: np.ndarray, r: np.ndarray, stamp: float, det: Detection) -> None:
        f, q = self._transition(max(stamp - track.t_filter, 0.0))
        track.kf.predict(F=f, Q=q)
        track.kf.update(z, R=r)
        track.t_filter = max(track.t_filter, stamp)
        track.t_last = stamp
        track.hits += 1
        track.add_descriptor(det.descriptor)

    def _start(self, z: np.ndarray, r: np.ndarray, stamp: float, det: Detection) -> None:
        track = _Track(self._next_ident, new_filter(z, r, self.params.init_velocity_std_mps), stamp, stamp)
        track.add_descriptor(det.descriptor)
        self._next_ident += 1
        self.others.append(track)
        self.people_stats.tracks_started += 1

    def _learn_leader(self, det: Detection, z: np.ndarray) -> None:
        """Refine the leader's descriptor with this detection, unless someone else stands close (it may be theirs)."""
        if det.descriptor is None:
            return
        crowded = any(np.hypot(*(t.kf.x[:2] - z)) < 2 * self.people.occluder_half_width_m for t in self.others)
        if crowded:
            return
        d = np.asarray(det.descriptor, dtype=float)
        n = self._leader_descriptor_count
        self.leader_descriptor = d if self.leader_descriptor is None else (self.leader_descriptor * n + d) / (n + 1)
        self._leader_descriptor_count = min(n + 1, 50)  # a running mean over the last ~50 clean frames

    def _adopt(self, track: _Track) -> None:
        """Make ``track`` the leader's filter."""
        self._initialise(track.kf.x[:2].copy(), track.kf.P[:2, :2].copy(), track.t_filter)
        self.kf.x, self.kf.P = track.kf.x.copy(), track.kf.P.copy()
        self.t_last_accepted = track.t_last
        self.last_range_m, self.last_bearing_rad = self._range_bearing_of(track.kf.x)
        self.others.remove(track)

    def _pick_leader(self, t_s: float, designated_bearing_rad: float | None) -> None:
        confirmed = [t for t in self.others if t.hits >= self.people.confirm_hits]
        if not confirmed:
            return
        bearings = [self._range_bearing_of(t.kf.x)[1] for t in confirmed]
        if designated_bearing_rad is None:  # the person in front
            bearings = [abs(b) for b in bearings]
        else:
            bearings = [abs(wrap_angle(b - designated_bearing_rad)) for b in bearings]
        best = int(np.argmin(bearings))
        if bearings[best] > self.people.start_bearing_rad:
            return
        track = confirmed[best]
        self.leader_descriptor = track.descriptor
        self._leader_descriptor_count = track.descriptor_count
        self._adopt(track)
        self.people_stats.leader_picked_at_s = t_s

    def _reidentify(self, t_s: float) -> None:
        if self.leader_descriptor is None:
            return
        candidates = [(float(np.linalg.norm(t.descriptor - self.leader_descriptor)), t) for t in self.others
                      if t.hits >= self.people.reid_min_hits and t.descriptor is not None]
        close = [(d, t) for d, t in candidates if d <= self.people.reid_distance]
        if not close:
            return
        _, track = min(close, key=lambda pair: pair[0])
        self._adopt(track)
        self.people_stats.switches.append(t_s)

    # -- queries ---------------------------------------------------------
    def _range_bearing_of(self, state: np.ndarray) -> tuple[float, float]:
        """Range (m) and bearing (rad) from the camera now of a track state's position."""
        odo = self.odometry
        fwd, left = self.camera.relative(odo.x, odo.y, odo.yaw, float(state[0]), float(state[1]))
        return float(math.hypot(fwd, left)), float(math.atan2(left, fwd))

    def others_ahead(self, t_s: float, ahead_s: float = 0.0) -> list[tuple[float, float]]:
        """``(forward, left)`` from the camera of every other person detected just now, predicted to ``t_s``.

        ``ahead_s`` moves each on along their tracked velocity (the car's pose stays the current one), m.
        """
        odo, out = self.odometry, []
        for track in self.others:
            if t_s - track.t_last > 3 * self.sensors.latency_s + 0.2:
                continue
            x, _ = self._predicted_at(track.kf, track.t_filter, t_s)
            out.append(self.camera.relative(odo.x, odo.y, odo.yaw, float(x[0] + ahead_s * x[2]),
                                            float(x[1] + ahead_s * x[3])))
        return out

    def hidden(self, t_s: float) -> bool:
        """Whether the leader's predicted position lies behind a nearer tracked person (seen from the camera)."""
        if self.kf is None:
            return False
        leader_range, leader_bearing = self._range_bearing_of(self.predicted(t_s)[0])
        for f2, l2 in self.others_ahead(t_s):
            r2 = math.hypot(f2, l2)
            if r2 >= leader_range or r2 <= 0:
                continue
            width = math.atan2(self.people.occluder_half_width_m, r2)
            gap = abs(math.remainder(math.atan2(l2, f2) - leader_bearing, 2 * math.pi))
            if gap <= width:
                return True
        return False
