"""The ATmega2560 build in simavr, its UART on a pty, driven by the Python link: PWM widths and the failsafe."""

from __future__ import annotations

import shutil
import subprocess
import threading
import time
from pathlib import Path

import pytest

from onboard.calibration import Calibration
from onboard.firmware_core import FIRMWARE_DIR
from onboard.link import SerialLink
from vehicle_model.actuators import Command

MISSING = [tool for tool in ("avr-gcc", "avr-objcopy", "make") if shutil.which(tool) is None]
if not Path("/usr/include/simavr/sim_avr.h").exists():
    MISSING.append("libsimavr-dev")
pytestmark = pytest.mark.skipif(bool(MISSING), reason=f"AVR toolchain/simulator not installed ({', '.join(MISSING)});"
                                " apt-get install gcc-avr avr-libc simavr libsimavr-dev libelf-dev")


@pytest.fixture(scope="module")
def emulated_board(tmp_path_factory):
    build = tmp_path_factory.mktemp("avr")
    subprocess.run(["make", "-s", "-C", str(FIRMWARE_DIR), "avr", "simavr", f"BUILD={build}"], check=True)
    process = subprocess.Popen([str(build / "ftl_simavr"), str(build / "ftl_car.elf")], stdout=subprocess.PIPE,
                               stderr=subprocess.DEVNULL, text=True, bufsize=1)
    pulses: list[tuple[float, int, int]] = []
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
                pulses.append((float(t_ms), int(channel), int(width)))

    threading.Thread(target=collect, daemon=True).start()
    yield port, pulses
    process.kill()
    process.wait()


def test_the_emulated_board_applies_commands_and_fails_safe_after_250_ms(emulated_board):
    port, pulses = emulated_board
    link = SerialLink(port, Calibration(arming_s=0.0))
    assert link.ready.version == 1
    cal = Calibration()
    for i in range(20):  # 15 Hz for 1.3 s, a new throttle each frame so each frame shows in the pulses
        link.send(Command(40.0, 20.0 + i))
        time.sleep(1 / 15)
        link.poll()
    last_width = cal.throttle_us(20.0 + 19)
    time.sleep(0.6)
    link.poll()
    link.close()
    steer = [w for _, ch, w in pulses if ch == 0]
    assert cal.steering_us(40.0) in steer and abs(cal.steering_us(40.0) - 1700) <= 1
    throttle = [(t, w) for t, ch, w in pulses if ch == 1]
    applied_at = next(t for t, w in throttle if w == last_width)
    neutral_at = next(t for t, w in throttle if t > applied_at and w == 1500)
    # the last frame arrived within one PWM period before its first pulse; the failsafe fires 250 ms later
    assert 250.0 - 20.0 <= neutral_at - applied_at <= 250.0 + 20.0 + 20.0
    assert link.telemetry is not None and link.telemetry.state_name == "failsafe"
    assert link.stats.board_frames_rejected == 0


def test_the_emulated_board_rejects_corrupted_frames(emulated_board):
    from onboard import protocol

    port, _ = emulated_board
    link = SerialLink(port, Calibration(arming_s=0.0))
    link.send(Command(0.0, 10.0))
    good = protocol.command_frame(link.seq + 1, 1600, 1600)
    flipped = bytearray(good)
    flipped[4] ^= 0x01
    link.serial.write(bytes(flipped) + good[:4] + b"\x00" + good)
    time.sleep(0.3)
    link.poll()
    link.close()
    t = link.telemetry
    assert t is not None and t.frames_rejected >= 2 and t.steering_us == 1600
