"""The safety filter under a follower in simulation: the TTC brake fed the world's own detector.

:class:`EpisodeSafety` gives :class:`followers.safety.ttc.TTCBrake` every
person the simulated detector sees this step (the world's detections, the
same draws a detector follower gets, with the detector's latency; whatever
the follower declares) and the odometry's speed, and returns the command to
execute.  It never reads the follower: a DNN follower without a tracker gets
the same brake.  ``safety="none"`` runs nothing: such episodes are the
follower alone, as before the filter existed.
"""

from __future__ import annotations

import math
from typing import Any

from followers.safety.ttc import ACTIONS, REASONS, TTCBrake, TTCSettings
from vehicle_model.actuators import Command
from vehicle_model.errors import ConfigError
from vehicle_model.sensors import Sensor

#: The safety filters an episode, a sweep or a benchmark can run under the follower.
SAFETY_MODES = ("none", "ttc")


class EpisodeSafety:
    """The TTC brake of one episode."""

    mode = "ttc"

    def __init__(self, settings: TTCSettings | None = None) -> None:
        self.brake = TTCBrake(settings, None)

    def reset(self, world: Any) -> None:
        """A new episode in ``world`` (its actuators' brake)."""
        self.brake = TTCBrake(self.brake.settings, world.config.actuators)

    def __call__(self, world: Any, command: Command) -> tuple[Command, dict[str, Any]]:
        """The command to execute now, and this step's row of the trajectory's safety arrays."""
        seen = world.observe((Sensor.DETECTOR,))
        executed, why = self.brake(seen.t_s, seen.odometry.speed_mps, seen.detections, command,
                                   seen.odometry.yaw_rate_radps)
        return executed, {"action": 0 if why is None else ACTIONS.index(why.action),
                          "reason": 0 if why is None else REASONS.index(why.reason),
                          "ttc_s": math.nan if why is None else why.ttc_s,
                          "throttle": executed.throttle, "estop": executed.emergency_stop}


def make_safety(mode: str) -> EpisodeSafety | None:
    """The filter of ``mode`` (None for ``none``).

    Raises
    ------
    ConfigError
        For an unknown mode, naming the known ones.
    """
    if mode not in SAFETY_MODES:
        raise ConfigError(f"unknown safety mode {mode!r} (known: {', '.join(SAFETY_MODES)})")
    return EpisodeSafety() if mode == "ttc" else None
