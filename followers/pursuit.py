"""``pursuit-kf-v1``: Kalman-tracked pure pursuit with LQR distance keeping.

Steering is pure pursuit (Coulter, "Implementation of the Pure Pursuit Path
Tracking Algorithm", CMU-RI-TR-92-01, 1992) from the rear axle toward the
point where a circle of look-ahead radius ``L_d = max(L_min, k v)`` meets the
pedestrian's recent path (as the tracker estimated it), so the car follows
where the pedestrian walked rather than cutting corners toward where the
pedestrian is; when the path never comes within ``L_d`` the pedestrian
itself is the aim point.  This aim point lies on the stretch of path behind
the pedestrian; steering at the point exactly the target gap behind it
instead would put the aim under the camera whenever the gap is right, too
close to steer toward smoothly, so keeping the gap is left to the LQR loop.

Distance keeping is an LQR design made with python-control on the
longitudinal error dynamics of the camera-to-pedestrian gap
``e = gap - target``: state ``[integral of e, e, de/dt]``, input the car's
acceleration, ``d^2e/dt^2 = a_pedestrian - a``, with the pedestrian's
acceleration a disturbance.  The acceleration becomes throttle through the
ESC's inverse.  The car never reverses, and below ``min_gap_m`` it lets go of
the throttle so the ESC brakes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import control
import numpy as np

from followers.classical import ClassicalFollower, ClassicalSettings, steering_rc_for_curvature
from followers.contract import FollowerSettings
from followers.pure_pursuit import path_aim_point
from followers.tracking import TargetView
from followers.tunables import Tunable
from vehicle_model.actuators import Command, throttle_for_acceleration
from vehicle_model.sensors import Observation
from vehicle_model.validation import require_positive


def gap_lqr_gains(integral_weight: float, gap_weight: float, rate_weight: float,
                  accel_weight: float) -> tuple[np.ndarray, np.ndarray]:
    """LQR gains of the gap error dynamics and the closed-loop poles.

    State ``x = [integral e, e, de/dt]``, input the acceleration ``a`` with
    ``d(de/dt)/dt = -a``; cost ``x' diag(weights) x + accel_weight a^2``.

    Returns
    -------
    tuple
        ``K`` of shape (3,) such that ``a = -K x``, and the closed-loop poles.
    """
    a = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]])
    b = np.array([[0.0], [0.0], [-1.0]])
    k, _, poles = control.lqr(a, b, np.diag([integral_weight, gap_weight, rate_weight]), [[accel_weight]])
    return np.asarray(k).ravel(), np.asarray(poles)


@dataclass(frozen=True)
class PursuitSettings(ClassicalSettings):
    """Tunables of ``pursuit-kf``.

    Attributes
    ----------
    lookahead_min_m
        Smallest look-ahead distance, m.
    lookahead_gain_s
        Look-ahead per unit speed, s.
    min_gap_m
        Gap below which the car brakes, m.
    integral_weight, gap_weight, rate_weight, accel_weight
        LQR weights on the integral of the gap error, the error, its rate,
        and the acceleration.
    max_integral_m_s
        Anti-windup bound on the integral of the gap error, m s.
    """

    TUNABLES: ClassVar[dict[str, Tunable]] = {
        "lookahead_min_m": Tunable(0.5, 2.5),
        "lookahead_gain_s": Tunable(0.1, 1.5),
        "integral_weight": Tunable(0.0, 1.0),
        "gap_weight": Tunable(1.0, 30.0, log=True),
        "rate_weight": Tunable(0.3, 10.0, log=True),
        "accel_weight": Tunable(0.2, 5.0, log=True),
    }

    lookahead_min_m: float = 1.0
    lookahead_gain_s: float = 0.6
    min_gap_m: float = 0.8
    integral_weight: float = 0.2
    gap_weight: float = 8.0
    rate_weight: float = 2.0
    accel_weight: float = 1.0
    max_integral_m_s: float = 2.0

    def __post_init__(self) -> None:
        super().__post_init__()
        require_positive(self, "lookahead_min_m", "lookahead_gain_s", "min_gap_m", "max_integral_m_s")


class PursuitFollower(ClassicalFollower):
    """Pure pursuit on the tracked path, LQR on the gap (tunables: :class:`PursuitSettings`)."""

    settings_type: ClassVar[type[FollowerSettings]] = PursuitSettings
    settings: PursuitSettings

    def __init__(self, settings: PursuitSettings | None = None, **kwargs: Any) -> None:
        super().__init__(settings, **kwargs)
        s = self.settings
        self.gains, self.closed_loop_poles = gap_lqr_gains(s.integral_weight, s.gap_weight, s.rate_weight,
                                                           s.accel_weight)
        self._reset_law()

    def _reset_law(self) -> None:
        self._integral = 0.0

    def aim_point(self, target: TargetView, rear: np.ndarray, lookahead: float) -> np.ndarray:
        """Where the look-ahead circle around ``rear`` meets the tracked path (newest side)."""
        return path_aim_point(np.vstack([self.tracker.path()[:, 1:], target.position[None, :]]), rear, lookahead)

    def _follow(self, obs: Observation, target: TargetView) -> Command:
        speed, heading, rear = max(obs.odometry.speed_mps, 0.0), self.heading(), self.rear_axle()
        lookahead = max(self.settings.lookahead_min_m, self.settings.lookahead_gain_s * speed)
        aim = self.aim_point(target, rear, lookahead) - rear
        ahead = float(aim @ heading)
        side = float(heading[0] * aim[1] - heading[1] * aim[0])
        if ahead <= 0:
            steering = math.copysign(100.0, side)
        else:
            steering = steering_rc_for_curvature(2.0 * side / float(aim @ aim), self.vehicle.wheelbase_m, self)

        gap_error = target.range_m - self.target_gap_m
        gap_rate = self.gap_rate(target, speed)
        self._integral = min(max(self._integral + gap_error * self.control_period_s, -self.settings.max_integral_m_s),
                             self.settings.max_integral_m_s)
        accel = -float(self.gains @ np.array([self._integral, gap_error, gap_rate]))
        if target.range_m < self.settings.min_gap_m:
            return Command(steering, 0.0)
        return Command(steering, throttle_for_acceleration(accel, speed, self.actuators))
