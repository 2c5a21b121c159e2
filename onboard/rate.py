"""A fixed-rate loop on absolute monotonic deadlines (openpilot's ``Ratekeeper``).

Tick ``k`` is due at ``start + k * period``; the deadlines never drift with
the time the work takes.  A tick whose work runs past the next deadline
skips to the first deadline still ahead (never a burst of catch-up ticks)
and counts every deadline it skipped as missed.
"""

from __future__ import annotations

import math

from onboard.aggregates import Series
from onboard.clock import MONOTONIC, Clock


class Ratekeeper:
    """Sleeps until each tick's deadline and keeps score.

    Parameters
    ----------
    rate_hz
        Ticks per second, Hz.
    clock
        The clock it reads and sleeps on (default: the monotonic clock).

    Attributes
    ----------
    k
        The current tick (0 before the first wait).
    deadline_misses
        Deadlines skipped because a tick ran over.
    jitter_s
        Lateness of the wake-ups after their deadlines, s (streaming quantiles, bounded memory).
    """

    def __init__(self, rate_hz: float, clock: Clock = MONOTONIC) -> None:
        self.clock = clock
        self.period_s = 1.0 / rate_hz
        self.start = clock.now()
        self.k = 0
        self.deadline_misses = 0
        self.jitter_s = Series()

    def deadline(self, k: int) -> float:
        """Monotonic time tick ``k`` is due, s."""
        return self.start + k * self.period_s

    def wait(self) -> int:
        """Sleep until the next tick's deadline; the tick number (later ticks are skipped after an overrun)."""
        target = self.k + 1
        now = self.clock.now()
        if now > self.deadline(target):
            # overrun: the next deadline still ahead, counting those passed
            ahead = math.floor((now - self.start) / self.period_s) + 1
            self.deadline_misses += ahead - target
            target = ahead
        delay = self.deadline(target) - self.clock.now()
        if delay > 0:
            self.clock.sleep(delay)
        self.jitter_s.add(max(self.clock.now() - self.deadline(target), 0.0))
        self.k = target
        return target
