"""The car link's wire format, host side: COBS framing, CRC-16, the four messages.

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

PROTOCOL_VERSION = 1
MSG_CMD, MSG_SYNC, MSG_READY, MSG_TELEM = 0x01, 0x02, 0x80, 0x81
FLAG_ESTOP, FLAG_ARM = 0x01, 0x02
STATE_FAILSAFE, STATE_RUNNING, STATE_ESTOP = 0, 1, 2
STATE_NAMES = {STATE_FAILSAFE: "failsafe", STATE_RUNNING: "running", STATE_ESTOP: "estop"}
#: Longest encoded frame either side accepts (delimiter excluded), bytes.
MAX_ENCODED = 32

_CMD = struct.Struct("<BHHHB")
_READY = struct.Struct("<BBHHHHH")
_TELEM = struct.Struct("<BHHHIIHB")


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


def command_frame(seq: int, steering_us: int, throttle_us: int, flags: int = 0) -> bytes:
    """A CMD frame: sequence number (mod 2^16), pulse widths (us), flags."""
    return frame(_CMD.pack(MSG_CMD, seq & 0xFFFF, steering_us, throttle_us, flags))


def sync_frame() -> bytes:
    """A SYNC frame: the board forgets its sequence window and answers READY."""
    return frame(bytes([MSG_SYNC]))


@dataclass(frozen=True)
class Ready:
    """The board's READY message: its protocol version and its own safe pulse widths, us."""

    version: int
    steer_neutral_us: int
    throttle_neutral_us: int
    throttle_brake_us: int
    pulse_min_us: int
    pulse_max_us: int

    def body(self) -> bytes:
        """The message's body."""
        return _READY.pack(MSG_READY, self.version, self.steer_neutral_us, self.throttle_neutral_us,
                           self.throttle_brake_us, self.pulse_min_us, self.pulse_max_us)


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
        ``STATE_FAILSAFE``, ``STATE_RUNNING`` or ``STATE_ESTOP``.
    """

    seq: int
    steering_us: int
    throttle_us: int
    frames_ok: int
    frames_rejected: int
    ms_since_valid: int
    state: int

    @property
    def state_name(self) -> str:
        """``failsafe``, ``running`` or ``estop``."""
        return STATE_NAMES.get(self.state, f"unknown({self.state})")


@dataclass(frozen=True)
class Command:
    """A decoded CMD message (what the board receives)."""

    seq: int
    steering_us: int
    throttle_us: int
    flags: int


def decode(body: bytes) -> Ready | Telemetry | Command | None:
    """The message in a frame's body, or None for an unknown type or a wrong length."""
    kind = body[0] if body else None
    try:
        if kind == MSG_TELEM:
            return Telemetry(*_TELEM.unpack(body)[1:])
        if kind == MSG_READY:
            return Ready(*_READY.unpack(body)[1:])
        if kind == MSG_CMD:
            return Command(*_CMD.unpack(body)[1:])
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

    def feed(self, data: bytes) -> list[Ready | Telemetry | Command]:
        """The messages completed by ``data``."""
        messages: list[Ready | Telemetry | Command] = []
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
