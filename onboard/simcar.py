"""The simulated car: the project's World in its own process, in real time, behind the car's own links.

The car's board is the firmware's protocol core (compiled for this machine,
:mod:`onboard.firmware_core`) on one end of a pty pair: the runtime
opens the other end as it would open the Arduino's ``/dev/ttyACM0``.  The
pulses the board applies drive the world's servo and ESC through the
calibration; every control period the car publishes what its camera sees on
a Unix socket (:mod:`onboard.sensor_stream`).  Run it as
``python -m onboard.simcar`` (it prints one JSON line with the pty and
socket paths) or through :class:`SimCar`, whose car ends with the process
that started it (``--parent``): a ``kill -9`` of ``ftl onboard`` leaves no car
running.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import select
import signal
import socket
import subprocess
import sys
import tempfile
import time
import tty
from pathlib import Path

from onboard.calibration import Calibration, load_calibration
from onboard.firmware_core import BoardCore
from onboard.sensor_stream import SensorMessage, encode
from vehicle_model.errors import LinkError
from vehicle_model.sensors import Sensor

TELEMETRY_PERIOD_S = 0.1
BOARD_TICK_S = 0.005
SENSORS = (Sensor.ODOMETRY, Sensor.DETECTOR, Sensor.STEREO_CAMERA, Sensor.PRIVILEGED_TRUTH)


def _write_all(fd: int, data: bytes) -> bool:
    """Write to the pty without blocking; False if the reader is not keeping up (the bytes are dropped)."""
    try:
        os.write(fd, data)
        return True
    except BlockingIOError:
        return False


def _end_with(parent_pid: int) -> None:
    """Have the kernel kill this process when ``parent_pid`` (its parent) dies (Linux; elsewhere the loop checks)."""
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass
    if os.getppid() != parent_pid:  # the parent died before the request took effect
        os._exit(0)


class EncoderWheel:
    """The simulated car's wheel encoder: the times its rising edges come at, from the car's speed.

    Parameters
    ----------
    metres_per_edge
        Distance per edge, m.
    """

    def __init__(self, metres_per_edge: float) -> None:
        self.metres_per_edge = metres_per_edge
        self._to_next = metres_per_edge  # m left to the next edge

    def edges(self, t0_s: float, dt_s: float, v0_mps: float, v1_mps: float) -> list[float]:
        """Edge times (s) while the speed goes linearly from ``v0_mps`` at ``t0_s`` to ``v1_mps`` ``dt_s`` later.

        One channel cannot tell the direction: backwards gives edges too.
        """
        v0, v1 = abs(v0_mps), abs(v1_mps)
        a = (v1 - v0) / dt_s
        times, travelled = [], 0.0
        total = 0.5 * (v0 + v1) * dt_s
        while travelled + self._to_next <= total:
            travelled += self._to_next
            self._to_next = self.metres_per_edge
            # solve v0 t + a t^2 / 2 = travelled for t in [0, dt]
            if abs(a) < 1e-12:
                t = travelled / v0
            else:
                t = (-v0 + math.sqrt(max(v0 * v0 + 2.0 * a * travelled, 0.0))) / a
            times.append(t0_s + min(max(t, 0.0), dt_s))
        self._to_next -= total - travelled
        return times


def run_car(scenario_name: str, seed: int, height_px: int, width_px: int, calibration: Calibration,
            socket_path: Path, announce: bool = True, duration_s: float | None = None,
            parent_pid: int | None = None) -> None:
    """Run the simulated car until killed, for ``duration_s``, or until process ``parent_pid`` ends."""
    if parent_pid is not None:
        _end_with(parent_pid)
    from onboard.eval_adapter import scenario_world

    world = scenario_world(scenario_name, height_px, width_px)
    # before the car announces itself: its first render and step compile (numba), which would stall the board
    world.reset(seed, SENSORS)
    world.step(calibration.command(calibration.steering_center_us, calibration.throttle_neutral_us, 0), SENSORS)
    obs = world.reset(seed, SENSORS)
    master, slave = os.openpty()
    tty.setraw(slave)
    os.set_blocking(master, False)
    server = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    server.bind(str(socket_path))
    server.listen(1)
    server.setblocking(False)
    if announce:
        print(json.dumps({"serial": os.ttyname(slave), "camera": str(socket_path), "pid": os.getpid()}), flush=True)
    period = world.config.control_period_s
    start = time.monotonic()
    board = BoardCore(0)

    def now_ms() -> int:
        return int((time.monotonic() - start) * 1000.0)

    wheel = EncoderWheel(calibration.encoder_m_per_edge) if calibration.encoder_m_per_edge is not None else None
    speed = obs.truth.vehicle.speed if obs.truth is not None else 0.0
    client: socket.socket | None = None
    unsent = b""  # the part of the newest frame the camera's reader has not taken yet
    k, applied = 0, (calibration.steering_center_us, calibration.throttle_neutral_us, 0, 0xFFFF)
    last_telemetry = 0.0
    _write_all(master, board.ready())
    while duration_s is None or k * period < duration_s:
        if parent_pid is not None and os.getppid() != parent_pid:
            return  # whoever started the car is gone
        if client is None:
            try:
                client, _ = server.accept()
                client.setblocking(False)
            except BlockingIOError:
                pass
        if client is not None and not unsent:  # a reader still busy with the last frame misses this one
            unsent = encode(SensorMessage(k, obs, applied))
        deadline = start + (k + 1) * period
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                break
            # wake at least every BOARD_TICK_S so the failsafe fires on time, as the firmware's loop does; the
            # camera's reader never holds the board up
            ready, writable, _ = select.select([master], [client] if client is not None and unsent else [], [],
                                               min(left, BOARD_TICK_S))
            if writable and client is not None:
                try:
                    unsent = unsent[client.send(unsent):]
                except BlockingIOError:
                    pass
                except OSError:
                    client, unsent = None, b""
            if ready:
                try:
                    data = os.read(master, 4096)
                except OSError:
                    data = b""
                for reply in board.receive(data, now_ms()):
                    _write_all(master, reply)
            board.tick(now_ms())
            if time.monotonic() - last_telemetry >= TELEMETRY_PERIOD_S:
                _write_all(master, board.telemetry_frame(now_ms()))
                last_telemetry = time.monotonic()
        board.tick(now_ms())
        state = board.telemetry(now_ms())
        applied = (state.steering_us, state.throttle_us, state.state, state.ms_since_valid)
        obs = world.step(calibration.command(*applied[:3]), SENSORS)
        if wheel is not None and obs.truth is not None:
            # the period just simulated, its edges stamped when they happened: the board has them at its end, as
            # it has the step's pulses (the world steps at the period's end)
            for edge_s in wheel.edges(k * period, period, speed, obs.truth.vehicle.speed):
                board.encoder_edge(int(edge_s * 1e6))
            speed = obs.truth.vehicle.speed
        k += 1


class SimCar:
    """A simulated car in its own process (a context manager; :meth:`kill` for a crash test).

    Parameters
    ----------
    scenario, seed
        What the car drives in.
    frame_size
        ``(height, width)`` of the frames its camera serves, px.
    calibration
        The car's calibration file (None: the defaults).
    """

    def __init__(self, scenario: str = "random-walk", seed: int = 0, frame_size: tuple[int, int] = (64, 128),
                 calibration: str | Path | None = None) -> None:
        self._dir = tempfile.TemporaryDirectory(prefix="ftl-simcar-")
        self.socket_path = Path(self._dir.name) / "camera.sock"
        command = [sys.executable, "-m", "onboard.simcar", "--scenario", scenario, "--seed", str(seed),
                   "--frame-size", f"{frame_size[0]}x{frame_size[1]}", "--socket", str(self.socket_path),
                   "--parent", str(os.getpid())]
        if calibration is not None:
            command += ["--calibration", str(calibration)]
        self.process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        line = self.process.stdout.readline() if self.process.stdout else ""
        if not line:
            err = self.process.stderr.read() if self.process.stderr else ""
            raise LinkError(f"the simulated car did not start: {err.strip().splitlines()[-1] if err else '?'}")
        info = json.loads(line)
        self.serial_port, self.pid = info["serial"], int(info["pid"])

    def kill(self) -> None:
        """Stop the car's process at once."""
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGKILL)
            self.process.wait()

    def close(self) -> None:
        """Stop the car and remove its socket."""
        self.kill()
        for stream in (self.process.stdout, self.process.stderr):
            if stream:
                stream.close()
        self._dir.cleanup()

    def __enter__(self) -> "SimCar":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def main(argv: list[str] | None = None) -> int:
    """``python -m onboard.simcar``."""
    parser = argparse.ArgumentParser(prog="python -m onboard.simcar", description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="random-walk")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--frame-size", default="64x128", help="HxW of the camera frames, px")
    parser.add_argument("--socket", required=True, help="Unix socket the camera stream is served on")
    parser.add_argument("--calibration", default=None)
    parser.add_argument("--duration", type=float, default=None)
    parser.add_argument("--parent", type=int, default=None, help="end when this process (the car's parent) ends")
    args = parser.parse_args(argv)
    height, width = (int(v) for v in args.frame_size.lower().split("x"))
    from vehicle_model.threads import limit_threads
    limit_threads(1)
    run_car(args.scenario, args.seed, height, width, load_calibration(args.calibration), Path(args.socket),
            duration_s=args.duration, parent_pid=args.parent)
    return 0


if __name__ == "__main__":
    sys.exit(main())
