"""Faults on the car's link, for tests and the fault benchmark: a byte stream that breaks what crosses it.

:class:`FaultyStream` sits between :class:`~onboard.link.SerialLink` and a
board's stream (:class:`~onboard.firmware_core.BoardStream`, or a pty
wrapper) and, as asked, flips bits at a bit-error rate in either direction,
drops everything for an outage, duplicates, re-orders or replays the host's
frames, and inserts SYNC frames of other sessions.  Every random choice
comes from one seeded generator, so a fault run repeats exactly.
:class:`SentLog` (in front of the faults) and :class:`AppliedCheck` (right in
front of the board) check that every command the board applies is one the
host sent in its session.
"""

from __future__ import annotations

import collections
from dataclasses import dataclass

import numpy as np

from onboard import protocol
from onboard.firmware_core import BoardStream
from onboard.link import ByteStream


@dataclass
class FaultSettings:
    """What goes wrong, and how often.

    Attributes
    ----------
    bit_error_rate
        Probability that each bit crossing the link (either way) is flipped.
    duplicate, reorder, replay, foreign_sync
        Per frame the host writes: the probability that it is sent twice, held back and sent after
        the next one, followed by a frame from up to ``replay_depth`` frames ago, or followed by a
        SYNC of another session.
    replay_depth
        How far back a replayed frame comes from, frames.
    """

    bit_error_rate: float = 0.0
    duplicate: float = 0.0
    reorder: float = 0.0
    replay: float = 0.0
    foreign_sync: float = 0.0
    replay_depth: int = 50


class FaultyStream:
    """A byte stream that damages what crosses it (see the module's docstring).

    Parameters
    ----------
    inner
        The board's stream.
    settings
        The faults.
    seed
        Seeds every random choice.

    Attributes
    ----------
    outage
        While True nothing crosses, either way (a cable pulled, a radio out of range).
    """

    def __init__(self, inner: ByteStream, settings: FaultSettings | None = None, seed: int = 0) -> None:
        self.inner, self.settings = inner, settings or FaultSettings()
        self.rng = np.random.default_rng(seed)
        self.outage = False
        self._history: collections.deque[bytes] = collections.deque(maxlen=max(self.settings.replay_depth, 1))
        self._held: bytes | None = None
        self.injected = collections.Counter[str]()

    def _flip(self, data: bytes) -> bytes:
        rate = self.settings.bit_error_rate
        if not rate or not data:
            return data
        bits = np.unpackbits(np.frombuffer(data, np.uint8))
        flips = self.rng.random(bits.size) < rate
        if not flips.any():
            return data
        self.injected["bit flips"] += int(flips.sum())
        return np.packbits(bits ^ flips).tobytes()

    def write(self, data: bytes) -> int:
        """Send the host's bytes (one frame per call, as the link writes them), damaged as set."""
        if self.outage:
            return len(data)
        s, out = self.settings, []
        if self._held is not None:
            out += [data, self._held]
            self._held = None
        elif self.rng.random() < s.reorder:
            self._held = bytes(data)
            self.injected["reordered"] += 1
        else:
            out.append(data)
        if self.rng.random() < s.duplicate:
            out.append(data)
            self.injected["duplicated"] += 1
        if self._history and self.rng.random() < s.replay:
            out.append(self._history[int(self.rng.integers(len(self._history)))])
            self.injected["replayed"] += 1
        if self.rng.random() < s.foreign_sync:
            out.append(protocol.sync_frame(int(self.rng.integers(1, 0x10000)), int(self.rng.integers(0x10000))))
            self.injected["foreign syncs"] += 1
        self._history.append(bytes(data))
        for frame in out:
            self.inner.write(self._flip(frame))
        return len(data)

    def read(self, size: int) -> bytes:
        """What the board sent, damaged as set (nothing during an outage)."""
        data = self.inner.read(size)
        return b"" if self.outage else self._flip(data)

    def close(self) -> None:
        """Close the board's stream."""
        self.inner.close()


#: Pulses a board applies for a command that carries the e-stop flag: neutral steering, the ESC's brake.
BRAKE_PULSES = (1500, 1000)


def host_command(frame: bytes) -> tuple[tuple[int, int], tuple[int, int]] | None:
    """``((session, seq), pulses applied)`` of one of the host's CMD frames (delimiter included), else None."""
    body = protocol.unframe(bytes(frame)[:-1])
    message = protocol.decode(body) if body else None
    if not isinstance(message, protocol.Command):
        return None
    pulses = BRAKE_PULSES if message.flags & protocol.FLAG_ESTOP else (message.steering_us, message.throttle_us)
    return (message.session, message.seq), pulses


class SentLog:
    """In front of the faults: remembers every command the host sent, by session and sequence number."""

    def __init__(self, inner: ByteStream, sent: dict[tuple[int, int], tuple[int, int]]) -> None:
        self.inner, self.sent = inner, sent

    def write(self, data: bytes) -> int:
        """Remember the host's frame, then pass it on."""
        command = host_command(data)
        if command is not None:
            self.sent[command[0]] = command[1]
        self.inner.write(data)
        return len(data)

    def read(self, size: int) -> bytes:
        """What crossed from the board."""
        return self.inner.read(size)

    def close(self) -> None:
        """Close what it wraps."""
        self.inner.close()


class AppliedCheck:
    """Right in front of the board: after every frame it takes, checks that what it applies is what the host sent.

    ``foreign`` counts frames after which the board applied pulses no command of the host's session carried
    with that sequence number (a CRC collision, or a forged frame).
    """

    def __init__(self, board: BoardStream, sent: dict[tuple[int, int], tuple[int, int]]) -> None:
        self.board, self.sent = board, sent
        self.frames = self.foreign = 0

    def write(self, data: bytes) -> int:
        """Feed the board frame by frame, checking what it applies after each (a partial frame waits, as on a wire)."""
        *frames, partial = bytes(data).split(b"\x00")
        for frame in frames:
            self.board.write(frame + b"\x00")
            self.frames += 1
            t = self.board.core.telemetry(0)
            if t.state == protocol.STATE_RUNNING and self.sent.get((t.session, t.seq)) != (t.steering_us,
                                                                                            t.throttle_us):
                self.foreign += 1
        if partial:
            self.board.write(partial)
        return len(data)

    def read(self, size: int) -> bytes:
        """What the board sent."""
        return self.board.read(size)

    def close(self) -> None:
        """Nothing to release."""
