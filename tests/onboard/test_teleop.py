"""``ftl teleop``: key commands that decay, one operator at a time, and the real terminal UI driven in a pty
against a simulated car over zenoh (arming only on the operator's key, the deadman on close and on kill -9)."""

from __future__ import annotations

import fcntl
import json
import os
import pty
import re
import signal
import struct
import subprocess
import termios
import threading
import time

import pytest

from onboard.control import ControlClient
from onboard.teleop import DECAY_S, HOLD_S, KeyCommand
from tests.onboard.test_loop_logic import car
from tests.onboard.test_sim_car import FTL, free_port, wait_for_control
from vehicle_model.actuators import Command
from vehicle_model.errors import ConfigError


def test_a_keys_command_is_held_then_fades_to_zero_within_0_3_s_of_its_last_event():
    keys = KeyCommand()
    keys.steer(60.0, 0.0)
    keys.drive(20.0, 0.1)
    assert keys.value(0.1) == (60.0, 20.0) and keys.value(HOLD_S - 1e-9)[0] == 60.0
    assert keys.value((HOLD_S + DECAY_S) / 2)[0] == pytest.approx(30.0)  # half-way down the ramp
    assert keys.value(DECAY_S)[0] == 0.0 and keys.value(DECAY_S)[1] > 0.0  # the throttle's event came 0.1 s later
    assert keys.value(0.1 + DECAY_S + 1e-9) == (0.0, 0.0)
    assert keys.live(0.1 + DECAY_S - 1e-6) and not keys.live(0.1 + DECAY_S + 1e-9)
    keys.steer(500.0, 1.0)
    keys.drive(-5.0, 1.0)
    assert keys.value(1.0) == (100.0, 0.0)  # clamped to the RC ranges


def test_one_operator_at_a_time_and_a_lost_ones_claim_lapses_after_the_deadman():
    onboard, _, clock = car(deadman_s=0.5)
    assert onboard._operator_request({"action": "claim", "client": "a"}) == {"ok": True, "operator": "a"}
    with pytest.raises(ConfigError, match=r"another teleop client \(a\) is connected"):
        onboard._operator_request({"action": "claim", "client": "b"})
    onboard.teleop(Command(50.0, 30.0), "b")  # not the operator's: ignored, counted
    onboard.heartbeat("b")
    assert onboard.stats.counts["ignored_operator_messages"] == 2
    assert onboard.mux.output(clock.now()) == (Command(0.0, 0.0), "none")
    onboard.teleop(Command(50.0, 30.0), "a")
    assert onboard.mux.output(clock.now()) == (Command(50.0, 30.0), "teleop")
    clock.advance(0.6)  # a's heartbeat is lost: its claim lapses (and its deadman trips on the next tick)
    assert onboard._operator_request({"action": "claim", "client": "b"})["operator"] == "b"
    assert onboard._operator_request({"action": "leave", "client": "a"})["operator"] == "b"  # not a's to leave
    assert onboard._operator_request({"action": "leave", "client": "b"})["operator"] is None
    for bad, message in (({"action": "claim"}, "names no client"), ({"action": "grab", "client": "c"}, "grab")):
        with pytest.raises(ConfigError, match=message):
            onboard._operator_request(bad)


# -- the real UI in a pseudo-terminal -------------------------------------------------------------------------
ANSI = re.compile(r"\x1b\[[0-9;?<>=]*[ -/]*[@-~]|\x1b[()][0-9A-Za-z]|\x1b[=>78NOM]|\x1b\][^\x07\x1b]*(\x07|\x1b\\)")
KEY = {"up": b"\x1b[A", "R": b"R", "q": b"q", "space": b" ", "m": b"m"}


class Terminal:
    """``ftl teleop`` in a pseudo-terminal of 30 x 120: keys in, the screen's text (escapes stripped) out."""

    def __init__(self, *args: str) -> None:
        master, slave = pty.openpty()
        fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 30, 120, 0, 0))
        env = {**os.environ, "TERM": "xterm-256color", "COLUMNS": "120", "LINES": "30"}
        self.process = subprocess.Popen([*FTL, "teleop", *args], stdin=slave, stdout=slave, stderr=slave, env=env,
                                        start_new_session=True)
        os.close(slave)
        self.master, self.raw = master, bytearray()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        while True:
            try:
                data = os.read(self.master, 65536)
            except OSError:
                return
            if not data:
                return
            self.raw += data

    @property
    def text(self) -> str:
        return ANSI.sub("", self.raw.decode("utf-8", "replace"))

    def wait_for(self, pattern: str, timeout_s: float = 20.0) -> None:
        deadline = time.monotonic() + timeout_s
        while not re.search(pattern, self.text):
            assert self.process.poll() is None or re.search(pattern, self.text), \
                f"ftl teleop exited {self.process.returncode}: {self.text[-2000:]}"
            assert time.monotonic() < deadline, f"{pattern!r} not on the screen: {self.text[-2000:]}"
            time.sleep(0.05)

    def press(self, key: str) -> None:
        os.write(self.master, KEY[key])

    def close(self) -> None:
        if self.process.poll() is None:
            self.process.kill()
        self.process.wait(timeout=10)
        os.close(self.master)


def status_until(client: ControlClient, check, timeout_s: float = 10.0, during=None) -> dict:
    deadline = time.monotonic() + timeout_s
    while True:
        if during is not None:
            during()
        status = client.call("status")
        if check(status):
            return status
        assert time.monotonic() < deadline, status
        time.sleep(0.05)


def test_the_terminal_ui_arms_only_on_its_key_drives_by_keys_holds_one_operator_and_its_loss_stops_the_car(
        tmp_path):
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    car_process = subprocess.Popen([*FTL, "onboard", "--follower", "pursuit-kf-v1", "--control", endpoint,
                                    "--no-auto-arm", "--duration", "60", "--json", "--log", str(tmp_path / "run.mcap")],
                                   stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    terminals = []
    try:
        client = wait_for_control(endpoint, car_process)
        ui = Terminal("--connect", endpoint)
        terminals.append(ui)
        ui.wait_for(r"board\s+disarmed")
        time.sleep(1.5)  # the UI never arms by itself
        assert client.call("status")["board_state"] == "disarmed"
        ui.press("R")
        ui.wait_for(r"armed \(the board's telemetry confirms it\)")
        assert client.call("status")["board_state"] == "running"
        status_until(client, lambda s: s["mode"] == "teleop", during=lambda: ui.press("up"))
        for _ in range(15):  # held: the terminal's auto-repeat
            ui.press("up")
            time.sleep(1 / 30)
        # released: the key's command fades out (its timing: the KeyCommand test), teleop stops, the follower drives
        status_until(client, lambda s: s["mode"] == "follow")
        ui.press("m")  # manual: teleop (zero) all the time, the follower held off
        ui.wait_for("MANUAL: the follower is held off")
        status_until(client, lambda s: s["mode"] == "teleop")
        time.sleep(1.0)
        assert client.call("status")["mode"] == "teleop"
        ui.press("m")
        status_until(client, lambda s: s["mode"] == "follow")
        second = subprocess.run([*FTL, "teleop", "--connect", endpoint], capture_output=True, text=True, timeout=60)
        assert second.returncode == 2 and "another teleop client" in second.stderr
        ui.process.send_signal(signal.SIGKILL)  # the operator's terminal is lost
        status = status_until(client, lambda s: (s["estop"] or "").startswith("deadman"))  # its timing: test_loop_logic
        assert status["mode"] == "estop"
        ui2 = Terminal("--connect", endpoint)  # the lost one's claim has lapsed
        terminals.append(ui2)
        ui2.wait_for(r"e-stop\s+deadman")
        ui2.press("R")
        ui2.wait_for(r"armed \(the board's telemetry confirms it\)")
        assert client.call("status")["estop"] is None
        ui2.press("q")  # quitting e-stops the car at once
        ui2.process.wait(timeout=20)
        assert ui2.process.returncode == 0
        assert client.call("status")["estop"] == "deadman: teleop closed"
        client.close()
    finally:
        for terminal in terminals:
            terminal.close()
        car_process.send_signal(signal.SIGTERM)
        out, err = car_process.communicate(timeout=30)
    assert car_process.returncode == 0, err
    from onboard.runlog import read_run

    commands = read_run(tmp_path / "run.mcap")["/command"]
    teleop = [c for c in commands if c.source == "teleop"]
    assert teleop and max(c.throttle for c in teleop) > 10.0
    assert json.loads(out)["steps"] > 100
