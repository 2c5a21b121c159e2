"""``expert-v3``: a privileged demonstrator that keeps the leader in view first, and never drives into anyone.

``expert-v2`` steers along the leader's path and turns to the leader only
once the camera bearing passes half a radian; on a tight turn, a U-turn or
a slalom that is too late, the leader leaves the view and the episode
fails, and it does not know other people are there.  ``expert-v3`` reads
the same true state, others included, and drives by three rules in order:

1. **Keep the leader in view** (bearing first): it asks for the yaw rate
   that holds the camera's line of sight to the leader -- the line of
   sight's own rate (the leader's velocity relative to the camera, across
   the line, over the range) plus ``bearing_gain_per_s`` times the bearing
   -- turned into a steering angle through the kinematic bicycle at the
   car's speed (full lock where it cannot turn that fast).  With the leader
   beside or behind the car it turns on full lock at ``turn_speed_mps``.
2. **Never drive into anyone**: every person (the leader and the others) in
   the car's swept corridor ahead caps its speed to what ``brake_margin`` of
   the ESC's brake stops ``clearance_m`` short of them, and inside that it
   brakes; it never reverses, so a leader stepping back toward the car is
   met standing.
3. **Hold the gap**: a PD law on the camera-to-leader gap and its rate
   within those caps (``expert-v2``'s), turned into throttle through the
   ESC's inverse, at most ``max_overspeed_mps`` faster than the leader.

No reaction delay and no hand noise, as ``expert-v2``: its commands are
labels for a learner.  It knows who the leader is (the simulator's
``truth.pedestrian``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, cast

from followers.contract import BaseFollower, FollowerSettings
from followers.expert import braking_speed_mps, line_of_sight_rate_mps
from vehicle_model.actuators import (
    Command,
    rc_from_steering_angle,
    saturate,
    throttle_for_acceleration,
    throttle_for_speed,
)
from vehicle_model.pedestrian import APPEARANCES
from vehicle_model.sensors import Observation, Sensor, Truth
from vehicle_model.validation import require_positive

#: The body radius it assumes for everyone: the largest of the registered appearances, m.
BODY_RADIUS_M = max(a.body_radius_m for a in APPEARANCES.values())


@dataclass(frozen=True)
class ExpertV3Settings(FollowerSettings):
    """Tunables of ``expert-v3``.

    Attributes
    ----------
    bearing_gain_per_s
        Yaw rate asked per radian of camera bearing to the leader, (rad/s)/rad.
    min_turn_speed_mps
        Speed below which the yaw rate asked is turned into curvature as if
        the car moved this fast (a standing car steers toward the leader), m/s.
    turn_around_bearing_rad
        Beyond this bearing from the rear axle (beside or behind the car) it
        turns on full lock at ``turn_speed_mps``, rad.
    turn_speed_mps
        Speed of that turn, m/s.
    gap_gain_per_s2
        Acceleration per metre of gap error, (m/s^2)/m.
    gap_rate_gain_per_s
        Acceleration per m/s of gap rate (opening positive), (m/s^2)/(m/s).
    min_gap_m
        Below this camera-to-leader distance it brakes, m.
    clearance_m
        Room it keeps in front of the car's bumper to anyone in its corridor, m.
    corridor_margin_m
        Half-width added to the car's half-width and a person's radius to make
        the corridor a person counts in, m.
    corridor_length_m
        How far ahead of the bumper the corridor reaches, m.
    brake_margin
        Share of the ESC's brake deceleration it counts on when capping the
        speed to what it can still stop in the room left.
    max_speed_mps
        Highest speed it asks for, m/s.
    max_accel_mps2
        Largest acceleration it asks for, m/s^2.
    max_overspeed_mps
        It never goes faster than the leader by more than this, m/s.
    rolling_time_s
        Time in which it reaches the speed a turn asked of it needs (a car
        yaws only while it rolls: the yaw rate asked times the full-lock
        radius, at most ``turn_speed_mps``), s.
    """

    bearing_gain_per_s: float = 3.0
    min_turn_speed_mps: float = 0.4
    turn_around_bearing_rad: float = 1.3
    turn_speed_mps: float = 1.2
    gap_gain_per_s2: float = 1.0
    gap_rate_gain_per_s: float = 1.6
    min_gap_m: float = 1.0
    clearance_m: float = 0.15
    corridor_margin_m: float = 0.15
    corridor_length_m: float = 3.0
    brake_margin: float = 0.35
    max_speed_mps: float = 3.0
    max_accel_mps2: float = 1.0
    max_overspeed_mps: float = 0.8
    rolling_time_s: float = 0.5

    def __post_init__(self) -> None:
        super().__post_init__()
        require_positive(self, "bearing_gain_per_s", "min_turn_speed_mps", "turn_around_bearing_rad",
                         "turn_speed_mps", "gap_gain_per_s2", "gap_rate_gain_per_s", "min_gap_m", "clearance_m",
                         "corridor_margin_m", "corridor_length_m", "brake_margin", "max_speed_mps",
                         "max_accel_mps2", "max_overspeed_mps", "rolling_time_s")


class ExpertV3Follower(BaseFollower):
    """Bearing-first privileged demonstrator that yields to everyone (tunables: :class:`ExpertV3Settings`)."""

    settings_type: ClassVar[type[FollowerSettings]] = ExpertV3Settings
    settings: ExpertV3Settings
    sensors: ClassVar[frozenset[Sensor]] = frozenset({Sensor.ODOMETRY, Sensor.PRIVILEGED_TRUTH})
    modes: ClassVar[tuple[str, ...]] = ("track", "turn", "yield", "stop")

    def _act(self, obs: Observation) -> Command:
        s = self.settings
        truth = cast(Truth, obs.truth)  # act() checked it is there
        ped, car = truth.pedestrian, truth.vehicle
        if not ped.present:
            self.mode = "stop"
            return Command(0.0, 0.0)
        c, si = math.cos(car.yaw), math.sin(car.yaw)
        speed = max(car.speed, 0.0)
        cam_fwd, cam_left = self.camera.relative(car.x, car.y, car.yaw, ped.x, ped.y)
        gap, bearing = self.camera.range_bearing(cam_fwd, cam_left)
        lr = self.vehicle.cog_to_rear_m
        rear_x, rear_y = car.x - lr * c, car.y - lr * si
        dx, dy = ped.x - rear_x, ped.y - rear_y
        room, their_speed = self._room_ahead(truth)
        if abs(math.atan2(-si * dx + c * dy, c * dx + si * dy)) > s.turn_around_bearing_rad:
            self.mode = "turn"
            moving = gap >= s.min_gap_m and room > s.clearance_m
            throttle = throttle_for_speed(s.turn_speed_mps, self.actuators) if moving else 0.0
            return Command(math.copysign(100.0, -si * dx + c * dy), throttle)
        steering, yaw_rate = self._steering(ped, car, cam_fwd, cam_left, gap, bearing, speed)
        # a car turns only while it rolls: the speed at which full lock gives the yaw rate asked
        turn_radius = self.vehicle.wheelbase_m / math.tan(self.actuators.max_steer_rad)
        rolling = min(abs(yaw_rate) * turn_radius, s.turn_speed_mps)

        gap_rate = line_of_sight_rate_mps(ped, car.yaw, speed, cam_fwd, cam_left, gap)
        # closing on whoever is in the corridor: at most what the brake stops in the room left over
        stop_cap = their_speed + braking_speed_mps(room - s.clearance_m, s.brake_margin, self.actuators)
        closing_cap = braking_speed_mps(gap - s.min_gap_m, s.brake_margin, self.actuators)
        self.mode = "yield" if speed >= stop_cap or room < s.clearance_m else "track"
        if (gap < s.min_gap_m or -gap_rate > closing_cap or self.mode == "yield"
                or speed > min(s.max_speed_mps, ped.speed + s.max_overspeed_mps)):
            return saturate(Command(steering, 0.0))
        accel = s.gap_gain_per_s2 * (gap - self.target_gap_m) + s.gap_rate_gain_per_s * gap_rate
        if speed < rolling:  # the gap alone would let it stand while the leader walks out of the view
            accel = max(accel, (rolling - speed) / s.rolling_time_s)
        accel = min(accel, s.max_accel_mps2)
        return saturate(Command(steering, throttle_for_acceleration(accel, speed, self.actuators)))

    def _steering(self, ped, car, cam_fwd: float, cam_left: float, gap: float, bearing: float,
                  speed: float) -> tuple[float, float]:
        """RC steering that holds the line of sight (its rate plus a correction of the bearing), and that yaw rate."""
        s = self.settings
        # the leader's velocity relative to the camera (the car moving forward), across the line of sight
        rel_fwd = ped.speed * math.cos(ped.heading - car.yaw) - speed
        rel_left = ped.speed * math.sin(ped.heading - car.yaw)
        los_rate = (rel_left * cam_fwd - rel_fwd * cam_left) / max(gap * gap, 1e-6)
        yaw_rate = los_rate + s.bearing_gain_per_s * bearing
        curvature = yaw_rate / max(speed, s.min_turn_speed_mps)
        return rc_from_steering_angle(math.atan(self.vehicle.wheelbase_m * curvature), self.actuators), yaw_rate

    def _room_ahead(self, truth: Truth) -> tuple[float, float]:
        """The nearest other person in the corridor ahead: room from the front bumper, m, and their speed away, m/s.

        ``(inf, 0)`` when nobody is there; the speed away is their velocity along the car's heading, never
        counted below zero (someone walking toward the car is met as if standing).
        """
        s, car = self.settings, truth.vehicle
        c, si = math.cos(car.yaw), math.sin(car.yaw)
        half_length, half_width = self.vehicle.length_m / 2.0, self.vehicle.width_m / 2.0
        room, away = math.inf, 0.0
        for person in truth.others:  # the leader's gap is the closing-speed cap's
            if not person.present:
                continue
            dx, dy = person.x - car.x, person.y - car.y
            along, across = c * dx + si * dy, -si * dx + c * dy
            ahead = along - half_length - BODY_RADIUS_M
            if abs(across) < half_width + BODY_RADIUS_M + s.corridor_margin_m and -BODY_RADIUS_M < ahead \
                    < s.corridor_length_m and max(ahead, 0.0) < room:
                room = max(ahead, 0.0)
                away = max(person.speed * math.cos(person.heading - car.yaw), 0.0)
        return room, away
