"""The ATmega2560 build in simavr, its UART on a pty, driven by the Python link: PWM, the failsafe, the encoder."""

from __future__ import annotations

import shutil
import subprocess
import threading
import time
from pathlib import Path

import pytest

from onboard import protocol
from onboard.calibration import Calibration
from onboard.firmware_core import FIRMWARE_DIR
from onboard.link import SerialLink
from onboard.odometry import WheelOdometry
from vehicle_model.actuators import Command

MISSING = [tool for tool in ("avr-gcc", "avr-objcopy", "make") if shutil.which(tool) is None]
if not Path("/usr/include/simavr/sim_avr.h").exists():
    MISSING.append("libsimavr-dev")
pytestmark = pytest.mark.skipif(bool(MISSING), reason=f"AVR toolchain/simulator not installed ({', '.join(MISSING)});"
                                " apt-get install gcc-avr avr-libc simavr libsimavr-dev libelf-dev")


def start_board(build: Path, image: str, metres_per_edge: float = 0.02):
    """Run ``image`` in simavr; its pty and the events it reports: ``(t_ms, "pwm", channel, width)`` and
    ``(t_ms, "rx", 0, 0)`` (a frame delimiter received), every time emulated.  The process's stdin takes
    ``wheel <m/s>`` lines (the encoder)."""
    process = subprocess.Popen([str(build / "ftl_simavr"), str(build / image), str(metres_per_edge)],
                               stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
                               bufsize=1)
    events: list[tuple[float, str, int, int]] = []
    port = None
    for line in process.stdout:
        if line.startswith("pty "):
            port = line.split()[1]
            break
    assert port is not None

    def collect():
        for line in process.stdout:
            if line.startswith("pwm "):
                _, t_ms, channel, width = line.split()
                events.append((float(t_ms), "pwm", int(channel), int(width)))
            elif line.startswith("rx "):
                events.append((float(line.split()[1]), "rx", 0, 0))

    threading.Thread(target=collect, daemon=True).start()
    return process, port, events


@pytest.fixture(scope="module")
def build(tmp_path_factory):
    build = tmp_path_factory.mktemp("avr")
    subprocess.run(["make", "-s", "-C", str(FIRMWARE_DIR), "avr", "avr-test", "simavr", f"BUILD={build}"], check=True)
    return build


@pytest.fixture()
def emulated_board(build):
    process, port, events = start_board(build, "ftl_car.elf")
    yield port, events, process
    process.kill()
    process.wait()


@pytest.fixture()
def emulated_test_board(build):
    process, port, events = start_board(build, "ftl_car_test.elf")
    yield port, events
    process.kill()
    process.wait()


def pulses(events, channel: int) -> list[tuple[float, int]]:
    return [(t, w) for t, kind, ch, w in events if kind == "pwm" and ch == channel]


def test_the_emulated_board_applies_commands_and_fails_safe_250_ms_of_its_time_after_the_last(emulated_board):
    port, events, _ = emulated_board
    link = SerialLink(port, Calibration(arming_s=0.0))
    assert link.ready.version == protocol.PROTOCOL_VERSION and link.ready.reset_cause_name == "power-on"
    cal = Calibration()
    link.arm()
    for i in range(20):  # 15 Hz for 1.3 s, a new throttle each frame so each frame shows in the pulses
        link.send(Command(40.0, 20.0 + i))
        time.sleep(1 / 15)
        link.poll()
    last_rx = max(t for t, kind, _, _ in events if kind == "rx")
    time.sleep(0.6)
    link.poll()
    steer = [w for _, w in pulses(events, 0)]
    assert cal.steering_us(40.0) in steer and abs(cal.steering_us(40.0) - 1700) <= 1
    neutral_at = next(t for t, w in pulses(events, 1) if t > last_rx and w == cal.throttle_neutral_us)
    # emulated time: the failsafe fires 250 ms after the last frame; the next 50 Hz pulse shows it
    assert 250.0 <= neutral_at - last_rx <= 250.0 + 20.0 + 3.0
    assert link.board_state == "failsafe" and link.stats.board_frames_rejected == 0
    # latched: a valid command without ARM is counted, not applied
    link.send(Command(40.0, 30.0))
    time.sleep(0.1)
    link.poll()
    assert link.board_state == "failsafe" and link.telemetry.throttle_us == cal.throttle_neutral_us
    link.close()


def test_the_emulated_board_rejects_corrupted_frames(emulated_board):
    port, _, _ = emulated_board
    link = SerialLink(port, Calibration(arming_s=0.0))
    link.arm()
    link.send(Command(0.0, 10.0))
    good = protocol.command_frame(link.session, link.seq + 1, 1600, 1600)
    flipped = bytearray(good)
    flipped[4] ^= 0x01
    link.serial.write(bytes(flipped) + good[:4] + b"\x00" + good)
    time.sleep(0.15)  # less than the failsafe's 250 ms
    link.poll()
    link.close()
    t = link.telemetry
    assert t is not None and t.frames_rejected >= 2 and t.steering_us == 1600


def test_the_hardware_watchdog_resets_a_hung_loop_into_disarmed(emulated_test_board):
    port, events = emulated_test_board
    cal = Calibration()
    link = SerialLink(port, Calibration(arming_s=0.0))
    link.arm()
    for _ in range(10):
        link.send(Command(0.0, 30.0))
        time.sleep(1 / 15)
        link.poll()
    assert link.board_state == "running"
    link.serial.write(protocol.frame(bytes([protocol.MSG_TEST_HANG])))  # the test image's loop hangs
    time.sleep(0.05)
    hang_rx = max(t for t, kind, _, _ in events if kind == "rx")
    for _ in range(20):  # the host goes on sending: only the watchdog gets the board going again
        link.send(Command(0.0, 30.0))
        time.sleep(1 / 15)
        link.poll()
    assert link.stats.board_resets == 1 and link.last_ready is not None
    assert link.last_ready.reset_cause_name == "watchdog"
    assert link.board_state == "disarmed"  # re-synced, but it drives only after an explicit ARM
    throttle = pulses(events, 1)
    reset_at = next(t for t, w in throttle if t > hang_rx and w == cal.throttle_neutral_us)
    # emulated time: WDTO_120MS is 16K cycles of the 128 kHz watchdog oscillator (125 ms), then start-up and the
    # first 50 Hz pulse at neutral; the hardware PWM kept the last command's pulses while the loop hung
    assert 120.0 <= reset_at - hang_rx <= 125.0 + 20.0 + 15.0
    assert all(w == cal.throttle_neutral_us for t, w in throttle if t > reset_at)  # no drive without ARM
    link.arm()
    for _ in range(5):
        link.send(Command(0.0, 30.0))
        time.sleep(1 / 15)
        link.poll()
    assert link.board_state == "running" and link.telemetry.throttle_us == cal.throttle_us(30.0)
    link.close()


def telemetry_after(link: SerialLink, wait_s: float) -> protocol.Telemetry:
    """The board's newest telemetry after ``wait_s`` of polling (it sends one every 100 ms of its time)."""
    deadline = time.monotonic() + wait_s
    while time.monotonic() < deadline:
        link.poll()
        time.sleep(0.02)
    link.poll()
    assert link.telemetry is not None
    return link.telemetry


def test_the_emulated_board_counts_encoder_edges_on_int4_and_reports_their_period(emulated_board):
    port, _, process = emulated_board
    link = SerialLink(port, Calibration(arming_s=0.0))
    assert (link.telemetry is None or link.telemetry.odo_edges == 0)
    process.stdin.write("wheel 1.0\n")  # 0.02 m per edge: an edge every 20 ms of emulated time
    process.stdin.flush()
    t = telemetry_after(link, 1.0)
    # the runner's square wave has a whole number of cycles per half period; the board's clock counts 4 us
    assert abs(t.odo_period_us - 20_000) <= 8 and t.odo_edges >= 20
    assert WheelOdometry(Calibration(encoder_m_per_edge=0.02)).update(t).speed_mps == pytest.approx(1.0, abs=1e-3)
    process.stdin.write("wheel 2.5\n")
    process.stdin.flush()
    t = telemetry_after(link, 0.6)
    assert abs(t.odo_period_us - 8_000) <= 8
    process.stdin.write("wheel 0\n")
    process.stdin.flush()
    still = telemetry_after(link, 0.6)  # more than the board's 250 ms standstill time
    later = telemetry_after(link, 0.3)
    assert still.odo_period_us == 0 and later.odo_period_us == 0
    assert later.odo_edges == still.odo_edges > t.odo_edges  # the distance stays
    link.close()


def test_the_emulated_boards_calibration_mode_refuses_pulses_out_of_its_range_on_the_pins(emulated_board):
    port, events, _ = emulated_board
    link = SerialLink(port, Calibration(arming_s=0.0))
    cal = protocol.FLAG_CALIBRATE
    for _ in range(8):  # in calibration mode, a slow turn of the wheels
        link.send_pulses(1300, 1600, cal | protocol.FLAG_ARM)
        time.sleep(1 / 15)
        link.poll()
    assert link.board_state == "calibrate"
    refused_from = max(t for t, kind, _, _ in events if kind == "rx")
    for steer, throttle in [(1300, protocol.CAL_THROTTLE_MAX_US + 50), (950, 1600), (2050, 1600)] * 3:
        link.send_pulses(steer, throttle, cal)
        time.sleep(1 / 15)
        link.poll()
    time.sleep(0.1)
    link.poll()
    after = [(t, ch, w) for t, kind, ch, w in events if kind == "pwm" and t > refused_from]
    # what comes out: the last good pulses, then (the failsafe) neutral; never a refused one
    assert after and {w for _, ch, w in after if ch == 0} <= {1300, 1500} and {w for _, ch, w in after if ch == 1} <= \
        {1600, 1500}
    assert link.telemetry.frames_rejected >= 9  # each refused frame counted; then the failsafe
    assert link.board_state == "failsafe"  # nothing valid for 9 frames: the board neutralised on its own
    link.close()
