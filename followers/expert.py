"""``expert-v1`` and ``expert-v2``: the privileged drivers that stand in for the paper's human RC driver.

It is the one follower allowed to read the simulator's true state
(:attr:`Sensor.PRIVILEGED_TRUTH`), as a human driver watching the pedestrian
would, and it exists to record demonstrations for the learned follower.
It drives like a person with a transmitter: it reacts to what it saw
``reaction_delay_s`` ago, steers by a pure-pursuit reflex toward the
pedestrian with smooth (Ornstein-Uhlenbeck) hand noise, and picks a speed
from the pedestrian's speed plus a gap correction, capped so the brake can
stop the car in the room left, which it turns into throttle through the
ESC's inverse plus a speed correction.  When the pedestrian has left the scene it lets go of the throttle and
the ESC brakes the car to a stop.
"""

from __future__ import annotations

import collections
import math
from dataclasses import dataclass
from typing import Any, ClassVar, cast

import numpy as np

from followers.contract import BaseFollower, FollowerSettings
from followers.pure_pursuit import path_aim_point
from vehicle_model.actuators import (
    Command,
    rc_from_steering_angle,
    saturate,
    throttle_for_acceleration,
    throttle_for_speed,
)
from vehicle_model.params import ActuatorParams
from vehicle_model.pedestrian import PedestrianState
from vehicle_model.sensors import Observation, Sensor, Truth
from vehicle_model.validation import require_non_negative, require_positive


def line_of_sight_rate_mps(ped: PedestrianState, car_yaw: float, speed: float, cam_fwd: float, cam_left: float,
                           gap: float) -> float:
    """How fast the camera-to-pedestrian gap opens (negative: closes), m/s.

    The pedestrian's velocity less the car's (``speed`` along its heading ``car_yaw``, rad), along the
    line of sight to the pedestrian at ``(cam_fwd, cam_left)`` from the camera, ``gap`` m away.
    """
    los_x, los_y = cam_fwd / max(gap, 1e-6), cam_left / max(gap, 1e-6)
    ped_fwd = ped.speed * math.cos(ped.heading - car_yaw)
    ped_left = ped.speed * math.sin(ped.heading - car_yaw)
    return (ped_fwd - speed) * los_x + ped_left * los_y


def braking_speed_mps(room_m: float, brake_margin: float, actuators: ActuatorParams) -> float:
    """The highest speed that ``brake_margin`` of the ESC's brake stops within ``room_m`` (none: 0), m/s."""
    return math.sqrt(2.0 * brake_margin * actuators.brake_decel_mps2 * max(room_m, 0.0))


@dataclass(frozen=True)
class ExpertSettings(FollowerSettings):
    """Tunables of ``expert``.

    Attributes
    ----------
    reaction_delay_s
        Age of the state the driver reacts to, s.
    steering_noise_rc
        Stationary standard deviation of the hand's steering noise, RC units.
    steering_noise_time_s
        Correlation time of that noise, s.
    throttle_noise_rc
        Standard deviation of the throttle noise, RC units.
    gap_gain_per_s
        Speed the driver adds per metre of gap error, (m/s)/m.
    speed_gain_rc_per_mps
        Throttle correction per m/s of speed error, RC/(m/s).
    min_gap_m
        Below this camera-to-pedestrian distance the driver lets go of the throttle, m.
    turn_around_bearing_rad
        Beyond this bearing (pedestrian beside or behind) the driver turns on
        full lock to face the pedestrian again, rad.
    turn_speed_mps
        Speed of that turn, m/s.
    """

    reaction_delay_s: float = 0.2
    steering_noise_rc: float = 4.0
    steering_noise_time_s: float = 0.6
    throttle_noise_rc: float = 1.5
    gap_gain_per_s: float = 0.8
    speed_gain_rc_per_mps: float = 20.0
    min_gap_m: float = 0.9
    turn_around_bearing_rad: float = 1.2
    turn_speed_mps: float = 0.8

    def __post_init__(self) -> None:
        super().__post_init__()
        require_non_negative(self, "reaction_delay_s", "steering_noise_rc", "throttle_noise_rc",
                             "gap_gain_per_s", "speed_gain_rc_per_mps", "min_gap_m")
        require_positive(self, "steering_noise_time_s", "turn_around_bearing_rad", "turn_speed_mps")


class ExpertFollower(BaseFollower):
    """Human-like privileged RC driver (tunables: :class:`ExpertSettings`)."""

    settings_type: ClassVar[type[FollowerSettings]] = ExpertSettings
    settings: ExpertSettings
    sensors: ClassVar[frozenset[Sensor]] = frozenset({Sensor.ODOMETRY, Sensor.PRIVILEGED_TRUTH})
    modes: ClassVar[tuple[str, ...]] = ("track", "stop")

    def __init__(self, settings: ExpertSettings | None = None, **kwargs: Any) -> None:
        super().__init__(settings, **kwargs)
        self._delay_steps = int(round(self.settings.reaction_delay_s * self.control_rate_hz))
        self._reset()

    def _reset(self) -> None:
        self._seen: collections.deque[Truth] = collections.deque(maxlen=self._delay_steps + 1)
        self._hand = 0.0

    def _act(self, obs: Observation) -> Command:
        self._seen.append(cast(Truth, obs.truth))  # act() checked it is there
        truth = self._seen[0]
        dt = self.control_period_s
        decay = math.exp(-dt / self.settings.steering_noise_time_s)
        self._hand = decay * self._hand + self.settings.steering_noise_rc * math.sqrt(1 - decay * decay) \
            * float(self.rng.standard_normal())
        throttle_noise = self.settings.throttle_noise_rc * float(self.rng.standard_normal())
        ped, car = truth.pedestrian, truth.vehicle
        if not ped.present:
            self.mode = "stop"
            return Command(0.0, 0.0)
        self.mode = "track"
        # Pedestrian in the vehicle frame, from the rear axle (pure pursuit's origin).
        lr = self.vehicle.cog_to_rear_m
        rx, ry = car.x - lr * math.cos(car.yaw), car.y - lr * math.sin(car.yaw)
        dx, dy = ped.x - rx, ped.y - ry
        c, s = math.cos(car.yaw), math.sin(car.yaw)
        fwd, left = c * dx + s * dy, -s * dx + c * dy
        lookahead = max(math.hypot(fwd, left), 1e-3)
        curvature = 2.0 * left / (lookahead * lookahead)
        delta = math.atan(self.vehicle.wheelbase_m * curvature)
        steering = rc_from_steering_angle(delta, self.actuators) + self._hand

        cam_fwd, cam_left = self.camera.relative(car.x, car.y, car.yaw, ped.x, ped.y)
        gap, _ = self.camera.range_bearing(cam_fwd, cam_left)
        gap_error = gap - self.target_gap_m
        if abs(math.atan2(left, fwd)) > self.settings.turn_around_bearing_rad:
            # Beside or behind the car: a driver turns on full lock at walking pace to face it.
            return saturate(Command(math.copysign(100.0, left),
                                    throttle_for_speed(self.settings.turn_speed_mps, self.actuators)))
        # Speed wanted: the pedestrian's plus a gap correction, capped so that
        # the ESC's brake can still stop the car before min_gap_m.
        room = max(gap - self.settings.min_gap_m, 0.0)
        v_safe = math.sqrt(2.0 * 0.7 * self.actuators.brake_decel_mps2 * room)
        v_want = min(max(ped.speed + self.settings.gap_gain_per_s * gap_error, 0.0), v_safe)
        if gap < self.settings.min_gap_m or car.speed > v_want + 0.3:
            return saturate(Command(steering, 0.0))
        throttle = (throttle_for_speed(v_want, self.actuators)
                    + self.settings.speed_gain_rc_per_mps * (v_want - car.speed) + throttle_noise)
        return saturate(Command(steering, throttle))


@dataclass(frozen=True)
class ExpertV2Settings(FollowerSettings):
    """Tunables of ``expert-v2``.

    Attributes
    ----------
    lookahead_min_m, lookahead_gain_s
        Pure pursuit's look-ahead ``max(lookahead_min_m, lookahead_gain_s * speed)``, m and s.
    path_spacing_m
        Spacing of the remembered points of the pedestrian's path, m.
    path_points
        Remembered path points.
    view_keep_rad
        Beyond this camera bearing the driver steers at the pedestrian itself
        instead of along the path, so a sharp turn does not take the
        pedestrian out of the camera's view, rad.
    turn_around_bearing_rad
        Beyond this bearing from the rear axle (beside or behind the car) the
        driver turns on full lock at ``turn_speed_mps``, rad.
    turn_speed_mps
        Speed of that turn, m/s.
    gap_gain_per_s2
        Acceleration per metre of gap error, (m/s^2)/m.
    gap_rate_gain_per_s
        Acceleration per m/s of gap rate (opening positive), (m/s^2)/(m/s).
    min_gap_m
        Below this camera-to-pedestrian distance the driver brakes, m.
    brake_margin
        Share of the ESC's brake deceleration the driver counts on when
        capping the closing speed to what it can still stop in the room left.
    max_speed_mps
        Highest speed the driver asks for, m/s.
    max_accel_mps2
        Largest acceleration the driver asks for, m/s^2 (smooth throttle labels).
    max_overspeed_mps
        The driver never goes faster than the pedestrian by more than this, m/s
        (a learner sees the gap, not where the pedestrian will stop).
    """

    lookahead_min_m: float = 1.0
    lookahead_gain_s: float = 0.6
    path_spacing_m: float = 0.15
    path_points: int = 80
    view_keep_rad: float = 0.5
    turn_around_bearing_rad: float = 1.2
    turn_speed_mps: float = 1.8
    gap_gain_per_s2: float = 1.0
    gap_rate_gain_per_s: float = 1.6
    min_gap_m: float = 1.0
    brake_margin: float = 0.35
    max_speed_mps: float = 3.0
    max_accel_mps2: float = 1.0
    max_overspeed_mps: float = 0.8

    def __post_init__(self) -> None:
        super().__post_init__()
        require_positive(self, "lookahead_min_m", "lookahead_gain_s", "path_spacing_m", "path_points",
                         "view_keep_rad", "turn_around_bearing_rad", "turn_speed_mps", "gap_gain_per_s2",
                         "gap_rate_gain_per_s", "min_gap_m", "brake_margin", "max_speed_mps", "max_accel_mps2",
                         "max_overspeed_mps")


class ExpertV2Follower(BaseFollower):
    """A demonstrator made to be imitated (tunables: :class:`ExpertV2Settings`).

    ``expert-v1`` drives like a person: late (0.2 s), noisy, speed-seeking.
    A network that imitates it learns the lateness and cannot tell from its
    frames which speed the driver wanted.  ``expert-v2`` still reads the true
    state, but drives by what the camera shows:

    - **No reaction delay** and no hand noise, so its labels never teach
      lateness; exploration noise for DART-style recordings is injected by
      the recorder on the executed command, never on the label
      (:class:`eval.learning.recorder.Exploration`).
    - **Steering**: pure pursuit (:func:`followers.pure_pursuit.path_aim_point`)
      along the pedestrian's true recent path, switching to the pedestrian
      itself when its camera bearing passes ``view_keep_rad`` (keeps it in view
      through sharp turns), full lock at walking pace when it is beside or
      behind the car.
    - **Throttle**: a PD law on the camera-to-pedestrian gap and its rate
      (quantities a camera sees), capped at ``max_accel_mps2``, turned into
      throttle through the ESC's inverse; the closing speed is capped to what
      ``brake_margin`` of the ESC's brake can stop before ``min_gap_m``, the
      speed to the pedestrian's plus ``max_overspeed_mps``, and below
      ``min_gap_m`` it brakes, so it stops smoothly behind a standing
      pedestrian with room to spare for a learner's lateness.
    """

    settings_type: ClassVar[type[FollowerSettings]] = ExpertV2Settings
    settings: ExpertV2Settings
    sensors: ClassVar[frozenset[Sensor]] = frozenset({Sensor.ODOMETRY, Sensor.PRIVILEGED_TRUTH})
    modes: ClassVar[tuple[str, ...]] = ("track", "turn", "stop")

    def _reset(self) -> None:
        self._path: collections.deque[tuple[float, float]] = collections.deque(maxlen=self.settings.path_points)

    def _remember(self, x: float, y: float) -> None:
        if not self._path or math.hypot(x - self._path[-1][0], y - self._path[-1][1]) >= self.settings.path_spacing_m:
            self._path.append((x, y))

    def _act(self, obs: Observation) -> Command:
        s = self.settings
        truth = cast(Truth, obs.truth)  # act() checked it is there
        ped, car = truth.pedestrian, truth.vehicle
        if not ped.present:
            self.mode = "stop"
            return Command(0.0, 0.0)
        self._remember(ped.x, ped.y)
        lr = self.vehicle.cog_to_rear_m
        rear = np.array([car.x - lr * math.cos(car.yaw), car.y - lr * math.sin(car.yaw)])
        c, si = math.cos(car.yaw), math.sin(car.yaw)
        cam_fwd, cam_left = self.camera.relative(car.x, car.y, car.yaw, ped.x, ped.y)
        gap, cam_bearing = self.camera.range_bearing(cam_fwd, cam_left)
        to_ped = np.array([ped.x, ped.y]) - rear
        side = -si * to_ped[0] + c * to_ped[1]
        if abs(math.atan2(side, c * to_ped[0] + si * to_ped[1])) > s.turn_around_bearing_rad:
            self.mode = "turn"
            # turn to face the pedestrian, but never drive while it is within min_gap_m of the camera
            throttle = throttle_for_speed(s.turn_speed_mps, self.actuators) if gap >= s.min_gap_m else 0.0
            return Command(math.copysign(100.0, side), throttle)
        self.mode = "track"
        speed = max(car.speed, 0.0)
        if abs(cam_bearing) > s.view_keep_rad:
            aim = to_ped
        else:
            lookahead = max(s.lookahead_min_m, s.lookahead_gain_s * speed)
            aim = path_aim_point(np.array(self._path), rear, lookahead) - rear
        ahead, side = c * aim[0] + si * aim[1], -si * aim[0] + c * aim[1]
        curvature = 2.0 * side / max(ahead * ahead + side * side, 1e-6)
        steering = rc_from_steering_angle(math.atan(self.vehicle.wheelbase_m * curvature), self.actuators)

        # Gap rate: the pedestrian's velocity minus the car's, along the line of sight.
        gap_rate = line_of_sight_rate_mps(ped, car.yaw, speed, cam_fwd, cam_left, gap)
        closing_cap = braking_speed_mps(gap - s.min_gap_m, s.brake_margin, self.actuators)
        if gap < s.min_gap_m or -gap_rate > closing_cap or speed > min(s.max_speed_mps,
                                                                        ped.speed + s.max_overspeed_mps):
            return saturate(Command(steering, 0.0))
        accel = min(s.gap_gain_per_s2 * (gap - self.target_gap_m) + s.gap_rate_gain_per_s * gap_rate,
                    s.max_accel_mps2)
        return saturate(Command(steering, throttle_for_acceleration(accel, speed, self.actuators)))
