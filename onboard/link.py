"""The link to the car's board: framed commands out every tick, telemetry back (pyserial).

:class:`SerialLink` opens the port (which on a Mega asserts DTR and resets
the board; its bootloader then waits about a second), draws a session
number, sends SYNC until the board's READY for that session arrives, checks
the board's safe pulses against the calibration, holds neutral throttle
while the ESC arms, then sends one CMD per tick with the session and a
sequence number.  It works the same on the Arduino's ``/dev/ttyACM0``, on
the simulated car's pty and on simavr's.

The host trusts telemetry, not its intent: :attr:`SerialLink.board_state` is
what the board last said it does (``stale`` once its telemetry is older than
``STALE_S``); arming is confirmed from telemetry and retried every frame for
``ARM_TIMEOUT_S``; a board that reports ``RESYNC_AFTER`` rejections in a row,
or that holds another session (it reset, or took a stray SYNC), is sent SYNC
again (at most every ``RESYNC_SPACING`` frames); and
:meth:`SerialLink.applied` is the pulse pair the board puts out.  The board
drives only after an explicit ARM (firmware header): with ``auto_arm`` the
link re-arms a board that latched its failsafe or reset (the simulated car,
benchmarks); without it (a real car) the operator does.
"""

from __future__ import annotations

import secrets
from dataclasses import dataclass
from typing import Protocol

from onboard import protocol
from onboard.calibration import Calibration, require_protocol
from onboard.clock import MONOTONIC, Clock
from vehicle_model.actuators import Command
from vehicle_model.errors import ConfigError, LinkError
from vehicle_model.extras import optional_imports

READY_TIMEOUT_S = 3.0
SYNC_PERIOD_S = 0.25
#: Telemetry older than this means the link is down, s (the board sends it at least every 0.1 s).
STALE_S = 0.3
#: How long an arm request is retried before it is reported failed, s.
ARM_TIMEOUT_S = 1.0
#: Frames between two SYNCs sent because of rejections (the board answers each with READY).
RESYNC_SPACING = 3


@dataclass
class LinkStats:
    """What the link has seen, both sides.

    Attributes
    ----------
    frames_sent
        CMD frames written.
    frames_received, frames_rejected
        Frames from the board the host accepted and rejected (bad COBS, CRC, type or length; longer
        than the board ever sends; telemetry older than telemetry already received; another session's).
    board_frames_ok, board_frames_rejected
        The board's own counts of our frames (from its latest telemetry).
    board_ms_since_valid
        The board's time since its last valid command, ms.
    board_state
        ``failsafe``, ``running``, ``estop``, ``disarmed``, ``stale`` (no telemetry for ``STALE_S``) or
        ``unknown`` (none yet).
    board_seq
        The sequence number of the last command the board applied (-1: none yet).
    applied_steering_us, applied_throttle_us
        The pulses the board puts out, us (-1: no telemetry yet).
    resyncs
        SYNCs sent after the first (rejections in a row, or a board that reset).
    board_resets
        READYs of a board that restarted (power, watchdog, reset line): it held no session.
    arm_failures
        Arm requests that telemetry did not confirm within ``ARM_TIMEOUT_S``.
    odo_edges, odo_period_us
        The board's wheel-encoder count and last edge period, us (-1: no telemetry yet).
    """

    frames_sent: int = 0
    frames_received: int = 0
    frames_rejected: int = 0
    board_frames_ok: int = 0
    board_frames_rejected: int = 0
    board_ms_since_valid: int = 0
    board_state: str = "unknown"
    board_seq: int = -1
    applied_steering_us: int = -1
    applied_throttle_us: int = -1
    resyncs: int = 0
    board_resets: int = 0
    arm_failures: int = 0
    odo_edges: int = -1
    odo_period_us: int = -1


class ByteStream(Protocol):
    """What the link needs of a port: non-blocking reads and writes of bytes."""

    def read(self, size: int) -> bytes:
        """Up to ``size`` bytes received (b"" if none)."""
        ...

    def write(self, data: bytes) -> object:
        """Send ``data``."""
        ...

    def close(self) -> None:
        """Release the port."""
        ...


def _frames(telemetry: protocol.Telemetry) -> int:
    """Frames the board has seen; it never decreases between two READYs."""
    return telemetry.frames_ok + telemetry.frames_rejected


class SerialLink:
    """The board behind a serial port.

    Parameters
    ----------
    port
        Device path (``/dev/ttyACM0``, a pty).
    calibration
        The car's calibration.
    baud
        Line rate, baud (the firmware's 115200).
    ready_timeout_s
        How long to wait for the board's READY, s.
    clock
        The clock of the READY wait, the ESC's arming time, telemetry age and arm retries (default: the
        monotonic clock).
    stream
        An open byte stream to the board instead of a serial port (``read(n) -> bytes``,
        ``write(bytes)``, ``close()``; e.g. :class:`onboard.firmware_core.BoardStream`); ``port``
        then only names it in messages.
    auto_arm
        Re-arm the board on its own whenever it reports ``disarmed`` or ``failsafe`` (the simulated
        car and benchmarks only: on a car the operator arms).
    session
        The session number (1-65535; None: drawn at random).
    check_board
        Refuse a board whose own safe pulses differ from the calibration's (False: ``ftl calibrate``, which
        takes the board's; its protocol version is checked either way).

    Raises
    ------
    LinkError
        If the port cannot be opened or the board does not answer READY.
    ConfigError
        If the board's safe pulses differ from the calibration's.
    """

    def __init__(self, port: str, calibration: Calibration, baud: int = 115200,
                 ready_timeout_s: float = READY_TIMEOUT_S, *, clock: Clock = MONOTONIC,
                 stream: ByteStream | None = None, auto_arm: bool = False, session: int | None = None,
                 check_board: bool = True) -> None:
        self.port, self.calibration, self.clock, self.auto_arm = port, calibration, clock, auto_arm
        if stream is not None:
            self.serial: ByteStream = stream
        else:
            with optional_imports(__name__):
                import serial
            try:
                self.serial = serial.Serial(port, baud, timeout=0, write_timeout=0)
            except (serial.SerialException, OSError, ValueError) as err:
                raise LinkError(f"{port}: cannot open the serial port ({err})") from None
        self.session = session if session is not None else 1 + secrets.randbelow(0xFFFF)
        if not 1 <= self.session <= 0xFFFF:
            raise ConfigError(f"{port}: session must be in 1..65535, got {self.session}")
        self.reader = protocol.FrameReader()
        self.stats = LinkStats()
        self.telemetry: protocol.Telemetry | None = None
        self.telemetry_at: float | None = None
        #: The board's latest READY (its reset cause, its session).
        self.last_ready: protocol.Ready | None = None
        self.seq = 0
        self._replayed = 0
        self._arm_since: float | None = None
        self._frames_since_sync = RESYNC_SPACING
        try:
            self.ready = self._wait_ready(ready_timeout_s)
            if check_board:
                calibration.check_board(self.ready, port)
            else:
                require_protocol(self.ready, port)
        except (LinkError, ConfigError):
            self.serial.close()
            raise
        self.ready_at = clock.now()

    def _wait_ready(self, timeout_s: float) -> protocol.Ready:
        clock = self.clock
        deadline, received, next_sync = clock.now() + timeout_s, 0, 0.0
        while clock.now() < deadline:
            if clock.now() >= next_sync:
                self._write(protocol.sync_frame(self.session, self.seq))
                next_sync = clock.now() + SYNC_PERIOD_S
            data = self._read()
            received += len(data)
            for message in self.reader.feed(data):
                if isinstance(message, protocol.Ready) and message.session == self.session:
                    self.last_ready = message
                    return message
                if isinstance(message, protocol.Ready) and message.version != protocol.PROTOCOL_VERSION:
                    return message  # check_board names the version
            clock.sleep(0.005)
        raise LinkError(f"{self.port}: no READY from the board within {timeout_s:g} s ({received} bytes received, "
                        f"{self.reader.frames_rejected} frames rejected): not a follow-the-leader board?")

    def _read(self) -> bytes:
        try:
            return bytes(self.serial.read(4096))
        except Exception as err:  # pyserial raises SerialException or OSError when the device goes away
            raise LinkError(f"{self.port}: read failed ({err})") from None

    def _write(self, data: bytes) -> None:
        try:
            self.serial.write(data)
        except Exception as err:
            if type(err).__name__ == "SerialTimeoutException":
                return  # the board is not reading: the frame is lost, the board's failsafe covers it
            raise LinkError(f"{self.port}: write failed ({err})") from None

    # -- arming ----------------------------------------------------------
    def arm(self) -> None:
        """Ask the board to drive (re-arms a board latched in e-stop, failsafe or disarmed).

        The ARM flag goes with every frame until the board's telemetry says ``running``; after
        ``ARM_TIMEOUT_S`` without that the request is dropped and counted in ``stats.arm_failures``.
        """
        self._arm_since = self.clock.now()

    @property
    def arm_pending(self) -> bool:
        """An arm request is being retried (not yet confirmed by telemetry)."""
        return self._arm_since is not None

    @property
    def arming(self) -> bool:
        """The ESC is still being held at neutral after the board became ready."""
        return self.clock.now() - self.ready_at < self.calibration.arming_s

    @property
    def board_state(self) -> str:
        """What the board's telemetry says it does.

        ``running``, ``failsafe``, ``estop``, ``disarmed``, ``stale`` (no telemetry for ``STALE_S``) or
        ``unknown`` (none yet).
        """
        if self.telemetry is None or self.telemetry_at is None:
            return "unknown"
        if self.clock.now() - self.telemetry_at > STALE_S:
            return "stale"
        return self.telemetry.state_name

    def applied(self) -> Command | None:
        """The command the board's pulses make (from its latest fresh telemetry; None if it is stale)."""
        if self.board_state in ("unknown", "stale"):
            return None
        t = self.telemetry
        assert t is not None
        return self.calibration.command(t.steering_us, t.throttle_us, t.state)

    def send(self, command: Command, brake: bool = False) -> tuple[int, int, int]:
        """Send one command; the pulses and flags sent.

        ``brake``: the ESC's brake pulse in place of the throttle, without the e-stop flag (the safety
        filter's brake: not latched, so the follower drives again once the danger has passed).
        """
        steering_us, throttle_us, flags = self.calibration.pulses(command)
        if brake and not flags & protocol.FLAG_ESTOP:
            throttle_us = self.calibration.throttle_brake_us
        if self.arming and not flags & protocol.FLAG_ESTOP:
            throttle_us = self.calibration.throttle_neutral_us
        if self._arm_since is not None and not flags & protocol.FLAG_ESTOP:
            flags |= protocol.FLAG_ARM
        return self.send_pulses(steering_us, throttle_us, flags)

    def send_pulses(self, steering_us: int, throttle_us: int, flags: int) -> tuple[int, int, int]:
        """Send one frame of raw pulses (us) and flags, as they are (``ftl calibrate``); what was sent."""
        self.seq = (self.seq + 1) & 0xFFFF
        self._write(protocol.command_frame(self.session, self.seq, steering_us, throttle_us, flags))
        self.stats.frames_sent += 1
        self._frames_since_sync += 1
        return steering_us, throttle_us, flags

    def _resync(self) -> None:
        self._write(protocol.sync_frame(self.session, self.seq))
        self.stats.resyncs += 1
        self._frames_since_sync = 0

    def poll(self) -> protocol.Telemetry | None:
        """Read what the board sent; its latest telemetry (None before the first).

        Re-syncs a board that reset or rejects our frames, confirms or times out an arm request,
        and (with ``auto_arm``) re-arms a board that latched.
        """
        fresh, lost_session = False, False
        for message in self.reader.feed(self._read()):
            if isinstance(message, protocol.Ready):
                self.last_ready = message
                if message.session == 0:  # it restarted: its counters start again
                    self.stats.board_resets += 1
                    self.telemetry, self.telemetry_at = None, None
                lost_session |= message.session != self.session
            elif isinstance(message, protocol.Telemetry):
                if message.session != self.session:
                    lost_session = True  # it holds another session (it reset, or took a stray SYNC)
                    self._replayed += 1
                elif self.telemetry is not None and _frames(message) < _frames(self.telemetry):
                    self._replayed += 1  # older than what the board already told us: a replayed frame
                else:
                    self.telemetry, self.telemetry_at, fresh = message, self.clock.now(), True
        t = self.telemetry
        rejecting = fresh and t is not None and t.rejected_in_row >= protocol.RESYNC_AFTER
        if (lost_session or rejecting) and self._frames_since_sync >= RESYNC_SPACING:
            self._resync()  # tell it our session and where our numbers are again
        state = self.board_state
        if self._arm_since is not None:
            if state == "running":
                self._arm_since = None
            elif self.clock.now() - self._arm_since > ARM_TIMEOUT_S:
                self._arm_since = None
                self.stats.arm_failures += 1
        elif self.auto_arm and state in ("disarmed", "failsafe"):
            self.arm()
        s = self.stats
        s.frames_received = self.reader.frames_ok - self._replayed
        s.frames_rejected = self.reader.frames_rejected + self._replayed
        s.board_state = state
        if t is not None:
            s.board_frames_ok, s.board_frames_rejected = t.frames_ok, t.frames_rejected
            s.board_ms_since_valid, s.board_seq = t.ms_since_valid, t.seq
            s.applied_steering_us, s.applied_throttle_us = t.steering_us, t.throttle_us
            s.odo_edges, s.odo_period_us = t.odo_edges, t.odo_period_us
        return t

    def close(self) -> None:
        """Close the port (the board's failsafe then neutralises the car within 250 ms)."""
        self.serial.close()
