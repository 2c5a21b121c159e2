"""The time the onboard runtime runs on, injected: the real monotonic clock, or a fake one for tests.

The rate keeper, the runtime (swap phases, watchdog, deadman), the link's
arming and the simulated-board stream read ``clock.now()`` and wait with
``clock.sleep()``; nothing in their logic reads the system's clock itself.
On a :class:`FakeClock` a sleep advances time at once, so ten minutes of
loop logic run in milliseconds and every deadline is exact.
"""

from __future__ import annotations

import time
from typing import Protocol


class Clock(Protocol):
    """Monotonic seconds and a way to wait."""

    def now(self) -> float:
        """Monotonic time, s."""
        ...

    def sleep(self, seconds: float) -> None:
        """Wait ``seconds`` (>= 0)."""
        ...


class MonotonicClock:
    """The machine's monotonic clock (:func:`time.monotonic`, :func:`time.sleep`)."""

    def now(self) -> float:
        """Monotonic time, s."""
        return time.monotonic()

    def sleep(self, seconds: float) -> None:
        """Sleep ``seconds``."""
        if seconds > 0:
            time.sleep(seconds)


class FakeClock:
    """Time that moves only when told to: :meth:`sleep` and :meth:`advance` move it, nothing else does.

    Parameters
    ----------
    start_s
        The time it starts at, s.
    """

    def __init__(self, start_s: float = 1000.0) -> None:
        self.t = float(start_s)

    def now(self) -> float:
        """The fake time, s."""
        return self.t

    def sleep(self, seconds: float) -> None:
        """Move time on by ``seconds`` (a negative wait moves nothing)."""
        self.t += max(0.0, seconds)

    def advance(self, seconds: float) -> None:
        """Move time on by ``seconds`` (work that took that long)."""
        self.sleep(seconds)


#: The clock everything uses unless given another.
MONOTONIC = MonotonicClock()
