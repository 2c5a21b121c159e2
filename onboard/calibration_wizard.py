"""The steps of ``ftl calibrate``: find a car's servo and ESC pulses with the wheels up, answer by answer.

Each step holds a pulse on the board (:class:`~onboard.calibration_bench.CalibrationBench`)
and asks the operator; an answer is ``+N`` / ``-N`` (step the pulse, us), a
pulse in us, ``ok`` (or an empty line) to keep it, or ``q`` to stop.  An
answer that is not one of these, or a pulse the calibration mode refuses, is
said so and asked again.  The steps: the wheels are up; the ESC arms at
neutral (held ``arming_s``, longer if the operator says it did not); the
steering centre, full left, full right; the wheels turn forward just above
neutral; the full-throttle pulse (typed in: it is never driven here).  The
result is a :class:`~onboard.calibration.Calibration` with every other field
kept from the old one; nothing is written here (the caller saves it
atomically, so ``q``, an end of input or a crash leave the old file whole).
"""

from __future__ import annotations

import dataclasses
import re
import time
from typing import Callable

from onboard import protocol
from onboard.calibration import Calibration
from onboard.calibration_bench import CalibrationBench
from vehicle_model.errors import ConfigError, FtlError

Ask = Callable[[str], str]
Say = Callable[[str], None]
#: The ESC is given at most this long at neutral to arm, s.
MAX_ARMING_S = 5.0
#: Above neutral by this much, the wheels should turn slowly forward, us.
CREEP_US = 80


class CalibrationAborted(FtlError):
    """The operator stopped the calibration (``q``, a "no" where going on is unsafe, or the end of input)."""


def _answer(ask: Ask, prompt: str) -> str:
    try:
        return ask(prompt).strip()
    except EOFError:
        raise CalibrationAborted("calibration stopped: the input ended; the old calibration is unchanged") from None


def yes(ask: Ask, say: Say, question: str) -> bool:
    """A yes/no question, asked until answered (``q`` stops)."""
    while True:
        text = _answer(ask, f"{question} [yes/no/q] ").lower()
        if text in ("y", "yes"):
            return True
        if text in ("n", "no"):
            return False
        if text == "q":
            raise CalibrationAborted("calibration stopped by the operator; the old calibration is unchanged")
        say(f"not understood: {text!r} (answer yes, no or q)")


def adjust(ask: Ask, say: Say, bench: CalibrationBench, what: str, start_us: int, *, channel: str) -> int:
    """Step one channel's pulse until the operator keeps it; the kept pulse, us."""
    lo, hi = protocol.CAL_PULSE_RANGE_US
    if channel == "throttle":
        hi = min(hi, protocol.CAL_THROTTLE_MAX_US)
    pulse, last_good = start_us, None
    while True:
        steering, throttle = (pulse, bench.throttle_us) if channel == "steering" else (bench.steering_us, pulse)
        try:
            bench.set(steering, throttle)
        except ConfigError as err:
            say(f"refused: {err}")
            pulse = min(max(pulse, lo), hi) if last_good is None else last_good
            continue
        last_good = pulse
        applied = bench.applied()[0 if channel == "steering" else 1]
        text = _answer(ask, f"{what}: {pulse} us (the board applies {applied} us) -- +N/-N/pulse/ok/q: ").lower()
        if text in ("", "ok"):
            return pulse
        if text == "q":
            raise CalibrationAborted("calibration stopped by the operator; the old calibration is unchanged")
        if re.fullmatch(r"[+-]\d+", text):
            pulse += int(text)
        elif re.fullmatch(r"\d+", text):
            pulse = int(text)
        else:
            say(f"not understood: {text!r} (give +N or -N to step, a pulse in us, ok to keep it, or q)")


def run_wizard(bench: CalibrationBench, old: Calibration, ask: Ask, say: Say,
               sleep: Callable[[float], None] = time.sleep) -> Calibration:
    """Every step, in order; the new calibration.

    Raises
    ------
    CalibrationAborted
        When the operator stops, the input ends, or the car is unsafe to go on with (wheels not up, the ESC
        not arming, the wheels turning backwards).
    ConfigError
        If the pulses found do not make a valid calibration (e.g. full lock equal to centre).
    """
    ready = bench.link.ready
    if not yes(ask, say, "Are the driven wheels off the ground (the car on a stand)?"):
        raise CalibrationAborted("calibrate with the wheels up only; the old calibration is unchanged")
    neutral = ready.throttle_neutral_us
    bench.set(ready.steer_neutral_us, neutral)
    arming_s = old.arming_s
    while True:
        say(f"holding the ESC at neutral ({neutral} us) for {arming_s:g} s ...")
        sleep(arming_s)
        if yes(ask, say, "Did the ESC arm (its beep or LED)?"):
            break
        if arming_s >= MAX_ARMING_S:
            raise CalibrationAborted(f"the ESC did not arm at {neutral} us within {MAX_ARMING_S:g} s: check its "
                                     "power and its neutral (the firmware's FTL_THROTTLE_NEUTRAL_US)")
        arming_s = min(arming_s + 1.0, MAX_ARMING_S)
    centre = adjust(ask, say, bench, "steering centre (wheels straight)", old.steering_center_us,
                    channel="steering")
    left = adjust(ask, say, bench, "full left lock", old.steering_left_us, channel="steering")
    right = adjust(ask, say, bench, "full right lock", old.steering_right_us, channel="steering")
    bench.set(centre, neutral)
    creep = adjust(ask, say, bench, "throttle just above neutral (the wheels turn slowly)", neutral + CREEP_US,
                   channel="throttle")
    forward = yes(ask, say, f"At {creep} us, do the wheels turn forward?")
    bench.set(centre, neutral)
    if not forward:
        raise CalibrationAborted("the ESC turns the wheels backwards above neutral: set its direction (or swap two "
                                 "motor wires) and calibrate again; the old calibration is unchanged")
    while True:
        text = _answer(ask, "full-throttle pulse from the ESC's manual, us (not driven here) "
                            f"[{old.throttle_full_us}]: ")
        if text == "q":
            raise CalibrationAborted("calibration stopped by the operator; the old calibration is unchanged")
        if text == "" or re.fullmatch(r"\d+", text):
            full = int(text) if text else old.throttle_full_us
            if full > creep:
                break
            say(f"full throttle must lie above the creep pulse {creep} us, got {full}")
        else:
            say(f"not understood: {text!r} (a pulse in us, or an empty line for {old.throttle_full_us})")
    return dataclasses.replace(old, steering_center_us=centre, steering_left_us=left, steering_right_us=right,
                               throttle_neutral_us=neutral, throttle_full_us=full,
                               throttle_brake_us=ready.throttle_brake_us, arming_s=arming_s)
