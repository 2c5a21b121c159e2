"""The link to the car's board: framed commands out every tick, telemetry back (pyserial).

:class:`SerialLink` opens the port (which on a Mega asserts DTR and resets
the board; its bootloader then waits about a second), asks for and waits for
the board's READY frame, checks the board's safe pulses against the
calibration, holds neutral throttle while the ESC arms, then sends one CMD
per tick with a sequence number.  It works the same on the Arduino's
``/dev/ttyACM0``, on the simulated car's pty and on simavr's.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from onboard import protocol
from onboard.calibration import Calibration
from onboard.clock import MONOTONIC, Clock
from vehicle_model.actuators import Command
from vehicle_model.errors import ConfigError, LinkError
from vehicle_model.extras import optional_imports

READY_TIMEOUT_S = 3.0
SYNC_PERIOD_S = 0.25
#: Frames sent with the ARM flag after an arm request (the board needs one).
ARM_FRAMES = 3


@dataclass
class LinkStats:
    """What the link has seen, both sides.

    Attributes
    ----------
    frames_sent
        CMD frames written.
    frames_received, frames_rejected
        Frames from the board the host accepted and rejected (bad COBS, CRC, type or length; longer
        than the board ever sends; telemetry older than telemetry already received).
    board_frames_ok, board_frames_rejected
        The board's own counts of our frames (from its latest telemetry).
    board_ms_since_valid
        The board's time since its last valid command, ms.
    board_state
        ``failsafe``, ``running`` or ``estop``.
    """

    frames_sent: int = 0
    frames_received: int = 0
    frames_rejected: int = 0
    board_frames_ok: int = 0
    board_frames_rejected: int = 0
    board_ms_since_valid: int = 0
    board_state: str = "unknown"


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
        The clock of the READY wait and of the ESC's arming time (default: the monotonic clock).
    stream
        An open byte stream to the board instead of a serial port (``read(n) -> bytes``,
        ``write(bytes)``, ``close()``; e.g. :class:`onboard.firmware_core.BoardStream`); ``port``
        then only names it in messages.

    Raises
    ------
    LinkError
        If the port cannot be opened or the board does not answer READY.
    ConfigError
        If the board's safe pulses differ from the calibration's.
    """

    def __init__(self, port: str, calibration: Calibration, baud: int = 115200,
                 ready_timeout_s: float = READY_TIMEOUT_S, *, clock: Clock = MONOTONIC,
                 stream: ByteStream | None = None) -> None:
        self.port, self.calibration, self.clock = port, calibration, clock
        if stream is not None:
            self.serial: ByteStream = stream
        else:
            with optional_imports(__name__):
                import serial
            try:
                self.serial = serial.Serial(port, baud, timeout=0, write_timeout=0)
            except (serial.SerialException, OSError, ValueError) as err:
                raise LinkError(f"{port}: cannot open the serial port ({err})") from None
        self.reader = protocol.FrameReader()
        self.stats = LinkStats()
        self.telemetry: protocol.Telemetry | None = None
        self.seq = 0
        self._replayed = 0
        self._arm_frames = ARM_FRAMES
        try:
            self.ready = self._wait_ready(ready_timeout_s)
            calibration.check_board(self.ready, port)
        except (LinkError, ConfigError):
            self.serial.close()
            raise
        self.ready_at = clock.now()

    def _wait_ready(self, timeout_s: float) -> protocol.Ready:
        clock = self.clock
        deadline, received, next_sync = clock.now() + timeout_s, 0, 0.0
        while clock.now() < deadline:
            if clock.now() >= next_sync:
                self._write(protocol.sync_frame())
                next_sync = clock.now() + SYNC_PERIOD_S
            data = self._read()
            received += len(data)
            for message in self.reader.feed(data):
                if isinstance(message, protocol.Ready):
                    return message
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

    def arm(self) -> None:
        """Send the ARM flag with the next frames (re-arms a board latched in e-stop)."""
        self._arm_frames = ARM_FRAMES

    @property
    def arming(self) -> bool:
        """The ESC is still being held at neutral after the board became ready."""
        return self.clock.now() - self.ready_at < self.calibration.arming_s

    def send(self, command: Command) -> tuple[int, int, int]:
        """Send one command; the pulses and flags sent."""
        steering_us, throttle_us, flags = self.calibration.pulses(command)
        if self.arming and not flags & protocol.FLAG_ESTOP:
            throttle_us = self.calibration.throttle_neutral_us
        if self._arm_frames and not flags & protocol.FLAG_ESTOP:
            flags |= protocol.FLAG_ARM
            self._arm_frames -= 1
        self.seq = (self.seq + 1) & 0xFFFF
        self._write(protocol.command_frame(self.seq, steering_us, throttle_us, flags))
        self.stats.frames_sent += 1
        return steering_us, throttle_us, flags

    def poll(self) -> protocol.Telemetry | None:
        """Read what the board sent; its latest telemetry (None before the first)."""
        for message in self.reader.feed(self._read()):
            if isinstance(message, protocol.Ready):
                self.telemetry = None  # the board restarted: its counters start again
            elif isinstance(message, protocol.Telemetry):
                if self.telemetry is not None and _frames(message) < _frames(self.telemetry):
                    self._replayed += 1  # older than what the board already told us: a replayed frame
                else:
                    self.telemetry = message
        s, t = self.stats, self.telemetry
        s.frames_received = self.reader.frames_ok - self._replayed
        s.frames_rejected = self.reader.frames_rejected + self._replayed
        if t is not None:
            s.board_frames_ok, s.board_frames_rejected = t.frames_ok, t.frames_rejected
            s.board_ms_since_valid, s.board_state = t.ms_since_valid, t.state_name
        return t

    def close(self) -> None:
        """Close the port (the board's failsafe then neutralises the car within 250 ms)."""
        self.serial.close()
