"""``expert-v1``: the privileged driver that stands in for the paper's human RC driver.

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

from followers.contract import BaseFollower, FollowerSettings
from vehicle_model.actuators import Command, rc_from_steering_angle, saturate, throttle_for_speed
from vehicle_model.sensors import Observation, Sensor, Truth
from vehicle_model.validation import require_non_negative, require_positive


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
