"""The host trusts the board's telemetry, not its own intent: arming confirmed and retried, re-syncs after
rejections and resets, stale telemetry named.  The board's C core runs in this process on a fake clock behind a
stream that drops or corrupts on demand, so every case is exact and no assertion depends on this machine's load."""

from __future__ import annotations

from onboard import protocol
from onboard.calibration import Calibration
from onboard.clock import FakeClock
from onboard.faults import FaultyStream
from onboard.firmware_core import BoardStream
from onboard.link import ARM_TIMEOUT_S, STALE_S, SerialLink
from vehicle_model.actuators import Command

PERIOD = 1.0 / 15.0


class DropArm:
    """A stream that loses the first ``lost`` frames carrying the ARM flag (the rest cross)."""

    def __init__(self, inner: BoardStream, lost: int) -> None:
        self.inner, self.lost = inner, lost

    def write(self, data: bytes) -> int:
        body = protocol.unframe(bytes(data)[:-1])
        message = protocol.decode(body) if body else None
        if isinstance(message, protocol.Command) and message.flags & protocol.FLAG_ARM and self.lost:
            self.lost -= 1
            return len(data)
        return self.inner.write(data)

    def read(self, size: int) -> bytes:
        return self.inner.read(size)

    def close(self) -> None:
        pass


AHEAD = Command(10.0, 20.0)


def drive(link: SerialLink, clock: FakeClock, ticks: int, command: Command = AHEAD) -> None:
    for _ in range(ticks):
        link.send(command)
        link.poll()
        clock.advance(PERIOD)


def link_on(stream, clock, **kwargs) -> SerialLink:
    return SerialLink("core", Calibration(arming_s=0.0), clock=clock, stream=stream, **kwargs)


def test_an_arm_whose_frames_are_lost_is_retried_until_telemetry_confirms_it():
    clock = FakeClock()
    board = BoardStream(clock)
    link = link_on(DropArm(board, lost=5), clock)
    link.arm()
    drive(link, clock, 3)
    assert board.applied().state_name == "disarmed" and link.arm_pending  # the old link gave up after 3 frames
    drive(link, clock, 4)
    assert board.applied().state_name == "running" and not link.arm_pending
    assert link.board_state == "running" and link.stats.arm_failures == 0


def test_an_arm_never_confirmed_is_dropped_and_counted_after_its_timeout():
    clock = FakeClock()
    board = BoardStream(clock)
    link = link_on(DropArm(board, lost=10_000), clock)
    link.arm()
    drive(link, clock, int(ARM_TIMEOUT_S / PERIOD) + 3)
    assert not link.arm_pending and link.stats.arm_failures == 1
    assert board.applied().state_name == "disarmed" and link.board_state == "disarmed"


def test_a_board_ahead_of_the_host_is_resynced_within_a_few_frames():
    clock = FakeClock()
    board = BoardStream(clock)
    link = link_on(board, clock)
    link.arm()
    drive(link, clock, 5)
    # a frame the CRC let through, far ahead (the window's end): the board now refuses the host's next numbers
    board.write(protocol.command_frame(link.session, link.seq + protocol.SEQ_WINDOW, 1500, 1500))
    locked_out = 0
    for _ in range(30):
        link.send(Command(10.0, 20.0))
        link.poll()
        clock.advance(PERIOD)
        if board.applied().seq != link.seq:
            locked_out += 1
        elif locked_out:
            break
    assert 1 <= locked_out <= protocol.RESYNC_AFTER + 2 and link.stats.resyncs >= 1
    assert board.applied().state_name == "running"  # a re-sync of the same session does not disarm


def test_a_board_that_resets_is_resynced_and_stays_disarmed_until_armed():
    clock = FakeClock()
    board = BoardStream(clock)
    link = link_on(board, clock)
    link.arm()
    drive(link, clock, 5)
    board.reset(protocol.RESET_WATCHDOG)
    drive(link, clock, 5)
    assert link.stats.board_resets == 1 and link.stats.resyncs >= 1
    assert board.core.telemetry(0).session == link.session
    assert board.applied().state_name == "disarmed" and link.board_state == "disarmed"
    link.arm()
    drive(link, clock, 3)
    assert board.applied().state_name == "running"


def test_with_auto_arm_a_latched_failsafe_is_rearmed_by_the_link():
    clock = FakeClock()
    board = BoardStream(clock)
    stream = FaultyStream(board)
    link = link_on(stream, clock, auto_arm=True)
    drive(link, clock, 5)
    assert board.applied().state_name == "running"
    stream.outage = True
    drive(link, clock, 8)  # 0.53 s: the board's failsafe latches
    assert board.applied().state_name == "failsafe" and link.board_state == "stale"
    stream.outage = False
    drive(link, clock, 4)
    assert board.applied().state_name == "running"


def test_telemetry_older_than_stale_s_is_named_stale_and_applies_nothing():
    clock = FakeClock()
    board = BoardStream(clock)
    stream = FaultyStream(board)
    link = link_on(stream, clock)
    drive(link, clock, 2)
    assert link.board_state == "disarmed" and link.applied() is not None
    stream.outage = True
    clock.advance(STALE_S + 0.01)
    link.poll()
    assert link.board_state == "stale" and link.applied() is None


def test_the_host_rejects_bad_and_replayed_telemetry_and_counts_it():
    clock = FakeClock()
    board = BoardStream(clock)
    link = link_on(board, clock)
    link.arm()
    drive(link, clock, 2)
    old = board.core.telemetry_frame(0)
    drive(link, clock, 2)
    current = board.core.telemetry_frame(0)
    link.poll()
    rejected = link.stats.frames_rejected
    flipped = bytearray(current)
    flipped[6] ^= 0x04
    oversized = protocol.cobs_encode(bytes(range(1, 60))) + b"\x00"
    board.inject(current + bytes(flipped) + current[:7] + b"\x00" + oversized + old)
    link.poll()
    assert link.telemetry is not None and link.telemetry.seq == link.seq
    assert link.stats.frames_rejected - rejected == 4


def test_the_esc_is_held_at_neutral_while_it_arms():
    clock = FakeClock()
    link = SerialLink("core", Calibration(arming_s=0.3), clock=clock, stream=BoardStream(clock))
    assert link.send(Command(20.0, 50.0))[:2] == (1600, 1500)
    clock.advance(0.35)
    assert link.send(Command(20.0, 50.0))[:2] == (1600, 1750)
    assert link.send(Command(0.0, 50.0, True))[1] == 1000
