"""The link fuzzed: hypothesis mutates the host's real frame stream on its way to the board's C core.

The host is a real :class:`~onboard.link.SerialLink` (on a fake clock, re-syncing and re-arming as it does on
the car) and the board the firmware's core through ctypes.  Frames are flipped, dropped, duplicated,
re-ordered, replayed, and SYNCs of other sessions and stray bytes are inserted.  Whatever the mutations, every
command the board applies is one the host sent in its session (a CRC collision would be the one exception: up to
three flipped bits per frame cannot make one, and the test counts them), and once the mutations stop the
host drives the board again within 15 frames (1 s).  The same cases also run in a subprocess against the core
built with AddressSanitizer and UndefinedBehaviorSanitizer, failing on any report."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from onboard import protocol
from onboard.calibration import Calibration
from onboard.clock import FakeClock
from onboard.faults import AppliedCheck, host_command
from onboard.firmware_core import BoardStream
from onboard.link import SerialLink
from vehicle_model.actuators import Command

PERIOD = 1.0 / 15.0
FUZZED_FRAMES = 30
MAX_LOCKOUT_FRAMES = 15
IN_SANITIZER = os.environ.get("FTL_FIRMWARE_SANITIZE") == "1"

mutation = st.one_of(
    st.tuples(st.just("flip"), st.lists(st.integers(0, 8 * 16 - 1), min_size=1, max_size=3)),
    st.tuples(st.just("drop"), st.none()),
    st.tuples(st.just("duplicate"), st.none()),
    st.tuples(st.just("hold"), st.none()),            # re-ordered: sent after the next frame
    st.tuples(st.just("replay"), st.integers(1, 25)),  # followed by the frame sent that many frames earlier
    st.tuples(st.just("sync"), st.tuples(st.integers(0, 0xFFFF), st.integers(0, 0xFFFF))),
    st.tuples(st.just("bytes"), st.binary(min_size=1, max_size=40)),
)


class MutatingStream:
    """Applies ``plan[i]`` to the host's ``i``-th write on its way to ``board``, and checks every applied command."""

    def __init__(self, board: BoardStream, plan: dict[int, list], sent: dict[tuple[int, int], tuple[int, int]]):
        self.board, self.plan, self.sent = board, plan, sent
        self.check = AppliedCheck(board, sent)
        self.writes, self.history, self.held = 0, [], None

    def write(self, data: bytes) -> int:
        data, out = bytes(data), []
        command = host_command(data)  # the host's own frame, before any damage
        if command is not None:
            self.sent[command[0]] = command[1]
        for kind, arg in self.plan.get(self.writes, []):
            if kind == "flip" and data:
                damaged = bytearray(data)
                for bit in arg:
                    damaged[(bit // 8) % len(damaged)] ^= 1 << (bit % 8)
                data = bytes(damaged)
            elif kind == "drop":
                data = b""
            elif kind == "duplicate":
                out.append(data)
            elif kind == "hold" and self.held is None:
                self.held, data = data, b""
            elif kind == "replay" and len(self.history) >= arg:
                out.append(self.history[-arg])
            elif kind == "sync":
                out.append(protocol.sync_frame(*arg))
            elif kind == "bytes":
                out.append(arg)
        self.history.append(bytes(data))
        self.check.write(data + b"".join(out))
        if self.held is not None and self.writes not in self.plan:
            self.check.write(self.held)
            self.held = None
        self.writes += 1
        return len(data)

    def read(self, size: int) -> bytes:
        return self.board.read(size)

    def close(self) -> None:
        pass


def run_fuzzed(plan: dict[int, list]) -> tuple[int, int]:
    """Drive 30 fuzzed and up to 60 clean frames; (commands applied that the host never sent, lockout frames)."""
    clock = FakeClock()
    board = BoardStream(clock)
    sent: dict[tuple[int, int], tuple[int, int]] = {}
    stream = MutatingStream(board, {}, sent)
    link = SerialLink("core", Calibration(arming_s=0.0), clock=clock, stream=stream, auto_arm=True, session=0x5A5A)
    link.arm()
    stream.plan = {stream.writes + i: ops for i, ops in plan.items()}
    first_clean = stream.writes + FUZZED_FRAMES
    lockout = None
    for k in range(FUZZED_FRAMES + 60):
        link.send(Command(10.0 * ((k % 7) - 3), 5.0 + k % 20))
        link.poll()
        clock.advance(PERIOD)
        if stream.writes > first_clean:
            t = board.core.telemetry(0)
            if t.state == protocol.STATE_RUNNING and t.session == link.session and t.seq == link.seq:
                lockout = stream.writes - first_clean - 1
                break
    assert lockout is not None, "the host never drove the board again"
    return stream.check.foreign, lockout


plans = st.dictionaries(st.integers(0, FUZZED_FRAMES - 1), st.lists(mutation, min_size=1, max_size=3), max_size=20)


@settings(max_examples=int(os.environ.get("FTL_FUZZ_EXAMPLES", "100")), deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(plans)
def test_fuzzed_frames_never_apply_a_command_the_host_did_not_send_nor_lock_it_out(plan):
    foreign, lockout = run_fuzzed(plan)
    assert foreign == 0  # CRC collisions: none can come from <= 3 flipped bits per frame
    assert lockout <= MAX_LOCKOUT_FRAMES


def test_the_worst_known_cases_recover_in_time():
    # a SYNC of another session, a far-ahead number inside the window, and a burst of stray bytes
    cases = [{3: [("sync", (0x1111, 9))]}, {5: [("bytes", protocol.command_frame(0x5A5A, 12, 2100, 2100))]},
             {0: [("drop", None)], 1: [("drop", None)], 2: [("bytes", bytes(range(1, 40)))]}]
    for plan in cases:
        foreign, lockout = run_fuzzed(plan)
        assert lockout <= MAX_LOCKOUT_FRAMES, plan


def sanitizer_runtime() -> list[str]:
    libraries = []
    for name in ("libasan.so", "libubsan.so"):
        found = subprocess.run([os.environ.get("CC", "cc"), f"-print-file-name={name}"], capture_output=True,
                               text=True).stdout.strip()
        if not found or not Path(found).is_file():
            return []
        libraries.append(str(Path(found).resolve()))
    return libraries


@pytest.mark.skipif(IN_SANITIZER, reason="this is the sanitized run itself")
def test_the_same_fuzzing_under_address_and_undefined_behaviour_sanitizers(tmp_path):
    runtime = sanitizer_runtime()
    if not runtime:
        pytest.skip("the C compiler has no AddressSanitizer/UBSan runtime (libasan.so, libubsan.so)")
    env = {**os.environ, "FTL_FIRMWARE_SANITIZE": "1", "LD_PRELOAD": ":".join(runtime),
           "ASAN_OPTIONS": "detect_leaks=0:abort_on_error=1", "UBSAN_OPTIONS": "print_stacktrace=1:halt_on_error=1",
           "FTL_CACHE_DIR": str(tmp_path / "cache"), "FTL_FUZZ_EXAMPLES": "60"}
    done = subprocess.run([sys.executable, "-m", "pytest", "-q", "-s", "-p", "no:cacheprovider", "-x", __file__,
                           "-k", "fuzzed or worst_known"], env=env, capture_output=True, text=True, timeout=600,
                          cwd=Path(__file__).resolve().parents[2])
    report = done.stdout + done.stderr
    found = [report.find(mark) for mark in ("Sanitizer", "runtime error:") if mark in report]
    assert not found, report[max(min(found) - 200, 0):min(found) + 3000]
    assert done.returncode == 0 and " passed" in done.stdout, report[-4000:]
