"""``l-psi-v1``: separation-bearing (l-psi) formation control mapped to a car.

Desai, Ostrowski & Kumar, "Modeling and control of formations of
nonholonomic mobile robots", IEEE T-RA 17(6), 2001, and Das et al., "A
vision-based formation control framework", IEEE T-RA 18(5), 2002: a
follower controls the separation ``l`` between the leader and a point a
distance ``d`` ahead of its own axle, and the bearing ``psi`` of that point
in the leader's frame, by input-output linearisation so that
``dl/dt = a1 (l_d - l)`` and ``dpsi/dt = a2 (psi_d - psi)``.

With ``beta = theta_F - theta_L - psi`` the law solved here is
``v = A cos beta + B sin beta`` and ``omega = (B cos beta - A sin beta) / d``,
where ``A = a1 (l_d - l) + v_L cos psi`` and
``B = l (omega_L + a2 (psi_d - psi)) - v_L sin psi`` (the authors' form,
written in the leader-to-follower bearing).

Departures from the source: the unicycle's axle is the car's rear axle and
``d`` reaches the camera mount, so ``l`` is the camera-to-pedestrian gap;
the leader's state is the Kalman track (heading from its velocity, the line
of sight when it walks slower than ``heading_speed_mps``, yaw rate taken as
zero by the constant-velocity model); the yaw rate becomes steering through
the kinematic bicycle with a low-speed guard, and the speed never goes
below zero.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from followers.classical import UnicycleLawFollower, UnicycleLawSettings
from followers.contract import FollowerSettings
from followers.tracking import TargetView
from followers.tunables import Tunable
from vehicle_model.geometry import wrap_angle
from vehicle_model.sensors import Observation
from vehicle_model.validation import require_positive


@dataclass(frozen=True)
class LPsiSettings(UnicycleLawSettings):
    """Tunables of ``l-psi``.

    Attributes
    ----------
    separation_gain_per_s, bearing_gain_per_s
        ``a1`` and ``a2``, 1/s.
    desired_bearing_rad
        ``psi_d``: pi is directly behind the pedestrian.
    heading_speed_mps
        Below this walking speed the pedestrian's heading is taken from the
        line of sight, m/s.
    """

    TUNABLES: ClassVar[dict[str, Tunable]] = {
        "separation_gain_per_s": Tunable(0.2, 3.0, log=True),
        "bearing_gain_per_s": Tunable(0.2, 3.0, log=True),
        "heading_speed_mps": Tunable(0.05, 1.0),
        "min_gap_m": Tunable(0.6, 1.2),
    }

    separation_gain_per_s: float = 0.8
    bearing_gain_per_s: float = 0.8
    desired_bearing_rad: float = math.pi
    heading_speed_mps: float = 0.3

    def __post_init__(self) -> None:
        super().__post_init__()
        require_positive(self, "separation_gain_per_s", "bearing_gain_per_s", "heading_speed_mps")


class LPsiFollower(UnicycleLawFollower):
    """Separation-bearing control with the follower straight behind the pedestrian.

    Tunables: :class:`LPsiSettings`.
    """

    settings_type: ClassVar[type[FollowerSettings]] = LPsiSettings
    settings: LPsiSettings

    def unicycle_command(self, target: TargetView) -> tuple[float, float]:
        """``(v, omega)`` of the l-psi law for the current track, m/s and rad/s."""
        odo = self.tracker.odometry
        mx, my = self.camera.mount_position(odo.x, odo.y, odo.yaw)
        dx, dy = mx - target.position[0], my - target.position[1]
        separation, direction = math.hypot(dx, dy), math.atan2(dy, dx)
        v_leader = target.speed_mps
        if v_leader >= self.settings.heading_speed_mps:
            theta_leader = math.atan2(target.velocity[1], target.velocity[0])
        else:
            theta_leader = direction + math.pi  # as if walking straight away from the car
        psi = wrap_angle(direction - theta_leader)
        beta = wrap_angle(odo.yaw - direction)
        a = self.settings.separation_gain_per_s * (self.target_gap_m - separation) + v_leader * math.cos(psi)
        b = (separation * self.settings.bearing_gain_per_s * wrap_angle(self.settings.desired_bearing_rad - psi)
             - v_leader * math.sin(psi))
        v = a * math.cos(beta) + b * math.sin(beta)
        omega = (b * math.cos(beta) - a * math.sin(beta)) / self.axle_to_camera_m
        return v, omega

    def _unicycle(self, obs: Observation, target: TargetView) -> tuple[float, float]:
        return self.unicycle_command(target)
