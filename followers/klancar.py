"""``klancar-v1``: platoon following on a fitted leader path with a Kanayama-type law.

Klancar, Matko & Blazic, "Wheeled mobile robots control in a linear
platoon", J. Intell. Robot. Syst. 54, 2009 (the paper's ref. [laser]): the
follower estimates the leader's path from its recent positions, takes as its
reference the pose on that path a safety distance behind the leader, with
the reference's speed and yaw rate from the path's derivatives as
feed-forward, and tracks it with the law of Kanayama et al. (ICRA 1990):
``v = v_r cos e_th + k_x e_x``,
``omega = omega_r + v_r (k_y e_y + k_th sin e_th)``,
with the errors in the follower's frame.

Here the path is a least-squares polynomial fit, per coordinate and in
time, of the tracker's estimates over the last ``window_s``; the reference
lies ``target_gap`` plus the rear-axle-to-camera distance behind the
pedestrian along the fitted path, so the camera keeps the target gap.
Departures: the leader's positions come from the stereo track rather than a
laser range finder; when the pedestrian stands or the fit lacks points, the
reference is the point on the line of sight at the gap, with zero speed;
``v_r`` in the bracket of the yaw-rate law is floored at ``min_ref_speed_mps``
so that the follower still turns toward a standing pedestrian; the yaw rate
becomes steering through the kinematic bicycle with a low-speed guard.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from followers.classical import UnicycleLawFollower, UnicycleLawSettings
from followers.contract import FollowerSettings
from followers.tracking import TargetView
from followers.tunables import Tunable
from vehicle_model.geometry import wrap_angle
from vehicle_model.sensors import Observation
from vehicle_model.validation import require_positive

#: Shortest stretch of path history worth fitting, s.
MIN_FIT_SPAN_S = 0.5


@dataclass(frozen=True)
class Reference:
    """A reference pose for the rear axle: position (m), heading (rad), speed (m/s), yaw rate (rad/s)."""

    x: float
    y: float
    heading: float
    speed: float
    yaw_rate: float


def reference_on_path(times: np.ndarray, xs: np.ndarray, ys: np.ndarray, now: float, distance_m: float,
                      degree: int = 2, step_s: float = 0.02) -> Reference | None:
    """The pose ``distance_m`` behind the newest point along a polynomial fit of the path.

    The pose's heading and curvature are the fitted path's there; its speed is
    the leader's mean speed over that last stretch, since a point a fixed arc
    length behind the leader moves along the path as fast as the leader does.

    Parameters
    ----------
    times, xs, ys
        Path samples, oldest first (s, m, m).
    now
        Time of the newest point, s.
    distance_m
        Arc length back along the fitted path, m.
    degree
        Degree of the least-squares polynomials ``x(t)`` and ``y(t)``.
    step_s
        Time step of the arc-length search, s.

    Returns
    -------
    Reference or None
        ``None`` when there are too few distinct samples, they span less than
        :data:`MIN_FIT_SPAN_S`, or the fitted path is shorter
        than ``distance_m`` within the sampled time span.
    """
    if len(np.unique(times)) < degree + 2 or times[-1] - times[0] < MIN_FIT_SPAN_S:
        return None
    t0 = times[0]
    px, py = np.polyfit(times - t0, xs, degree), np.polyfit(times - t0, ys, degree)
    grid = np.arange(now - t0, 0.0, -step_s)
    if len(grid) < 2:
        return None
    pts = np.stack([np.polyval(px, grid), np.polyval(py, grid)], axis=1)
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
    if arc[-1] < distance_m:
        return None
    i = int(np.searchsorted(arc, distance_m))
    t = grid[i]
    dx, dy = np.polyval(np.polyder(px), t), np.polyval(np.polyder(py), t)
    ddx, ddy = np.polyval(np.polyder(px, 2), t), np.polyval(np.polyder(py, 2), t)
    curvature = float((dx * ddy - dy * ddx) / max(dx * dx + dy * dy, 1e-6) ** 1.5)
    # a point a fixed arc length behind the leader moves along the path at the leader's speed;
    # the mean speed over the last distance_m is the robust estimate of it (a polynomial's
    # derivative at the end of its window is not)
    speed = float(arc[i]) / max(now - t0 - t, 1e-6)
    return Reference(float(pts[i, 0]), float(pts[i, 1]), math.atan2(dy, dx), speed, speed * curvature)


@dataclass(frozen=True)
class KlancarSettings(UnicycleLawSettings):
    """Tunables of ``klancar``.

    Attributes
    ----------
    window_s
        Length of path history fitted, s.
    degree
        Polynomial degree of the fit.
    k_x, k_y, k_theta
        Kanayama gains: 1/s, 1/m^2, 1/m.
    min_ref_speed_mps
        Floor of ``v_r`` in the yaw-rate law, m/s.
    """

    TUNABLES: ClassVar[dict[str, Tunable]] = {
        "k_x": Tunable(0.2, 5.0, log=True),
        "k_y": Tunable(0.5, 15.0, log=True),
        "k_theta": Tunable(0.5, 10.0, log=True),
        "window_s": Tunable(1.0, 5.0),
        "min_gap_m": Tunable(0.6, 1.2),
    }

    window_s: float = 3.0
    degree: int = 2
    k_x: float = 1.0
    k_y: float = 4.0
    k_theta: float = 3.0
    min_ref_speed_mps: float = 0.5

    def __post_init__(self) -> None:
        super().__post_init__()
        require_positive(self, "window_s", "degree", "k_x", "k_y", "k_theta", "min_ref_speed_mps")


class KlancarFollower(UnicycleLawFollower):
    """Reference on the fitted leader path, Kanayama tracking law.

    Tunables: :class:`KlancarSettings`.
    """

    settings_type: ClassVar[type[FollowerSettings]] = KlancarSettings
    settings: KlancarSettings

    def reference(self, t_s: float, target: TargetView) -> Reference:
        """The rear axle's reference pose now."""
        path = self.tracker.path()
        recent = path[path[:, 0] >= t_s - self.settings.window_s]
        times = np.append(recent[:, 0], t_s)
        xs, ys = np.append(recent[:, 1], target.position[0]), np.append(recent[:, 2], target.position[1])
        distance = self.target_gap_m + self.axle_to_camera_m
        ref = reference_on_path(times, xs, ys, t_s, distance, self.settings.degree)
        if ref is not None:
            return ref
        rear = self.rear_axle()
        los = target.position - rear
        heading = math.atan2(los[1], los[0])
        point = target.position - distance * np.array([math.cos(heading), math.sin(heading)])
        return Reference(float(point[0]), float(point[1]), heading, 0.0, 0.0)

    def _unicycle(self, obs: Observation, target: TargetView) -> tuple[float, float]:
        ref = self.reference(obs.t_s, target)
        rear, yaw = self.rear_axle(), self.tracker.odometry.yaw
        dx, dy = ref.x - rear[0], ref.y - rear[1]
        e_x = math.cos(yaw) * dx + math.sin(yaw) * dy
        e_y = -math.sin(yaw) * dx + math.cos(yaw) * dy
        e_th = wrap_angle(ref.heading - yaw)
        s = self.settings
        v = ref.speed * math.cos(e_th) + s.k_x * e_x
        omega = ref.yaw_rate + max(ref.speed, s.min_ref_speed_mps) * (s.k_y * e_y + s.k_theta * math.sin(e_th))
        return v, omega
