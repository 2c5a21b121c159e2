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


def test_the_boards_ready_and_telemetry_decode_in_python():
    board = BoardCore(0)
    ready = p.decode(p.unframe(board.ready()[:-1]))
    assert ready == p.Ready(1, 1500, 1500, 1000, 900, 2100)
    assert board.telemetry(5) == p.Telemetry(0, 1500, 1500, 0, 0, 0xFFFF, p.STATE_FAILSAFE)


@given(st.integers(0, 0xFFFF), st.integers(900, 2100), st.integers(900, 2100))
def test_python_command_frames_are_applied_by_the_c_core(seq, steering_us, throttle_us):
    board = BoardCore(0)
    replies = board.receive(p.command_frame(seq, steering_us, throttle_us), 10)
    assert applied(board, 10) == (steering_us, throttle_us, "running")
    telemetry = p.FrameReader().feed(b"".join(replies))
    assert telemetry and telemetry[-1].seq == seq and telemetry[-1].frames_ok == 1


def corrupted_frames() -> dict[str, bytes]:
    good = p.command_frame(7, 1800, 1700)
    flipped = bytearray(good)
    flipped[3] ^= 0x10
    body = bytes([p.MSG_CMD]) + b"\x07\x00" + (1800).to_bytes(2, "little") + (1700).to_bytes(2, "little") + b"\x00"
    return {
        "bit flip": bytes(flipped),
        "truncated": good[:5] + b"\x00",
        "oversized": p.cobs_encode(body + bytes(40) + p.crc16(body + bytes(40)).to_bytes(2, "big")) + b"\x00",
        "wrong length": p.frame(body[:-1]),
        "unknown type": p.frame(b"\x07" + body[1:]),
        "pulse out of range": p.command_frame(8, 2500, 1700),
    }


@pytest.mark.parametrize("kind", list(corrupted_frames()))
def test_bad_frames_are_rejected_counted_and_never_applied(kind):
    board = BoardCore(0)
    board.receive(p.command_frame(1, 1600, 1550), 10)
    board.receive(corrupted_frames()[kind], 20)
    t = board.telemetry(30)
    assert (t.frames_ok, t.frames_rejected) == (1, 1)
    assert (t.steering_us, t.throttle_us) == (1600, 1550)
    # the host's reader rejects the same frames
    reader = p.FrameReader()
    assert reader.feed(corrupted_frames()[kind]) == [] or kind == "pulse out of range"


def test_replayed_and_older_frames_are_rejected_newer_ones_wrap_around():
    board = BoardCore(0)
    board.receive(p.command_frame(0xFFFE, 1600, 1500), 10)
    board.receive(p.command_frame(0xFFFE, 1900, 1900), 20)   # replay
    board.receive(p.command_frame(0xFFF0, 1900, 1900), 30)   # older
    assert applied(board, 30)[:2] == (1600, 1500)
    board.receive(p.command_frame(0x0003, 1700, 1600), 40)   # newer across the wrap
    assert applied(board, 40)[:2] == (1700, 1600)
    assert board.telemetry(40).frames_rejected == 2


def test_sync_starts_a_new_session_and_answers_ready():
    board = BoardCore(0)
    board.receive(p.command_frame(500, 1600, 1500), 10)
    replies = board.receive(p.sync_frame(), 20)
    assert isinstance(p.FrameReader().feed(replies[0])[0], p.Ready)
    board.receive(p.command_frame(3, 1700, 1500), 30)  # an older number is fine in the new session
    assert applied(board, 30)[0] == 1700


def test_failsafe_neutralises_after_250_ms_without_a_valid_frame():
    board = BoardCore(0)
    board.receive(p.command_frame(1, 1800, 1800), 100)
    board.tick(350)
    assert applied(board, 350) == (1800, 1800, "running")    # exactly 250 ms: not yet
    board.receive(p.command_frame(1, 1200, 1200), 351)         # a replay does not feed the watchdog
    board.tick(351)
    assert applied(board, 351) == (1500, 1500, "failsafe")
    board.receive(p.command_frame(2, 1600, 1600), 400)
    assert applied(board, 400) == (1600, 1600, "running")


def test_estop_latches_the_brake_until_rearmed():
    board = BoardCore(0)
    board.receive(p.command_frame(1, 1800, 1800, p.FLAG_ESTOP), 10)
    assert applied(board, 10) == (1500, 1000, "estop")
    board.receive(p.command_frame(2, 1800, 1800), 20)
    assert applied(board, 20) == (1500, 1000, "estop")
    board.tick(1000)  # silence does not release it either
    assert applied(board, 1000)[2] == "estop"
    board.receive(p.command_frame(3, 1800, 1800, p.FLAG_ARM), 1010)
    assert applied(board, 1010) == (1800, 1800, "running")


def link_to_a_board_on_a_pty(board: BoardCore, calibration=None):
    """A SerialLink to a pty whose other end announces ``board``'s READY until the link is up."""
    import os
    import threading
    import time

    from onboard.calibration import Calibration
    from onboard.link import SerialLink

    master, slave = os.openpty()
    stop = threading.Event()

    def serve_ready():
        while not stop.is_set():
            os.write(master, board.ready())
            time.sleep(0.05)

    server = threading.Thread(target=serve_ready, daemon=True)
    server.start()
    link = SerialLink(os.ttyname(slave), calibration or Calibration(), ready_timeout_s=2.0)
    stop.set()
    server.join()
    os.read(master, 4096)
    return link, master


def test_the_esc_is_held_at_neutral_while_it_arms():
    import time

    from onboard.calibration import Calibration
    from vehicle_model.actuators import Command

    link, _ = link_to_a_board_on_a_pty(BoardCore(0), Calibration(arming_s=0.3))
    assert link.send(Command(20.0, 50.0))[:2] == (1600, 1500)
    time.sleep(0.35)
    assert link.send(Command(20.0, 50.0))[:2] == (1600, 1750)
    assert link.send(Command(0.0, 50.0, True))[1] == 1000
    link.close()


def test_the_host_rejects_bad_and_replayed_telemetry_and_counts_it():
    import os
    import time

    board = BoardCore(0)
    link, master = link_to_a_board_on_a_pty(board)
    board.receive(p.command_frame(1, 1600, 1500), 10)
    old = board.telemetry_frame(10)
    board.receive(p.command_frame(2, 1700, 1500), 20)
    current = board.telemetry_frame(20)
    flipped = bytearray(current)
    flipped[6] ^= 0x04
    oversized = p.cobs_encode(bytes(range(1, 60))) + b"\x00"
    os.write(master, current + bytes(flipped) + current[:7] + b"\x00" + oversized + old)
    time.sleep(0.1)
    link.poll()
    assert link.telemetry is not None and link.telemetry.steering_us == 1700
    assert link.stats.frames_rejected == 4 and link.stats.frames_received >= 1
    link.close()
