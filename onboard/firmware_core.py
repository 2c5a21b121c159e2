"""The firmware's protocol core, compiled for this machine and called through ctypes.

The simulated car runs the board's own C code (``firmware/ftl_car/``), so the
board it simulates cannot drift from the one on the car, and the host tests
drive the same code.  The shared library is built once per machine and
source version with the system C compiler (``$CC``, else ``cc``) into a
cache (:mod:`followers.native_build`).  With ``FTL_FIRMWARE_SANITIZE=1`` it
is built with AddressSanitizer and UndefinedBehaviorSanitizer, every report
fatal (the fuzz test runs it so, with the sanitizer runtime preloaded).
"""

from __future__ import annotations

import ctypes
import os
from pathlib import Path

from followers.native_build import CompilerNotFound, shared_library
from onboard import protocol
from onboard.clock import Clock
from vehicle_model.errors import ConfigError

#: The firmware directory: ``onboard/firmware`` links to the checkout's ``firmware/`` and, in a wheel, holds the
#: protocol core as package data (``$FTL_FIRMWARE_DIR`` overrides it).
FIRMWARE_DIR = Path(os.environ.get("FTL_FIRMWARE_DIR", Path(__file__).resolve().parent / "firmware"))
SOURCES = ("ftl_car/ftl_protocol.c", "ftl_car/ftl_protocol.h")
#: The warnings every build of the C core is held to (the Makefile's too).
WARNINGS = ("-std=c11", "-O2", "-Wall", "-Wextra", "-Werror")
SANITIZERS = ("-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-fno-omit-frame-pointer", "-g")


def sanitized() -> bool:
    """Whether this process builds and loads the sanitized core (``FTL_FIRMWARE_SANITIZE=1``)."""
    return os.environ.get("FTL_FIRMWARE_SANITIZE") == "1"


def build_library() -> Path:
    """The host build of the protocol core (compiled on first use, then cached).

    Raises
    ------
    ConfigError
        If the source is missing, no C compiler is found or the build fails.
    """
    missing = [s for s in SOURCES if not (FIRMWARE_DIR / s).exists()]
    if missing:
        raise ConfigError(f"firmware source {FIRMWARE_DIR / missing[0]} not found (run from a source checkout "
                          "or set FTL_FIRMWARE_DIR)")
    try:
        flags = WARNINGS + (SANITIZERS if sanitized() else ())
        return shared_library("ftl_protocol-asan" if sanitized() else "ftl_protocol", FIRMWARE_DIR / SOURCES[0],
                              flags, depends=tuple(FIRMWARE_DIR / s for s in SOURCES[1:])).path
    except CompilerNotFound as err:
        raise ConfigError(f"the firmware core needs a C compiler: {err}") from None


_LIBRARY: ctypes.CDLL | None = None


def library() -> ctypes.CDLL:
    """The loaded protocol core."""
    global _LIBRARY
    if _LIBRARY is None:
        lib = ctypes.CDLL(str(build_library()))
        lib.ftl_core_size.restype = ctypes.c_size_t
        lib.ftl_core_init.argtypes = [ctypes.c_void_p, ctypes.c_uint32, ctypes.c_uint8]
        lib.ftl_core_rx.argtypes = [ctypes.c_void_p, ctypes.c_uint8, ctypes.c_uint32]
        lib.ftl_core_tick.argtypes = [ctypes.c_void_p, ctypes.c_uint32]
        lib.ftl_core_encoder_edge.argtypes = [ctypes.c_void_p, ctypes.c_uint32]
        lib.ftl_core_take_sync.argtypes = [ctypes.c_void_p]
        lib.ftl_core_ready.argtypes = [ctypes.c_void_p]
        lib.ftl_core_ready.restype = ctypes.c_size_t
        lib.ftl_core_telemetry.argtypes = [ctypes.c_void_p, ctypes.c_uint32, ctypes.c_void_p]
        lib.ftl_core_telemetry.restype = ctypes.c_size_t
        lib.ftl_crc16.argtypes = [ctypes.c_char_p, ctypes.c_size_t]
        lib.ftl_crc16.restype = ctypes.c_uint16
        _LIBRARY = lib
    return _LIBRARY


class BoardCore:
    """One board's protocol state, driven with an explicit clock (ms)."""

    def __init__(self, now_ms: int = 0, reset_cause: int = 0) -> None:
        self._lib = library()
        self._state = ctypes.create_string_buffer(self._lib.ftl_core_size())
        self._lib.ftl_core_init(self._state, now_ms & 0xFFFFFFFF, reset_cause)

    def receive(self, data: bytes, now_ms: int) -> list[bytes]:
        """Feed received bytes; the frames the board sends in answer (READY after a SYNC, TELEM per frame)."""
        replies = []
        for byte in data:
            if self._lib.ftl_core_rx(self._state, byte, now_ms & 0xFFFFFFFF):
                if self._lib.ftl_core_take_sync(self._state):
                    replies.append(self.ready())
                replies.append(self.telemetry_frame(now_ms))
        return replies

    def tick(self, now_ms: int) -> None:
        """Apply the failsafe timeout at ``now_ms``."""
        self._lib.ftl_core_tick(self._state, now_ms & 0xFFFFFFFF)

    def encoder_edge(self, now_us: int) -> None:
        """One wheel-encoder edge at ``now_us`` (the clock of ``now_ms``, in us), as the board's interrupt counts it."""
        self._lib.ftl_core_encoder_edge(self._state, now_us & 0xFFFFFFFF)

    def ready(self) -> bytes:
        """The board's READY frame."""
        out = ctypes.create_string_buffer(64)
        length = self._lib.ftl_core_ready(self._state, out)
        return out.raw[:length]

    def telemetry_frame(self, now_ms: int) -> bytes:
        """The board's TELEM frame now."""
        out = ctypes.create_string_buffer(64)
        length = self._lib.ftl_core_telemetry(self._state, now_ms & 0xFFFFFFFF, out)
        return out.raw[:length]

    def telemetry(self, now_ms: int) -> protocol.Telemetry:
        """The board's state now, decoded from its own TELEM frame."""
        message = protocol.decode(protocol.unframe(self.telemetry_frame(now_ms)[:-1]) or b"")
        assert isinstance(message, protocol.Telemetry)
        return message


class BoardStream:
    """The board's protocol core in this process behind the link's byte-stream interface, on a given clock.

    What :class:`~onboard.link.SerialLink` writes is fed to the core at the
    clock's time; what the core answers (READY, a TELEM per frame) and a
    periodic TELEM every ``telemetry_period_s`` are what it reads, and the
    core's failsafe runs on the same clock.  With a
    :class:`~onboard.clock.FakeClock` the whole link -- arming, the board's
    failsafe, telemetry -- runs in simulated time (the runtime's loop tests).

    Parameters
    ----------
    clock
        The clock both sides read.
    telemetry_period_s
        Seconds between unsolicited TELEM frames (the simulated car's 0.1 s).
    """

    def __init__(self, clock: Clock, telemetry_period_s: float = 0.1) -> None:
        self.clock, self.period_s = clock, telemetry_period_s
        self._start = clock.now()
        self.core = BoardCore(self._ms())
        self._out = bytearray(self.core.ready())
        self._last_telemetry = clock.now()

    def reset(self, cause: int = protocol.RESET_WATCHDOG) -> None:
        """The board resets (as its watchdog would): a fresh core, disarmed, announcing READY with ``cause``."""
        self.core = BoardCore(self._ms(), cause)
        self._out = bytearray(self.core.ready())

    def _ms(self) -> int:
        return int((self.clock.now() - self._start) * 1000.0)

    def write(self, data: bytes) -> int:
        """Feed the core; its answers are queued for :meth:`read`."""
        for reply in self.core.receive(bytes(data), self._ms()):
            self._out += reply
        return len(data)

    def read(self, size: int) -> bytes:
        """Run the core's failsafe at the clock's time; up to ``size`` queued bytes."""
        self.core.tick(self._ms())
        if self.clock.now() - self._last_telemetry >= self.period_s:
            self._out += self.core.telemetry_frame(self._ms())
            self._last_telemetry = self.clock.now()
        data = bytes(self._out[:size])
        del self._out[:size]
        return data

    def inject(self, data: bytes) -> None:
        """Bytes the host will read as if the board had sent them (fault tests)."""
        self._out += data

    def applied(self) -> protocol.Telemetry:
        """What the board applies now (its state and pulses), its failsafe run at the clock's time first."""
        self.core.tick(self._ms())
        return self.core.telemetry(self._ms())

    def close(self) -> None:
        """Nothing to release."""
