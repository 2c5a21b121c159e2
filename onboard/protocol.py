"""The car link's wire format, host side: COBS framing, CRC-16, the four messages (protocol version 3).

The board side is the C core in ``firmware/ftl_car/ftl_protocol.c``; its
header documents the format.  A frame is ``COBS(body || crc16_be(body))``
then one ``0x00``; the CRC is CRC-16/CCITT-FALSE (``binascii.crc_hqx`` with
initial value 0xFFFF).  :class:`FrameReader` splits a byte stream into
decoded bodies and counts what it rejects.
"""

from __future__ import annotations

import binascii
import struct
from dataclasses import dataclass

PROTOCOL_VERSION = 3
MSG_CMD, MSG_SYNC, MSG_READY, MSG_TELEM = 0x01, 0x02, 0x80, 0x81
#: Test builds of the firmware only: a frame that hangs the board's loop (the watchdog test).
MSG_TEST_HANG = 0x7F
FLAG_ESTOP, FLAG_ARM, FLAG_CALIBRATE = 0x01, 0x02, 0x04
STATE_FAILSAFE, STATE_RUNNING, STATE_ESTOP, STATE_DISARMED, STATE_CALIBRATE = 0, 1, 2, 3, 4
STATE_NAMES = {STATE_FAILSAFE: "failsafe", STATE_RUNNING: "running", STATE_ESTOP: "estop",
               STATE_DISARMED: "disarmed", STATE_CALIBRATE: "calibrate"}
#: Pulses the board's calibration mode accepts (FTL_CAL_PULSE_MIN_US / MAX_US), us, and its throttle cap
#: (FTL_CAL_THROTTLE_MAX_US: the firmware's neutral + 150 us).
CAL_PULSE_RANGE_US = (1000, 2000)
CAL_THROTTLE_MAX_US = 1650
RESET_POWER_ON, RESET_WATCHDOG, RESET_EXTERNAL, RESET_BROWN_OUT, RESET_UNKNOWN = 0, 1, 2, 3, 0xFF
RESET_CAUSES = {RESET_POWER_ON: "power-on", RESET_WATCHDOG: "watchdog", RESET_EXTERNAL: "external",
                RESET_BROWN_OUT: "brown-out", RESET_UNKNOWN: "unknown"}
#: How far ahead of the last applied sequence number the board accepts a CMD.
SEQ_WINDOW = 8
#: Rejections in a row (the board's ``rejected_in_row``) after which the host sends SYNC again.
RESYNC_AFTER = 3
#: Longest encoded frame either side accepts (delimiter excluded), bytes.
MAX_ENCODED = 32

_CMD = struct.Struct("<BHHHHB")
_SYNC = struct.Struct("<BHH")
_READY = struct.Struct("<BBHHHHHBH")
_TELEM = struct.Struct("<BHHHIIHBHBII")


def crc16(data: bytes) -> int:
    """CRC-16/CCITT-FALSE of ``data``."""
    return binascii.crc_hqx(data, 0xFFFF)


def cobs_encode(data: bytes) -> bytes:
    """Consistent-overhead byte stuffing: ``data`` without any zero byte, one byte longer per 254."""
    out, block = bytearray(), bytearray()
    for byte in data:
        if byte == 0:
            out += bytes([len(block) + 1]) + block
            block.clear()
        else:
            block.append(byte)
            if len(block) == 254:
                out += b"\xff" + block
                block.clear()
    out += bytes([len(block) + 1]) + block
    return bytes(out)


def cobs_decode(data: bytes) -> bytes | None:
    """The inverse of :func:`cobs_encode`; None for malformed input."""
    out, i = bytearray(), 0
    while i < len(data):
        code = data[i]
        block = data[i + 1:i + code]
        if code == 0 or len(block) != code - 1 or 0 in block:
            return None
        out += block
        i += code
        if code != 0xFF and i < len(data):
            out.append(0)
    return bytes(out)


def frame(body: bytes) -> bytes:
    """One frame on the wire: the body, its CRC, stuffed, delimited."""
    return cobs_encode(body + crc16(body).to_bytes(2, "big")) + b"\x00"


def unframe(encoded: bytes) -> bytes | None:
    """The body of one encoded frame (delimiter removed), or None if it is malformed or fails its CRC."""
    raw = cobs_decode(encoded)
    if raw is None or len(raw) < 3 or crc16(raw[:-2]) != int.from_bytes(raw[-2:], "big"):
        return None
    return raw[:-2]


def command_frame(session: int, seq: int, steering_us: int, throttle_us: int, flags: int = 0) -> bytes:
    """A CMD frame: the host's session, sequence number (mod 2^16), pulse widths (us), flags."""
    return frame(_CMD.pack(MSG_CMD, session, seq & 0xFFFF, steering_us, throttle_us, flags))


def sync_frame(session: int, seq: int) -> bytes:
    """A SYNC frame: the board takes ``session`` (a new one disarms it), anchors its window at ``seq``, says READY."""
    return frame(_SYNC.pack(MSG_SYNC, session, seq & 0xFFFF))


@dataclass(frozen=True)
class Ready:
    """The board's READY message.

    Its protocol version, its own safe pulse widths (us), why it last reset (a key of
    :data:`RESET_CAUSES`) and the session it holds (0: none yet).
    """

    version: int
    steer_neutral_us: int
    throttle_neutral_us: int
    throttle_brake_us: int
    pulse_min_us: int
    pulse_max_us: int
    reset_cause: int = 0xFF
    session: int = 0

    @property
    def reset_cause_name(self) -> str:
        """``power-on``, ``watchdog``, ``external``, ``brown-out`` or ``unknown``."""
        return RESET_CAUSES.get(self.reset_cause, "unknown")

    def body(self) -> bytes:
        """The message's body."""
        return _READY.pack(MSG_READY, self.version, self.steer_neutral_us, self.throttle_neutral_us,
                           self.throttle_brake_us, self.pulse_min_us, self.pulse_max_us, self.reset_cause,
                           self.session)


@dataclass(frozen=True)
class Telemetry:
    """The board's TELEM message.

    Attributes
    ----------
    seq
        Sequence number of the last command applied.
    steering_us, throttle_us
        Pulse widths being applied, us.
    frames_ok, frames_rejected
        Frames the board accepted and rejected since it started.
    ms_since_valid
        Time since the last valid command, ms (65535: none yet or longer).
    state
        ``STATE_FAILSAFE``, ``STATE_RUNNING``, ``STATE_ESTOP`` or ``STATE_DISARMED``.
    session
        The session the board holds (0: none yet).
    rejected_in_row
        Frames the board rejected since its last valid one (at most 255).
    odo_edges
        Wheel-encoder edges since the board started (wraps at 2^32): the distance, in edges.
    odo_period_us
        Microseconds between the last two edges: the speed (0: fewer than two edges, or the wheel has stood
        still for the board's ``FTL_ODO_STALE_MS``).
    """

    seq: int
    steering_us: int
    throttle_us: int
    frames_ok: int
    frames_rejected: int
    ms_since_valid: int
    state: int
    session: int = 0
    rejected_in_row: int = 0
    odo_edges: int = 0
    odo_period_us: int = 0

    @property
    def state_name(self) -> str:
        """``failsafe``, ``running``, ``estop`` or ``disarmed``."""
        return STATE_NAMES.get(self.state, f"unknown({self.state})")


@dataclass(frozen=True)
class Command:
    """A decoded CMD message (what the board receives)."""

    session: int
    seq: int
    steering_us: int
    throttle_us: int
    flags: int


@dataclass(frozen=True)
class Sync:
    """A decoded SYNC message (what the board receives)."""

    session: int
    seq: int


Message = Ready | Telemetry | Command | Sync


def decode(body: bytes) -> Message | None:
    """The message in a frame's body, or None for an unknown type or a wrong length."""
    kind = body[0] if body else None
    try:
        if kind == MSG_TELEM:
            return Telemetry(*_TELEM.unpack(body)[1:])
        if kind == MSG_READY:
            return Ready(*_READY.unpack(body)[1:])
        if kind == MSG_CMD:
            return Command(*_CMD.unpack(body)[1:])
        if kind == MSG_SYNC:
            return Sync(*_SYNC.unpack(body)[1:])
    except struct.error:
        return None
    return None


class FrameReader:
    """Splits a received byte stream into valid message bodies, counting what it rejects.

    A frame longer than :data:`MAX_ENCODED`, one that fails COBS or its CRC,
    or one of an unknown type or length is rejected (counted, never returned).
    """

    def __init__(self) -> None:
        self._buffer = bytearray()
        self._overflow = False
        self.frames_ok = 0
        self.frames_rejected = 0

    def feed(self, data: bytes) -> list[Message]:
        """The messages completed by ``data``."""
        messages: list[Message] = []
        for byte in data:
            if byte:
                if len(self._buffer) < MAX_ENCODED:
                    self._buffer.append(byte)
                else:
                    self._overflow = True
                continue
            if not self._buffer and not self._overflow:
                continue
            body = None if self._overflow else unframe(bytes(self._buffer))
            message = decode(body) if body is not None else None
            self._buffer.clear()
            self._overflow = False
            if message is None:
                self.frames_rejected += 1
            else:
                self.frames_ok += 1
                messages.append(message)
        return messages
