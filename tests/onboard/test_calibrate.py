"""``ftl calibrate`` against the simulated car's board (the firmware's own core behind a pty), answered on stdin:
the file it writes, bad answers asked again, and a stop, an end of input or kill -9 leaving the old file whole."""

from __future__ import annotations

import signal
import subprocess
import time

import pytest

from onboard.calibration import Calibration, calibration_yaml, load_calibration
from onboard.simcar import SimCar
from tests.onboard.test_sim_car import FTL

OLD = Calibration(steering_center_us=1490, steering_left_us=1950, steering_right_us=1050, arming_s=1.0,
                  encoder_m_per_edge=0.031)


@pytest.fixture()
def old_file(tmp_path):
    path = tmp_path / "car.yaml"
    path.write_text(calibration_yaml(OLD, "the car before"))
    return path


def calibrate(port: str, path, answers: list[str], timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run([*FTL, "calibrate", "--port", port, "--calibration", str(path)],
                          input="".join(a + "\n" for a in answers), capture_output=True, text=True, timeout=timeout)


def test_calibrate_steps_the_pulses_and_writes_what_the_operator_kept(old_file):
    answers = ["yes",                      # the wheels are up
               "no", "yes",                # the ESC armed only after a second, longer hold
               "+30", "straight?", "",     # centre: 1490 + 30; a bad answer is asked again
               "1900", "ok",               # full left
               "2500", "1100", "ok",       # full right: 2500 us is refused by the calibration mode, then 1100
               "+200", "ok",               # creep: 1580 + 200 is over the cap: refused, 1580 kept
               "yes",                      # the wheels turn forward
               "1400", "1950"]             # full throttle: below the creep pulse is refused
    with SimCar("random-walk", 0) as car:
        done = calibrate(car.serial_port, old_file, answers)
    assert done.returncode == 0, done.stderr + done.stdout
    assert "not understood: 'straight?'" in done.stdout
    assert "refused: steering pulse 2500 us is outside 1000-2000 us" in done.stdout
    assert "refused: throttle pulse 1780 us is outside 1000-1650 us" in done.stdout
    assert "must lie above the creep pulse 1580 us" in done.stdout
    new = load_calibration(old_file)
    assert (new.steering_center_us, new.steering_left_us, new.steering_right_us) == (1520, 1900, 1100)
    assert (new.throttle_neutral_us, new.throttle_full_us, new.throttle_brake_us, new.arming_s) == (1500, 1950,
                                                                                                      1000, 2.0)
    assert new.encoder_m_per_edge == OLD.encoder_m_per_edge  # what calibrate does not measure is kept
    assert not list(old_file.parent.glob(".*partial"))


@pytest.mark.parametrize("answers, message", [
    (["yes", "yes", "+10", "q"], "stopped by the operator"),
    (["yes", "yes", "+10"], "the input ended"),
    (["no"], "with the wheels up only"),
    (["yes", "yes", "", "", "", "", "no"], "turns the wheels backwards"),
])
def test_a_stopped_or_unsafe_calibration_leaves_the_old_file_untouched(old_file, answers, message):
    before = old_file.read_bytes()
    with SimCar("random-walk", 0) as car:
        done = calibrate(car.serial_port, old_file, answers)
    assert done.returncode == 2 and message in done.stderr and "Traceback" not in done.stderr
    assert old_file.read_bytes() == before


def test_kill_9_in_the_middle_of_a_calibration_leaves_the_old_file_whole(old_file):
    before = old_file.read_bytes()
    with SimCar("random-walk", 0) as car:
        process = subprocess.Popen([*FTL, "calibrate", "--port", car.serial_port, "--calibration", str(old_file)],
                                   stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        process.stdin.write("yes\nyes\n+40\n")
        process.stdin.flush()
        time.sleep(3.0)
        process.send_signal(signal.SIGKILL)
        process.wait(timeout=10)
    assert old_file.read_bytes() == before and not list(old_file.parent.glob(".*partial"))


def test_calibrate_needs_a_file_to_write():
    done = subprocess.run([*FTL, "calibrate", "--port", "/dev/null"], capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and "give --out FILE" in done.stderr
