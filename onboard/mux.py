"""The safety layer between followers and the link: a priority mux with timeouts, and the output's shaping.

The mux follows F1TENTH's ``ackermann_mux``: inputs ranked e-stop > teleop
> follower, each valid only while fresher than its timeout; with no valid
input the output is neutral steering and zero throttle (the ESC brakes).  A
latched e-stop wins over everything until released.  After the mux a slew
limiter holds every tick-to-tick change within the servo's and ESC's rates,
so neither a swap nor a teleop take-over jumps the command; an e-stop is
passed through unshaped.
"""

from __future__ import annotations

from dataclasses import dataclass

from onboard.calibration import Calibration
from vehicle_model.actuators import Command

NEUTRAL = Command(0.0, 0.0)
ESTOP = Command(0.0, 0.0, True)


@dataclass(frozen=True)
class MuxInput:
    """One ranked input: its name, priority (higher wins) and timeout, s."""

    name: str
    priority: int
    timeout_s: float


#: The follower's timeout is 3 ticks at 15 Hz (0.2 s), as is teleop's.
DEFAULT_INPUTS = (MuxInput("teleop", 20, 0.2), MuxInput("follower", 10, 0.2))


class CommandMux:
    """Picks the command to send from ranked, timed inputs and a latched e-stop."""

    def __init__(self, inputs: tuple[MuxInput, ...] = DEFAULT_INPUTS) -> None:
        self.inputs = sorted(inputs, key=lambda i: -i.priority)
        self._latest: dict[str, tuple[Command, float]] = {}
        self.estop_cause: str | None = None

    def set(self, name: str, command: Command, t_s: float) -> None:
        """A new command from input ``name`` at monotonic time ``t_s``."""
        self._latest[name] = (command, t_s)

    def clear(self, name: str) -> None:
        """Forget input ``name``'s last command."""
        self._latest.pop(name, None)

    def estop(self, cause: str) -> None:
        """Latch the e-stop (the first cause is kept)."""
        if self.estop_cause is None:
            self.estop_cause = cause

    def release(self) -> None:
        """Release a latched e-stop."""
        self.estop_cause = None

    def output(self, now_s: float) -> tuple[Command, str]:
        """The command to send now and the input it came from (``estop``, an input's name, or ``none``)."""
        if self.estop_cause is not None:
            return ESTOP, "estop"
        for spec in self.inputs:
            latest = self._latest.get(spec.name)
            if latest is not None and now_s - latest[1] <= spec.timeout_s:
                return latest[0], spec.name
        return NEUTRAL, "none"


class SlewLimiter:
    """Limits the change of steering and throttle per tick to the calibration's rates."""

    def __init__(self, calibration: Calibration, period_s: float) -> None:
        self.steer_step = calibration.steering_slew_rc_per_s * period_s
        self.rise_step = calibration.throttle_rise_rc_per_s * period_s
        self.fall_step = calibration.throttle_fall_rc_per_s * period_s
        self.last = NEUTRAL

    def __call__(self, command: Command) -> Command:
        """The shaped command (an e-stop passes unshaped and resets the limiter to rest)."""
        if command.emergency_stop:
            self.last = NEUTRAL
            return command
        last = self.last
        steering = min(max(command.steering, last.steering - self.steer_step), last.steering + self.steer_step)
        throttle = min(max(command.throttle, last.throttle - self.fall_step), last.throttle + self.rise_step)
        self.last = Command(steering, throttle)
        return self.last
