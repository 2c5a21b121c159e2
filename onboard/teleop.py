"""The operator's side of ``ftl teleop``: the claim, the heartbeat, key commands that decay, arming on request.

:class:`TeleopSession` claims the car (``ctl/operator``: a second client is
refused while the first one's heartbeat is fresh), then a thread sends the
heartbeat and, while a key's command is live, teleop at ``rate_hz``; another
polls ``ctl/status`` for what the screen shows.  Terminals send no key-release
events, only a key's presses and its auto-repeats: :class:`KeyCommand` holds a
key's command for ``HOLD_S`` after its last event and ramps it to zero by
``DECAY_S``; then teleop stops being sent and the car's mux hands back to the
follower 0.2 s later, unless the session is ``manual``: then teleop (zero
without a key) is sent all the time and the follower never drives.  Closing
the session sends an e-stop (cause ``deadman: teleop closed``) and leaves;
losing it (a killed terminal) stops the heartbeat, and the car's deadman
trips ``deadman_s`` later.  The board is re-armed only by
:meth:`TeleopSession.arm` (an operator's key), and the session reports it
armed only once the car's status, from the board's telemetry, says it runs.
"""

from __future__ import annotations

import os
import secrets
import socket
import threading
import time
from dataclasses import dataclass, field
from typing import Any

from onboard.control import DEFAULT_ENDPOINT, ControlClient
from vehicle_model.actuators import STEERING_RANGE_RC, THROTTLE_RANGE_RC
from vehicle_model.errors import ConfigError, FtlError

#: A key's command is held this long after its last key event, s ...
HOLD_S = 0.15
#: ... and is zero this long after it, s.
DECAY_S = 0.3


@dataclass
class KeyCommand:
    """Steering and throttle from key events, each decaying to zero within ``DECAY_S`` of its last event (RC)."""

    steering: float = 0.0
    throttle: float = 0.0
    steering_at: float = -1e9
    throttle_at: float = -1e9

    @staticmethod
    def _decayed(value: float, since_s: float) -> float:
        if since_s <= HOLD_S:
            return value
        return value * max(0.0, (DECAY_S - since_s) / (DECAY_S - HOLD_S))

    def steer(self, steering_rc: float, now_s: float) -> None:
        """A steering key's event (press or auto-repeat)."""
        lo, hi = STEERING_RANGE_RC
        self.steering, self.steering_at = min(max(steering_rc, lo), hi), now_s

    def drive(self, throttle_rc: float, now_s: float) -> None:
        """A throttle key's event (0: the stop key)."""
        lo, hi = THROTTLE_RANGE_RC
        self.throttle, self.throttle_at = min(max(throttle_rc, lo), hi), now_s

    def value(self, now_s: float) -> tuple[float, float]:
        """``(steering, throttle)`` now, RC."""
        return (self._decayed(self.steering, now_s - self.steering_at),
                self._decayed(self.throttle, now_s - self.throttle_at))

    def live(self, now_s: float) -> bool:
        """A key's command is still being sent (an event within ``DECAY_S``)."""
        return now_s - max(self.steering_at, self.throttle_at) < DECAY_S


def client_id() -> str:
    """The operator's name on the car: host, process and a random tag."""
    return f"{socket.gethostname()}:{os.getpid()}:{secrets.token_hex(3)}"


@dataclass
class TeleopView:
    """What the operator's screen shows: the car's latest status and this session's own state."""

    status: dict[str, Any] = field(default_factory=dict)
    status_error: str | None = None
    status_at: float | None = None
    arming: bool = False
    arm_asked_at: float = 0.0
    note: str = ""


class TeleopSession:
    """One operator's session with one car.

    Parameters
    ----------
    car, endpoint
        The car's name and zenoh endpoint.
    rate_hz
        Heartbeat and teleop rate, Hz (the car's deadman: 0.5 s).
    steering_rc, throttle_rc
        The command a steering key and the throttle key give, RC.
    manual
        Hold the follower off: teleop, zero without a key, is sent all the time (the first drives of a car).

    Raises
    ------
    LinkError
        If the car is not reachable.
    ConfigError
        If another teleop client holds the car.
    """

    def __init__(self, car: str = "sim", endpoint: str = DEFAULT_ENDPOINT, rate_hz: float = 20.0,
                 steering_rc: float = 60.0, throttle_rc: float = 20.0, manual: bool = False) -> None:
        self.client = ControlClient(car, endpoint)
        self.id, self.period_s = client_id(), 1.0 / rate_hz
        self.steering_rc, self.throttle_rc, self.manual = steering_rc, throttle_rc, manual
        self.keys = KeyCommand()
        self.view = TeleopView()
        self._lock = threading.Lock()
        self._stop = threading.Event()
        try:
            reply = self.client.call("operator", {"action": "claim", "client": self.id})
        except FtlError:
            self.client.close()
            raise
        if not reply.get("ok"):
            self.client.close()
            raise ConfigError(str(reply.get("error", "the car refused the claim")))
        self.client.heartbeat(self.id)
        self._threads = [threading.Thread(target=self._send_loop, daemon=True, name="teleop-send"),
                         threading.Thread(target=self._status_loop, daemon=True, name="teleop-status")]
        for thread in self._threads:
            thread.start()

    # -- keys (the UI's thread) -------------------------------------------------
    def key(self, name: str) -> None:
        """One key event: ``left``, ``right``, ``forward``, ``stop``, ``faster``, ``slower``, ``manual``."""
        now = time.monotonic()
        with self._lock:
            if name in ("left", "right"):
                self.keys.steer(self.steering_rc if name == "left" else -self.steering_rc, now)
            elif name == "forward":
                self.keys.drive(self.throttle_rc, now)
            elif name == "stop":
                self.keys.drive(0.0, now)
            elif name == "manual":
                self.manual = not self.manual
            elif name in ("faster", "slower"):
                self.throttle_rc = min(max(self.throttle_rc + (5.0 if name == "faster" else -5.0), 0.0),
                                       THROTTLE_RANGE_RC[1])
            else:
                raise ValueError(f"unknown teleop key {name!r}")

    def estop(self) -> dict[str, Any]:
        """Latch the car's e-stop."""
        return self.client.call("estop", {"action": "stop", "cause": f"operator ({self.id})"})

    def arm(self) -> dict[str, Any]:
        """Release the e-stop and arm the board (the operator's explicit key); confirmed from the car's status."""
        reply = self.client.call("estop", {"action": "release"})
        with self._lock:
            self.view.arming, self.view.arm_asked_at = bool(reply.get("ok")), time.monotonic()
            self.view.note = "arming: waiting for the board's telemetry" if reply.get("ok") else \
                f"arm refused: {reply.get('error')}"
        return reply

    # -- the threads ------------------------------------------------------------
    def _send_loop(self) -> None:
        next_at = time.monotonic()
        while not self._stop.is_set():
            now = time.monotonic()
            with self._lock:
                live = self.keys.live(now) or self.manual
                steering, throttle = self.keys.value(now)
            try:
                self.client.heartbeat(self.id)
                if live:
                    self.client.teleop(steering, throttle, self.id)
            except Exception:  # noqa: BLE001 - a closing session; the car's deadman covers a lost one
                pass
            next_at += self.period_s
            self._stop.wait(max(0.0, next_at - time.monotonic()))

    def _status_loop(self) -> None:
        while not self._stop.is_set():
            asked_at = time.monotonic()
            try:
                status, error = self.client.call("status"), None
            except FtlError as err:
                status, error = None, str(err)
            with self._lock:
                if status is not None:
                    self.view.status, self.view.status_at = status, time.monotonic()
                    # only a status asked for after the arm was answered tells whether it took
                    judged = self.view.arming and asked_at > self.view.arm_asked_at
                    if judged and status.get("board_state") == "running" and not status.get("arm_pending"):
                        self.view.arming, self.view.note = False, "armed (the board's telemetry confirms it)"
                    elif judged and not status.get("arm_pending"):
                        self.view.arming, self.view.note = False, "arm not confirmed by the board: try again"
                self.view.status_error = error
            self._stop.wait(0.25)

    def snapshot(self) -> tuple[TeleopView, tuple[float, float], float]:
        """What to draw: the view, the command being sent (RC) and the throttle key's level."""
        with self._lock:
            now = time.monotonic()
            view = TeleopView(dict(self.view.status), self.view.status_error, self.view.status_at,
                              self.view.arming, self.view.arm_asked_at, self.view.note)
            return view, self.keys.value(now) if self.keys.live(now) else (0.0, 0.0), self.throttle_rc

    def close(self) -> None:
        """E-stop the car (the operator has gone), leave the claim, stop the heartbeat, close the session."""
        self._stop.set()
        for thread in self._threads:
            thread.join(timeout=5.0)
        try:
            self.client.call("estop", {"action": "stop", "cause": "deadman: teleop closed"})
            self.client.call("operator", {"action": "leave", "client": self.id})
        except FtlError:
            pass  # the car is gone or not answering: its deadman trips on the heartbeat's loss anyway
        self.client.close()
