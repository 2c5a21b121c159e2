"""The paper's supervisory loop over the MCN's verdict and the RN's commands (plain Python, no torch).

Each control step (DESIGN.md, "Control loop"):

- MCN says the pedestrian is in view -> ``track``: the RN drives.
- MCN says not in view and ``|RN steering| > steering_threshold_rc`` ->
  ``rn-search``: still follow the RN (its LSTM remembers where the
  pedestrian left) -- for at most ``rn_search_max_s`` after the MCN last saw
  the pedestrian.  The paper gives no limit; ours exists because the RN sees
  only the last 5 frames (0.33 s at 15 Hz): once they are all empty its
  output no longer remembers anything, and on an empty scene the RN trained
  on the paper's laps steers hard (out of view always meant "beside the
  car" in its data), which without a limit would search forever and never
  reach the sweep or the stop.
- otherwise -> ``sweep``: a continuous circle, ``sweep_steering_rc`` toward
  the side of the last steering command, at ``sweep_throttle_rc``.
- after ``sweep_timeout_s`` of sweeping without the MCN seeing the pedestrian
  -> ``stop``: emergency stop, held until the MCN sees the pedestrian again.

The sweep clock counts sweeping time since the pedestrian was last in view,
so bouncing between ``rn-search`` and ``sweep`` does not restart it.  The
throttle sent is the moving average of the last ``throttle_window`` throttle
values the modes asked for (the paper's 10 frames); the stop clears it.

Departure (``brake_below_rc``, off by default and in ``dnn-hierarchy-v1``):
an RN throttle below it is a request to brake, and the average would delay
it by up to ``throttle_window`` frames (0.67 s at 15 Hz, about 1.7 m at
2.6 m/s).  With it set, such a request is sent at once as 0 RC (the ESC
brakes) and the window is cleared, so driving resumes from fresh frames.

Departure (``hold_after_brake_s``, off by default and in ``dnn-hierarchy-v1``;
needs ``brake_below_rc``): a pedestrian the MCN loses while the RN is
braking is most likely right in front of the car, below the camera's view;
sweeping would drive into them.  The car then holds its brake (mode
``hold``) for up to ``hold_after_brake_s`` after the MCN last saw the
pedestrian, and searches as usual after that.
"""

from __future__ import annotations

import collections
import math
from dataclasses import dataclass

from vehicle_model.actuators import Command
from vehicle_model.errors import ConfigError
from vehicle_model.validation import require_in_range, require_non_negative, require_positive

MODES = ("track", "rn-search", "sweep", "stop", "hold")


@dataclass(frozen=True)
class SupervisorParams:
    """Thresholds and the sweep manoeuvre.

    Attributes
    ----------
    steering_threshold_rc
        Above this |RN steering| a lost pedestrian is followed on the RN, RC units.
    sweep_steering_rc
        Steering of the sweep circle, RC units (its sign is the last steering's).
    sweep_throttle_rc
        Throttle of the sweep circle, RC units.
    sweep_timeout_s
        Sweeping time before the emergency stop, s (10: the paper's).
    rn_search_max_s
        Longest time after the MCN last saw the pedestrian that the RN may
        still steer the search, s (ours; see the module docstring).
    throttle_window
        Frames of the throttle moving average (10: the paper's).
    brake_below_rc
        An RN throttle below this bypasses the average and brakes at once,
        RC units (None: the paper's average for every frame).
    hold_after_brake_s
        Longest brake hold after the MCN lost the pedestrian while the RN was
        braking, s (None: no hold, the paper's).
    """

    steering_threshold_rc: float = 30.0
    sweep_steering_rc: float = 100.0
    sweep_throttle_rc: float = 14.0
    sweep_timeout_s: float = 10.0
    throttle_window: int = 10
    rn_search_max_s: float = 1.0
    brake_below_rc: float | None = None
    hold_after_brake_s: float | None = None

    def __post_init__(self) -> None:
        require_in_range(self, "steering_threshold_rc", 0.0, 100.0)
        require_in_range(self, "sweep_steering_rc", 0.0, 100.0)
        require_in_range(self, "sweep_throttle_rc", 0.0, 100.0)
        require_positive(self, "sweep_timeout_s", "throttle_window")
        require_non_negative(self, "rn_search_max_s")
        if self.brake_below_rc is not None:
            require_in_range(self, "brake_below_rc", 0.0, 100.0)
        if self.hold_after_brake_s is not None:
            require_non_negative(self, "hold_after_brake_s")
            if self.brake_below_rc is None:
                raise ConfigError("SupervisorParams.hold_after_brake_s needs brake_below_rc (what counts as braking)")


class Supervisor:
    """Turns (MCN in view?, RN steering, RN throttle) into a command and a mode, step by step."""

    def __init__(self, params: SupervisorParams | None = None) -> None:
        self.params = params or SupervisorParams()
        self.reset()

    def reset(self) -> None:
        """Start an episode: tracking, no sweep time, an empty throttle window."""
        self.mode = MODES[0]
        self.sweep_time_s = 0.0
        self.unseen_s = 0.0
        self.last_direction = 1.0
        self.braking = False
        self._throttle: collections.deque[float] = collections.deque(maxlen=self.params.throttle_window)

    def step(self, in_view: bool, rn_steering: float, rn_throttle: float, dt_s: float) -> Command:
        """The command for one control period of length ``dt_s`` s."""
        p = self.params
        if in_view:
            self.sweep_time_s = self.unseen_s = 0.0
            self.mode = "track"
            self.braking = p.brake_below_rc is not None and rn_throttle < p.brake_below_rc
        elif self.mode == "stop":
            pass
        elif self.braking and p.hold_after_brake_s is not None and self.unseen_s < p.hold_after_brake_s:
            self.mode = "hold"
            self.unseen_s += dt_s
        elif abs(rn_steering) > p.steering_threshold_rc and self.unseen_s < p.rn_search_max_s:
            self.mode = "rn-search"
            self.unseen_s += dt_s
        elif self.sweep_time_s >= p.sweep_timeout_s:
            self.mode = "stop"
        else:
            self.mode = "sweep"
            self.sweep_time_s += dt_s
            self.unseen_s += dt_s
        if self.mode == "stop":
            self._throttle.clear()
            return Command(0.0, 0.0, emergency_stop=True)
        if self.mode == "hold":
            self._throttle.clear()
            return Command(rn_steering, 0.0)
        if self.mode == "sweep":
            steering, throttle = math.copysign(p.sweep_steering_rc, self.last_direction), p.sweep_throttle_rc
        else:
            steering, throttle = rn_steering, rn_throttle
        if steering != 0.0:
            self.last_direction = math.copysign(1.0, steering)
        if p.brake_below_rc is not None and self.mode != "sweep" and throttle < p.brake_below_rc:
            self._throttle.clear()
            return Command(steering, 0.0)
        self._throttle.append(throttle)
        return Command(steering, sum(self._throttle) / len(self._throttle))
