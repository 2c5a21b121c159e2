"""The board in its calibration mode, wheels up: pulses held and re-sent at the loop's rate (``ftl calibrate``).

The board applies calibration pulses only after an ARM with the calibrate
flag and only within 1000-2000 us, the throttle capped at its neutral +
150 us (the firmware enforces it; :meth:`CalibrationBench.set` refuses the
same values first, naming them).  A thread re-sends the held pulses at 15 Hz
so the board's 250 ms failsafe never fires while the operator thinks; a
session that dies stops the frames and the board neutralises on its own.
Closing sends neutral without the flag: the board leaves calibration
(DISARMED) and drives again only after a new ARM.
"""

from __future__ import annotations

import threading
import time

from onboard import protocol
from onboard.link import SerialLink
from vehicle_model.errors import ConfigError, LinkError

RATE_HZ = 15.0


def check_calibration_pulses(steering_us: int, throttle_us: int) -> None:
    """Refuse pulses the board's calibration mode would reject.

    Raises
    ------
    ConfigError
        Naming the pulse and the range it must lie in.
    """
    lo, hi = protocol.CAL_PULSE_RANGE_US
    if not lo <= steering_us <= hi:
        raise ConfigError(f"steering pulse {steering_us} us is outside {lo}-{hi} us")
    cap = min(hi, protocol.CAL_THROTTLE_MAX_US)
    if not lo <= throttle_us <= cap:
        raise ConfigError(f"throttle pulse {throttle_us} us is outside {lo}-{cap} us (capped while the wheels are "
                          "up)")


class CalibrationBench:
    """Holds the board in calibration mode at the given pulses.

    Parameters
    ----------
    link
        The board's link (its READY gives the board's own neutral pulses).
    timeout_s
        How long to wait for the board's telemetry to confirm calibration mode, s.

    Raises
    ------
    LinkError
        If the board does not confirm calibration mode.
    """

    def __init__(self, link: SerialLink, timeout_s: float = 2.0) -> None:
        self.link = link
        self.steering_us, self.throttle_us = link.ready.steer_neutral_us, link.ready.throttle_neutral_us
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self.error: str | None = None
        self._thread = threading.Thread(target=self._loop, daemon=True, name="calibration-bench")
        self._thread.start()
        deadline = time.monotonic() + timeout_s
        while self.link.board_state != "calibrate":
            if time.monotonic() > deadline or self.error:
                self.close()
                raise LinkError(f"{link.port}: the board did not enter calibration mode within {timeout_s:g} s "
                                f"(it reports {link.board_state}; firmware older than protocol 3?)")
            time.sleep(0.02)

    def _loop(self) -> None:
        period = 1.0 / RATE_HZ
        next_at = time.monotonic()
        while not self._stop.is_set():
            with self._lock:
                steering, throttle = self.steering_us, self.throttle_us
            flags = protocol.FLAG_CALIBRATE
            if self.link.board_state != "calibrate":
                flags |= protocol.FLAG_ARM  # until telemetry confirms the mode (and after a failsafe: never here)
            try:
                self.link.send_pulses(steering, throttle, flags)
                self.link.poll()
            except LinkError as err:
                self.error = str(err)
                return
            next_at += period
            self._stop.wait(max(0.0, next_at - time.monotonic()))

    def set(self, steering_us: int, throttle_us: int) -> None:
        """Hold these pulses from now on (refused, naming the pulse, if the calibration mode would refuse them)."""
        check_calibration_pulses(steering_us, throttle_us)
        with self._lock:
            self.steering_us, self.throttle_us = steering_us, throttle_us

    def applied(self, timeout_s: float = 1.0) -> tuple[int, int]:
        """The pulses the board's telemetry says it applies, us (once they are the held ones, or at ``timeout_s``)."""
        deadline = time.monotonic() + timeout_s
        while True:
            t = self.link.telemetry
            held = (self.steering_us, self.throttle_us)
            if t is not None and ((t.steering_us, t.throttle_us) == held or time.monotonic() > deadline):
                return t.steering_us, t.throttle_us
            time.sleep(0.02)

    def close(self) -> None:
        """Neutral without the calibrate flag (the board leaves calibration, DISARMED), then stop sending."""
        self._stop.set()
        self._thread.join(timeout=2.0)
        try:
            self.link.send_pulses(self.link.ready.steer_neutral_us, self.link.ready.throttle_neutral_us, 0)
        except LinkError:
            pass  # the board's failsafe neutralises it anyway
