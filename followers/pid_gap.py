"""``pid-gap-v1``: a PID distance keeper with proportional bearing steering.

In the spirit of Baarath et al. 2017 ("Kinect-based person following",
the paper's ref. [Kinect]): their robot kept a 1 m distance to the person
with a distance-error controller and turned in proportion to the person's
angle in the depth image.  Here the same two loops run on the Kalman track
of the stereo detections: throttle (RC) is a PID of the gap error with
conditional-integration anti-windup, steering (RC) is proportional to the
bearing.  Departures: the measurements come from the tracker rather than
raw depth pixels, the derivative is the tracker's range rate rather than a
differenced measurement, there is no model of the person's motion in the
law itself (no feed-forward of the walking speed: the integral supplies it),
and the gap grows with speed by a 0.3 s time headway (1 m at rest, as in
the source): without it, at 1 m and walking pace, the car cannot stop in the
room it has when the pedestrian halts, and it hit the pedestrian in 4 of 40
measured episodes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from followers.classical import ClassicalFollower, ClassicalSettings
from followers.contract import FollowerSettings
from followers.tracking import TargetView
from followers.tunables import Tunable
from vehicle_model.actuators import Command
from vehicle_model.sensors import Observation
from vehicle_model.validation import require_non_negative, require_positive


@dataclass(frozen=True)
class PidGapSettings(ClassicalSettings):
    """Tunables of ``pid-gap``.

    Attributes
    ----------
    kp_rc_per_m, ki_rc_per_m_s, kd_rc_s_per_m
        PID gains from the gap error (m) to throttle (RC).
    bearing_gain_rc_per_rad
        Steering per radian of bearing, RC/rad.
    min_gap_m
        Gap below which the car brakes, m.
    max_throttle_rc
        Throttle ceiling, RC (45 gives about 1.8 m/s: a walking-pace robot).
    headway_s
        Time headway added to the gap at speed, s: the gap kept is
        ``target_gap_m + headway_s * v``.
    """

    TUNABLES: ClassVar[dict[str, Tunable]] = {
        "kp_rc_per_m": Tunable(5.0, 80.0, log=True),
        "ki_rc_per_m_s": Tunable(0.0, 20.0),
        "kd_rc_s_per_m": Tunable(0.0, 80.0),
        "bearing_gain_rc_per_rad": Tunable(40.0, 400.0, log=True),
        "headway_s": Tunable(0.0, 1.0),
        "max_throttle_rc": Tunable(20.0, 70.0),
    }

    kp_rc_per_m: float = 30.0
    ki_rc_per_m_s: float = 6.0
    kd_rc_s_per_m: float = 30.0
    bearing_gain_rc_per_rad: float = 160.0
    min_gap_m: float = 0.8
    max_throttle_rc: float = 45.0
    headway_s: float = 0.3

    def __post_init__(self) -> None:
        super().__post_init__()
        require_non_negative(self, "kp_rc_per_m", "ki_rc_per_m_s", "kd_rc_s_per_m", "headway_s")
        require_positive(self, "bearing_gain_rc_per_rad", "min_gap_m", "max_throttle_rc")


class PidGapFollower(ClassicalFollower):
    """PID on the gap, P on the bearing.

    Tunables: :class:`PidGapSettings`; the registered version keeps a 1 m
    gap, as in Baarath et al.
    """

    settings_type: ClassVar[type[FollowerSettings]] = PidGapSettings
    settings: PidGapSettings

    def __init__(self, settings: PidGapSettings | None = None, **kwargs: Any) -> None:
        super().__init__(settings, **kwargs)
        self._reset_law()

    def _reset_law(self) -> None:
        self._integral = 0.0

    def _follow(self, obs: Observation, target: TargetView) -> Command:
        steering = self.settings.bearing_gain_rc_per_rad * target.bearing_rad
        if target.range_m < self.settings.min_gap_m:
            return Command(steering, 0.0)
        speed = max(obs.odometry.speed_mps, 0.0)
        error = target.range_m - (self.target_gap_m + self.settings.headway_s * speed)
        rate = self.gap_rate(target, speed)
        s = self.settings
        unclipped = s.kp_rc_per_m * error + s.ki_rc_per_m_s * self._integral + s.kd_rc_s_per_m * rate
        # conditional integration: do not wind up against a saturated throttle
        ceiling = self.settings.max_throttle_rc
        if 0.0 < unclipped < ceiling or (unclipped <= 0.0 < error) or (unclipped >= ceiling and error < 0.0):
            self._integral += error * self.control_period_s
        return Command(steering, min(unclipped, ceiling))
