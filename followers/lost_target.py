"""The one lost-target policy of every classical follower.

When the tracker declares the pedestrian lost the follower keeps driving on
the tracker's forecast for a moment (``forecast``), then turns toward the
side where the pedestrian was last seen at walking pace (``search``) -- unless
it was last seen closer than ``near_range_m`` and well inside the field of
view, where it is most likely right in front of the bumper below the stereo
camera's minimum depth, and the car holds still instead -- and after
``timeout_s`` without reacquisition (10 s, the paper's figure) comes to a
controlled emergency stop (``stop``).  A detection that re-establishes the
track returns it to ``track`` from any of these.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from vehicle_model.actuators import Command, throttle_for_speed
from vehicle_model.params import ActuatorParams
from vehicle_model.validation import require_in_range, require_non_negative, require_positive

MODES = ("track", "forecast", "search", "stop")


@dataclass(frozen=True)
class LostTargetParams:
    """Timing and manoeuvre of the lost-target policy.

    Attributes
    ----------
    forecast_s
        Time the follower keeps following the forecast after the loss, s.
    timeout_s
        Time from the loss to the emergency stop, s.
    search_speed_mps
        Speed of the search turn, m/s.
    search_steering_rc
        Steering of the search turn toward the last bearing's side, RC units.
    near_range_m
        A pedestrian lost at a range below this and a bearing within
        ``near_bearing_rad`` is not searched for: the car holds still (brakes)
        until the timeout or reacquisition, m.
    near_bearing_rad
        See ``near_range_m``, rad.
    """

    forecast_s: float = 1.0
    timeout_s: float = 10.0
    search_speed_mps: float = 1.0
    search_steering_rc: float = 100.0
    near_range_m: float = 1.2
    near_bearing_rad: float = 0.4

    def __post_init__(self) -> None:
        require_non_negative(self, "forecast_s", "search_speed_mps", "near_range_m",
                             "near_bearing_rad")
        require_positive(self, "timeout_s")
        require_in_range(self, "search_steering_rc", 0.0, 100.0)


class LostTargetPolicy:
    """Decides the mode from the track state and gives the search and stop commands."""

    def __init__(self, params: LostTargetParams | None = None) -> None:
        self.params = params or LostTargetParams()
        self.reset()

    def reset(self) -> None:
        """Forget any ongoing loss."""
        self.lost_since: float | None = None

    def mode(self, t_s: float, lost: bool, has_track: bool) -> str:
        """``track``, ``forecast``, ``search`` or ``stop`` at time ``t_s``."""
        if not lost:
            self.lost_since = None
            return "track"
        if self.lost_since is None:
            self.lost_since = t_s
        elapsed = t_s - self.lost_since
        if has_track and elapsed < self.params.forecast_s:
            return "forecast"
        return "search" if elapsed < self.params.timeout_s else "stop"

    def command(self, mode: str, last_bearing_rad: float, last_range_m: float,
                actuators: ActuatorParams) -> Command:
        """The command of the ``search`` or ``stop`` mode."""
        if mode == "stop":
            return Command(0.0, 0.0, emergency_stop=True)
        steering = math.copysign(self.params.search_steering_rc, last_bearing_rad if last_bearing_rad else 1.0)
        if last_range_m < self.params.near_range_m and abs(last_bearing_rad) < self.params.near_bearing_rad:
            return Command(steering, 0.0)
        return Command(steering, throttle_for_speed(self.params.search_speed_mps, actuators))
