"""The car's calibration: pulse widths, the ESC's arming, the output's slew limits, the wheel encoder.

This is the one place where the paper's RC units meet pulse widths.  A
vehicle's calibration is a YAML file of the :class:`Calibration` fields
(``examples/car-calibration.yaml``); an unknown key or a pulse width outside
the board's accepted range is refused by name.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path

from onboard import protocol
from vehicle_model.actuators import STEERING_RANGE_RC, THROTTLE_RANGE_RC, Command
from vehicle_model.errors import ConfigError
from vehicle_model.params import ActuatorParams
from vehicle_model.schema import read_yaml
from vehicle_model.validation import replace_strict, require_non_negative, require_positive

#: Pulse widths the firmware accepts (its FTL_PULSE_MIN_US / FTL_PULSE_MAX_US), us.
PULSE_RANGE_US = (900, 2100)


def servo_slew_rc_per_s(params: ActuatorParams) -> float:
    """The steering servo's slew rate in RC units per second (its rate limit over its full travel)."""
    return params.servo_rate_radps / params.max_steer_rad * STEERING_RANGE_RC[1]


@dataclass(frozen=True)
class Calibration:
    """Pulse widths and rates of one car.

    Attributes
    ----------
    steering_center_us, steering_left_us, steering_right_us
        Servo pulse at RC steering 0, +100 (full left) and -100, us.
    throttle_neutral_us
        ESC pulse at RC throttle 0 (the ESC brakes at neutral), us.
    throttle_full_us
        ESC pulse at RC throttle 100, us.
    throttle_brake_us
        ESC pulse of an emergency stop (its hardest brake), us.
    arming_s
        Neutral throttle held after the board is ready, so the ESC arms, s.
    steering_slew_rc_per_s
        Largest change of the steering sent, RC/s (default: the servo's own rate).
    throttle_rise_rc_per_s, throttle_fall_rc_per_s
        Largest increase and decrease of the throttle sent, RC/s (an
        emergency stop is never slew-limited).
    encoder_m_per_edge
        Distance the car travels per rising edge of its wheel encoder, m
        (wheel circumference / edges per wheel turn); None: no encoder
        fitted (the followers' odometry is then the camera source's, zero on
        a real camera).  The default is the reference car's (docs/onboard.md).
    """

    steering_center_us: int = 1500
    steering_left_us: int = 2000
    steering_right_us: int = 1000
    throttle_neutral_us: int = 1500
    throttle_full_us: int = 2000
    throttle_brake_us: int = 1000
    arming_s: float = 1.0
    steering_slew_rc_per_s: float = field(default_factory=lambda: servo_slew_rc_per_s(ActuatorParams()))
    throttle_rise_rc_per_s: float = 300.0
    throttle_fall_rc_per_s: float = 600.0
    encoder_m_per_edge: float | None = 0.02

    def __post_init__(self) -> None:
        lo, hi = PULSE_RANGE_US
        for name in ("steering_center_us", "steering_left_us", "steering_right_us", "throttle_neutral_us",
                     "throttle_full_us", "throttle_brake_us"):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or not lo <= value <= hi:
                raise ConfigError(f"calibration: {name} = {value!r} is not a pulse width in [{lo}, {hi}] us")
        if self.throttle_full_us == self.throttle_neutral_us or self.steering_left_us == self.steering_right_us:
            raise ConfigError("calibration: the full-throttle and full-lock pulses must differ from neutral")
        require_non_negative(self, "arming_s")
        require_positive(self, "steering_slew_rc_per_s", "throttle_rise_rc_per_s", "throttle_fall_rc_per_s")
        edge = self.encoder_m_per_edge
        if edge is not None and (isinstance(edge, bool) or not isinstance(edge, (int, float)) or not edge > 0
                                 or not math.isfinite(edge)):
            raise ConfigError(f"calibration: encoder_m_per_edge = {edge!r} is not a positive distance in m "
                              "(null: no encoder fitted)")

    # -- RC -> pulses ----------------------------------------------------
    def steering_us(self, steering_rc: float) -> int:
        """Servo pulse for an RC steering in [-100, 100], us."""
        rc = min(max(steering_rc, STEERING_RANGE_RC[0]), STEERING_RANGE_RC[1]) / STEERING_RANGE_RC[1]
        end = self.steering_left_us if rc >= 0 else self.steering_right_us
        return int(round(self.steering_center_us + abs(rc) * (end - self.steering_center_us)))

    def throttle_us(self, throttle_rc: float) -> int:
        """ESC pulse for an RC throttle in [0, 100], us."""
        rc = min(max(throttle_rc, THROTTLE_RANGE_RC[0]), THROTTLE_RANGE_RC[1]) / THROTTLE_RANGE_RC[1]
        return int(round(self.throttle_neutral_us + rc * (self.throttle_full_us - self.throttle_neutral_us)))

    def pulses(self, command: Command) -> tuple[int, int, int]:
        """Steering and throttle pulses (us) and protocol flags of a command."""
        if command.emergency_stop:
            return self.steering_center_us, self.throttle_brake_us, protocol.FLAG_ESTOP
        return self.steering_us(command.steering), self.throttle_us(command.throttle), 0

    # -- pulses -> RC (the simulated car's servo and ESC) ----------------
    def command(self, steering_us: int, throttle_us: int, board_state: int) -> Command:
        """The command a servo and ESC make of applied pulses (the inverse of :meth:`pulses`)."""
        if board_state == protocol.STATE_ESTOP or throttle_us == self.throttle_brake_us:
            return Command(0.0, 0.0, True)
        end = self.steering_left_us if (steering_us - self.steering_center_us) * (
            self.steering_left_us - self.steering_center_us) >= 0 else self.steering_right_us
        steering = abs(steering_us - self.steering_center_us) / abs(end - self.steering_center_us)
        sign = 1.0 if end == self.steering_left_us else -1.0
        throttle = (throttle_us - self.throttle_neutral_us) / (self.throttle_full_us - self.throttle_neutral_us)
        return Command(sign * min(steering, 1.0) * STEERING_RANGE_RC[1],
                       min(max(throttle, 0.0), 1.0) * THROTTLE_RANGE_RC[1])

    def check_board(self, ready: protocol.Ready, where: str) -> None:
        """Refuse a board whose own safe pulses differ from this calibration's.

        Raises
        ------
        ConfigError
            Naming the mismatching pulse and ``where`` (the port).
        """
        for name, board, ours in (("steering neutral", ready.steer_neutral_us, self.steering_center_us),
                                  ("throttle neutral", ready.throttle_neutral_us, self.throttle_neutral_us),
                                  ("throttle brake", ready.throttle_brake_us, self.throttle_brake_us)):
            if board != ours:
                raise ConfigError(f"{where}: the board's {name} pulse is {board} us but the calibration says "
                                  f"{ours} us (rebuild the firmware or fix the calibration)")
        require_protocol(ready, where)


def require_protocol(ready: protocol.Ready, where: str) -> None:
    """Refuse a board of another protocol version.

    Raises
    ------
    ConfigError
        Naming both versions and ``where`` (the port).
    """
    if ready.version != protocol.PROTOCOL_VERSION:
        raise ConfigError(f"{where}: the board speaks protocol {ready.version}, this host {protocol.PROTOCOL_VERSION}")


def calibration_yaml(calibration: Calibration, header: str = "") -> str:
    """A calibration as the YAML :func:`load_calibration` reads (every field, in the class's order)."""
    import yaml

    lines = [f"# {line}".rstrip() for line in header.splitlines()]
    body = yaml.safe_dump(dataclasses.asdict(calibration), sort_keys=False, default_flow_style=False)
    return "\n".join(lines + [body])


def save_calibration(path: str | Path, calibration: Calibration, header: str = "") -> Path:
    """Write ``calibration`` to ``path`` atomically (a crash leaves the old file whole), checked by reading it back.

    Raises
    ------
    ConfigError
        If what would be written does not read back as ``calibration`` (nothing is replaced then).
    """
    from vehicle_model.atomic import atomic_write_text
    from vehicle_model.schema import parse_yaml

    text = calibration_yaml(calibration, header)
    again = replace_strict(Calibration(), parse_yaml(text) or {}, str(path))
    if again != calibration:
        raise ConfigError(f"{path}: the calibration does not read back as written; nothing was replaced")
    return atomic_write_text(path, text)


def load_calibration(path: str | Path | None) -> Calibration:
    """A calibration file (YAML), or the defaults for None.

    Raises
    ------
    ConfigError
        For a missing or unreadable file, an unknown key, or a bad value.
    """
    if path is None:
        return Calibration()
    data = read_yaml(path, "calibration file")
    return replace_strict(Calibration(), data or {}, str(path))
