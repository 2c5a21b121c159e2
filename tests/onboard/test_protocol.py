"""The car link's wire format: the Python encoder, the firmware's C core compiled on this host, and their agreement."""

from __future__ import annotations

import binascii

import pytest
from hypothesis import given
from hypothesis import strategies as st

from onboard import protocol as p
from onboard.firmware_core import BoardCore


def applied(board: BoardCore, now_ms: int) -> tuple[int, int, str]:
    t = board.telemetry(now_ms)
    return t.steering_us, t.throttle_us, t.state_name


@given(st.binary(max_size=600))
def test_cobs_round_trips_and_leaves_no_zero_byte(data):
    encoded = p.cobs_encode(data)
    assert 0 not in encoded
    assert len(encoded) <= len(data) + len(data) // 254 + 1
    assert p.cobs_decode(encoded) == data


def test_crc_is_ccitt_false_by_its_published_check_value():
    # CRC-16/CCITT-FALSE of "123456789" is 0x29B1 (the catalogue's check value)
    assert p.crc16(b"123456789") == 0x29B1


@given(st.binary(min_size=1, max_size=64))
def test_the_c_crc_equals_binascii(data):
    from onboard.firmware_core import library

    assert library().ftl_crc16(data, len(data)) == binascii.crc_hqx(data, 0xFFFF)


SESSION = 0x1234


def armed(session: int = SESSION, seq: int = 0, now_ms: int = 0) -> BoardCore:
    """A board in ``session``, its window at ``seq``, armed by the host's first frame (seq + 1, neutral)."""
    board = BoardCore(now_ms)
    board.receive(p.sync_frame(session, seq), now_ms)
    board.receive(p.command_frame(session, seq + 1, 1500, 1500, p.FLAG_ARM), now_ms)
    assert board.telemetry(now_ms).state_name == "running"
    return board


def test_the_boards_ready_and_telemetry_decode_in_python():
    board = BoardCore(0)
    ready = p.decode(p.unframe(board.ready()[:-1]))
    assert ready == p.Ready(3, 1500, 1500, 1000, 900, 2100, p.RESET_POWER_ON, 0)
    assert board.telemetry(5) == p.Telemetry(0, 1500, 1500, 0, 0, 0xFFFF, p.STATE_DISARMED, 0, 0, 0, 0)
    assert BoardCore(0, p.RESET_WATCHDOG).telemetry(0).state_name == "disarmed"
    assert p.decode(p.unframe(BoardCore(0, p.RESET_WATCHDOG).ready()[:-1])).reset_cause_name == "watchdog"


def test_the_encoder_count_and_period_reach_the_telemetry_and_a_still_wheel_reads_zero_after_250_ms():
    board = BoardCore(0)
    board.encoder_edge(1_000)
    assert (board.telemetry(1).odo_edges, board.telemetry(1).odo_period_us) == (1, 0)  # one edge: no period yet
    for k in range(1, 11):  # 20 ms apart: 0.02 m per edge would be 1 m/s
        board.encoder_edge(1_000 + 20_000 * k)
    t = board.telemetry(201)
    assert (t.odo_edges, t.odo_period_us) == (11, 20_000)
    board.tick(201 + 250)  # the last edge at 201 ms: 250 ms later is not yet "still"
    assert board.telemetry(451).odo_period_us == 20_000
    board.tick(452)
    t = board.telemetry(452)
    assert (t.odo_edges, t.odo_period_us) == (11, 0)  # stood still; the distance stays
    board.encoder_edge(500_000)  # moving again: the first period spans the standstill
    board.encoder_edge(510_000)
    assert board.telemetry(510).odo_period_us == 10_000


def test_an_edge_stamped_inside_the_current_millisecond_is_not_taken_for_an_old_one():
    board = BoardCore(0)
    board.encoder_edge(99_100)
    board.encoder_edge(99_600)  # the us clock is 0.6 ms past the ms clock's 99
    board.tick(99)
    assert board.telemetry(99).odo_period_us == 500


def test_the_encoder_period_survives_the_microsecond_clock_wrapping():
    board = BoardCore(0)
    board.encoder_edge(0xFFFF_FF00)
    board.encoder_edge(0x0000_0100)  # 512 us later, across the wrap
    now_ms = 0x0000_0100 // 1000
    board.tick(now_ms)
    assert board.telemetry(now_ms).odo_period_us == 0x200


@given(st.integers(1, 0xFFFF), st.integers(0, 0xFFFF), st.integers(900, 2100), st.integers(900, 2100))
def test_python_command_frames_are_applied_by_the_c_core(session, seq, steering_us, throttle_us):
    board = BoardCore(0)
    replies = board.receive(p.sync_frame(session, seq - 1), 5)
    ready = p.FrameReader().feed(replies[0])[0]
    assert isinstance(ready, p.Ready) and ready.session == session
    replies = board.receive(p.command_frame(session, seq, steering_us, throttle_us, p.FLAG_ARM), 10)
    assert applied(board, 10) == (steering_us, throttle_us, "running")
    telemetry = p.FrameReader().feed(b"".join(replies))
    assert telemetry and telemetry[-1].seq == seq and telemetry[-1].frames_ok == 2
    assert telemetry[-1].session == session and telemetry[-1].rejected_in_row == 0


def corrupted_frames() -> dict[str, bytes]:
    good = p.command_frame(SESSION, 2, 1800, 1700)
    flipped = bytearray(good)
    flipped[3] ^= 0x10
    body = bytes([p.MSG_CMD]) + SESSION.to_bytes(2, "little") + b"\x02\x00" + (1800).to_bytes(2, "little") + \
        (1700).to_bytes(2, "little") + b"\x00"
    return {
        "bit flip": bytes(flipped),
        "truncated": good[:5] + b"\x00",
        "oversized": p.cobs_encode(body + bytes(40) + p.crc16(body + bytes(40)).to_bytes(2, "big")) + b"\x00",
        "wrong length": p.frame(body[:-1]),
        "unknown type": p.frame(b"\x07" + body[1:]),
        "pulse out of range": p.command_frame(SESSION, 2, 2500, 1700),
        "another session": p.command_frame(SESSION + 1, 2, 1800, 1700),
        "too far ahead": p.command_frame(SESSION, 2 + p.SEQ_WINDOW + 1, 1800, 1700),
        "a test-build frame": p.frame(bytes([p.MSG_TEST_HANG])),
    }


@pytest.mark.parametrize("kind", list(corrupted_frames()))
def test_bad_frames_are_rejected_counted_and_never_applied(kind):
    board = armed()
    board.receive(p.command_frame(SESSION, 2, 1600, 1550), 10)
    board.receive(corrupted_frames()[kind], 20)
    t = board.telemetry(30)
    assert (t.frames_ok, t.frames_rejected, t.rejected_in_row) == (3, 1, 1)
    assert (t.steering_us, t.throttle_us) == (1600, 1550)
    # the host's reader rejects the same frames (the well-formed ones are the board's to refuse)
    reader = p.FrameReader()
    assert reader.feed(corrupted_frames()[kind]) == [] or kind in (
        "pulse out of range", "another session", "too far ahead", "a test-build frame")


def test_replayed_older_and_far_ahead_frames_are_rejected_newer_ones_wrap_around():
    board = armed(seq=0xFFFC)                                                # applied 0xFFFD
    board.receive(p.command_frame(SESSION, 0xFFFE, 1600, 1500), 10)
    board.receive(p.command_frame(SESSION, 0xFFFE, 1900, 1900), 20)   # replay
    board.receive(p.command_frame(SESSION, 0xFFF0, 1900, 1900), 30)   # older
    board.receive(p.command_frame(SESSION, 0xFFFE + 0x7FFF, 1900, 1900), 35)  # far ahead: the old code applied it
    assert applied(board, 35)[:2] == (1600, 1500)
    board.receive(p.command_frame(SESSION, 0x0003, 1700, 1600), 40)   # 5 ahead, across the wrap
    assert applied(board, 40)[:2] == (1700, 1600)
    assert board.telemetry(40).frames_rejected == 3


def test_a_number_corrupted_ahead_locks_the_host_out_for_at_most_the_window():
    board = armed()                                                          # applied 1
    forged = 1 + p.SEQ_WINDOW                                                # the farthest a fault can take it
    board.receive(p.command_frame(SESSION, forged, 2100, 2100), 10)
    assert applied(board, 10)[:2] == (2100, 2100)
    locked_out = 0
    for seq in range(2, 40):                                                 # the host goes on counting
        board.receive(p.command_frame(SESSION, seq, 1600, 1600), 10 + seq)
        if applied(board, 10 + seq)[:2] != (1600, 1600):
            locked_out += 1
        else:
            break
    assert locked_out == p.SEQ_WINDOW and locked_out <= 15


def test_a_restarted_hosts_stale_frames_are_refused_after_its_sync():
    board = armed()
    stale = [p.command_frame(SESSION, seq, 2000, 2000) for seq in range(2, 6)]  # buffered before the restart
    board.receive(p.sync_frame(SESSION + 7, 0), 10)                          # the restarted host's new session
    for frame in stale:                                                      # the old code accepted these
        board.receive(frame, 20)
    assert applied(board, 20) == (1500, 1500, "disarmed")
    board.receive(p.command_frame(SESSION + 7, 1, 1600, 1600, p.FLAG_ARM), 30)
    assert applied(board, 30) == (1600, 1600, "running")


def test_a_sync_of_the_same_session_reanchors_the_window_and_keeps_the_board_running():
    board = armed()
    board.receive(p.command_frame(SESSION, 1 + p.SEQ_WINDOW, 1700, 1700), 10)  # the board is ahead of the host
    replies = board.receive(p.sync_frame(SESSION, 2), 20)
    assert isinstance(p.FrameReader().feed(replies[0])[0], p.Ready)
    board.receive(p.command_frame(SESSION, 3, 1600, 1600), 30)
    assert applied(board, 30) == (1600, 1600, "running")
    board.receive(p.command_frame(SESSION, 2, 1900, 1900), 40)               # behind the anchor: refused
    assert applied(board, 40)[:2] == (1600, 1600)


def test_the_board_drives_only_after_an_explicit_arm():
    board = BoardCore(0)
    board.receive(p.command_frame(SESSION, 1, 1800, 1800, p.FLAG_ARM), 5)   # no session yet: refused
    board.receive(p.sync_frame(SESSION, 1), 10)
    board.receive(p.command_frame(SESSION, 2, 1800, 1800), 20)
    assert applied(board, 20) == (1500, 1500, "disarmed")                   # valid, counted, not applied
    assert board.telemetry(20).frames_ok == 2
    board.receive(p.command_frame(SESSION, 3, 1800, 1800, p.FLAG_ARM), 30)
    assert applied(board, 30) == (1800, 1800, "running")


def test_failsafe_neutralises_after_250_ms_and_latches_until_rearmed():
    board = armed(now_ms=0)
    board.receive(p.command_frame(SESSION, 2, 1800, 1800), 100)
    board.tick(350)
    assert applied(board, 350) == (1800, 1800, "running")    # exactly 250 ms: not yet
    board.receive(p.command_frame(SESSION, 2, 1200, 1200), 351)        # a replay does not feed the failsafe
    board.tick(351)
    assert applied(board, 351) == (1500, 1500, "failsafe")
    board.receive(p.command_frame(SESSION, 3, 1600, 1600), 400)        # the old code resumed here
    assert applied(board, 400) == (1500, 1500, "failsafe")
    board.receive(p.command_frame(SESSION, 4, 1600, 1600, p.FLAG_ARM), 410)
    assert applied(board, 410) == (1600, 1600, "running")


def test_estop_latches_the_brake_until_rearmed():
    board = armed()
    board.receive(p.command_frame(SESSION, 2, 1800, 1800, p.FLAG_ESTOP), 10)
    assert applied(board, 10) == (1500, 1000, "estop")
    board.receive(p.command_frame(SESSION, 3, 1800, 1800), 20)
    assert applied(board, 20) == (1500, 1000, "estop")
    board.tick(1000)  # silence does not release it either
    assert applied(board, 1000)[2] == "estop"
    board.receive(p.command_frame(SESSION, 4, 1800, 1800, p.FLAG_ARM | p.FLAG_ESTOP), 1005)  # ARM with ESTOP: no
    assert applied(board, 1005)[2] == "estop"
    board.receive(p.command_frame(SESSION, 5, 1800, 1800, p.FLAG_ARM), 1010)
    assert applied(board, 1010) == (1800, 1800, "running")


def test_calibration_mode_is_entered_only_with_arm_and_refuses_pulses_outside_its_range_and_cap():
    board = BoardCore(0)
    board.receive(p.sync_frame(SESSION, 0), 0)
    cal = p.FLAG_CALIBRATE
    board.receive(p.command_frame(SESSION, 1, 1500, 1600, cal), 1)  # the flag without ARM: counted, not applied
    assert applied(board, 1) == (1500, 1500, "disarmed")
    board.receive(p.command_frame(SESSION, 2, 1200, 1600, cal | p.FLAG_ARM), 2)
    assert applied(board, 2) == (1200, 1600, "calibrate")
    lo, hi = p.CAL_PULSE_RANGE_US
    before = board.telemetry(3).frames_rejected
    for seq, (steer, throttle) in enumerate([(lo - 1, 1500), (hi + 1, 1500), (1500, p.CAL_THROTTLE_MAX_US + 1),
                                             (1500, lo - 1)], start=3):
        board.receive(p.command_frame(SESSION, seq, steer, throttle, cal), seq)
        assert applied(board, seq) == (1200, 1600, "calibrate")  # refused: the last good pulses stay out
    assert board.telemetry(7).frames_rejected == before + 4
    board.receive(p.command_frame(SESSION, 4, lo, p.CAL_THROTTLE_MAX_US, cal), 8)  # the edges of the range apply
    assert applied(board, 8) == (lo, p.CAL_THROTTLE_MAX_US, "calibrate")
    board.tick(8 + 251)  # the failsafe works as when driving
    assert applied(board, 8 + 251) == (1500, 1500, "failsafe")


def test_calibration_and_driving_never_turn_into_each_other_without_a_new_arm():
    board = armed()
    board.receive(p.command_frame(SESSION, 2, 1600, 1600, p.FLAG_CALIBRATE), 1)  # driving -> calibration: no
    assert applied(board, 1) == (1500, 1500, "disarmed")
    board.receive(p.command_frame(SESSION, 3, 1600, 1600, p.FLAG_CALIBRATE | p.FLAG_ARM), 2)
    assert applied(board, 2)[2] == "calibrate"
    board.receive(p.command_frame(SESSION, 4, 1600, 1600, 0), 3)  # calibration -> driving: no
    assert applied(board, 3) == (1500, 1500, "disarmed")
    board.receive(p.command_frame(SESSION, 5, 1600, 1600, p.FLAG_CALIBRATE | p.FLAG_ARM), 4)
    board.receive(p.command_frame(SESSION, 6, 1600, 1600, p.FLAG_CALIBRATE | p.FLAG_ESTOP), 5)
    assert applied(board, 5) == (1500, 1000, "estop")  # the e-stop brakes in calibration too
    board.receive(p.command_frame(SESSION, 7, 950, 2050, p.FLAG_ARM), 6)  # normal mode keeps its wider range
    assert applied(board, 6) == (950, 2050, "running")
