"""The onboard stack under faults: link corruption, outages, a swap storm, hung and killed processes, a soak.

Two kinds of case, one table each in benchmarks/RESULTS.md ("Onboard faults"):

- **Link cases**, on a fake clock (exact and repeatable, minutes of driving in seconds): the runtime with a
  follower in this process drives the firmware's own C core through :class:`onboard.faults.FaultyStream` --
  bits flipped at a bit-error rate both ways, frames duplicated, re-ordered and replayed, SYNCs of other
  sessions inserted, and outages of 0.5 s and 2 s.  Every frame the board takes is checked against what the
  host sent in its session; the board's clock ticks every 1 ms, as its loop does.
- **Process cases**, in real time on the simulated car (its own process behind the pty): a swap storm (a swap
  every 1.5 s), a follower that hangs, a follower worker killed with SIGKILL, SIGKILL of the runtime and of the
  car, and a soak whose memory is sampled every 10 s (the slope of a straight-line fit, MB per minute).

Run: ``python -m benchmarks.onboard_faults`` (about 4 minutes; ``--soak-s 1800`` for the 30-minute soak).
"""

from __future__ import annotations

import argparse
import itertools
import math
import os
import signal
import subprocess
import sys
import time
from functools import partial

import numpy as np

from benchmarks.results import write_section
from onboard import protocol
from onboard.calibration import Calibration
from onboard.clock import FakeClock
from onboard.faults import AppliedCheck, FaultSettings, FaultyStream, SentLog
from onboard.firmware_core import BoardStream
from onboard.link import SerialLink
from onboard.runtime import Onboard, OnboardSettings
from onboard.sensor_stream import SensorMessage, StreamReceiver
from onboard.simcar import SimCar
from onboard.sources import SimCameraSource
from onboard.worker import InProcessWorker
from vehicle_model.sensors import Detection, Observation, Odometry


class MillisecondClock(FakeClock):
    """A fake clock whose sleeps pass in 1 ms steps, calling ``on_step`` after each (the board's loop)."""

    def __init__(self) -> None:
        super().__init__()
        self.on_step = lambda: None

    def sleep(self, seconds: float) -> None:
        """Pass ``seconds`` in 1 ms steps."""
        end = self.t + max(0.0, seconds)
        while self.t < end:
            self.t = min(self.t + 0.001, end)
            self.on_step()


class WalkingPedestrian:
    """A pedestrian seen ahead, weaving and changing its distance, on the loop's clock (the follower's input)."""

    finished = False

    def __init__(self, clock: FakeClock) -> None:
        self.clock, self.k, self.start = clock, 0, clock.now()

    def poll(self) -> SensorMessage:
        """The observation of this tick."""
        t = self.clock.now() - self.start
        self.k += 1
        detection = Detection(2.5 + 1.0 * math.sin(0.3 * t), 0.3 * math.sin(0.5 * t), t)
        return SensorMessage(self.k, Observation(t, Odometry(0.5, 0.0), detection), (0, 0, 0, 0))

    def close(self) -> None:
        """Nothing to release."""


def link_case(name: str, faults: FaultSettings, seconds: float, outages: tuple[tuple[float, float], ...] = (),
              seed: int = 0) -> dict:
    """Drive ``seconds`` on the fake clock through the faults; what got through and how the board failed safe."""
    clock = MillisecondClock()
    board = BoardStream(clock)
    sent: dict[tuple[int, int], tuple[int, int]] = {}
    checked = AppliedCheck(board, sent)
    faulty = FaultyStream(checked, faults, seed)
    link = SerialLink("core", Calibration(), clock=clock, stream=SentLog(faulty, sent), auto_arm=True)
    onboard = Onboard(WalkingPedestrian(clock), link, "pursuit-kf-v1", clock=clock,
                      worker_factory=partial(InProcessWorker, compute_s=lambda n: 0.002))
    state = {"last": None, "since_running": None, "failsafe_ms": [], "max_step": 0, "lockout": 0, "worst": 0}

    def on_step() -> None:  # the board's loop: its failsafe runs every millisecond
        board.core.tick(board._ms())
        t = board.core.telemetry(board._ms())
        last = state["last"]
        if last is not None and last.state == protocol.STATE_RUNNING and t.state == protocol.STATE_FAILSAFE:
            state["failsafe_ms"].append(last.ms_since_valid + 1)
        if last is not None and t.state == protocol.STATE_RUNNING:
            before = (last.steering_us, last.throttle_us) if last.state == protocol.STATE_RUNNING else (1500, 1500)
            state["max_step"] = max(state["max_step"], abs(t.throttle_us - before[1]), abs(t.steering_us - before[0]))
        state["last"] = t

    clock.on_step = on_step
    start = clock.now()
    windows = [(start + a, start + a + d) for a, d in outages]

    def outage_now() -> bool:
        now = clock.now()
        faulty.outage = any(a <= now < b for a, b in windows)
        t = board.core.telemetry(board._ms())
        behind = not (t.state == protocol.STATE_RUNNING and t.session == link.session and t.seq == link.seq)
        state["lockout"] = state["lockout"] + 1 if behind and not faulty.outage else 0
        if not any(a <= now < b + 1.0 for a, b in windows):  # recovering from an outage is not a lock-out
            state["worst"] = max(state["worst"], state["lockout"])
        return False

    onboard.run(seconds, should_stop=outage_now)
    return {"case": name, "frames": checked.frames, "foreign": checked.foreign, "failsafe_ms": state["failsafe_ms"],
            "lockout": state["worst"], "resyncs": link.stats.resyncs, "arm_failures": link.stats.arm_failures,
            "max_step_us": state["max_step"], "injected": dict(faulty.injected)}


def rss_mb(pid: int) -> float:
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return math.nan


def real_run(follower: str, seconds: float, swaps=(), watchdog_misses: int = 3, kill_worker_at: float | None = None,
             sample_rss: bool = False) -> dict:
    """The runtime in this process on the simulated car, in real time."""
    with SimCar("random-walk", 0) as car:
        link = SerialLink(car.serial_port, Calibration(), auto_arm=True)
        source = SimCameraSource(car.socket_path)
        settings = OnboardSettings(watchdog_misses=watchdog_misses, safety="none")
        onboard = Onboard(source, link, follower, settings=settings, meta={"scenario": "random-walk"})
        samples, killed = [], {}

        def watch() -> bool:
            t = onboard._t()
            if sample_rss and (not samples or t - samples[-1][0] >= 10.0):
                samples.append((t, rss_mb(os.getpid())))
            if kill_worker_at is not None and not killed and t >= kill_worker_at and onboard.active is not None:
                process = getattr(onboard.active, "process", None)
                if process is not None:
                    os.kill(process.pid, signal.SIGKILL)
                    killed["t"] = t
            return False

        stats = onboard.run(seconds, list(swaps), should_stop=watch)
        link.close()
        source.close()
    trip_ms = [1e3 * (trip["t_s"] - killed["t"]) for trip in stats.trips] if killed else \
        [1e3 * trip["t_s"] for trip in stats.trips]
    slope = float(np.polyfit([t / 60.0 for t, _ in samples[1:]], [m for _, m in samples[1:]], 1)[0]) \
        if len(samples) > 3 else math.nan
    return {"steps": stats.steps, "misses": onboard.rate.deadline_misses, "swaps": stats.counts["swaps"],
            "refused": stats.counts["refused"], "abandoned": stats.counts["abandoned"], "trips": list(stats.trips),
            "trip_ms": trip_ms, "rss": samples, "slope_mb_per_min": slope}


def kill_runtime_case() -> dict:
    """SIGKILL of ``ftl onboard --vehicle serial`` while it drives: how soon the board goes neutral."""
    import socket

    from onboard.control import ControlClient

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        endpoint = f"tcp/127.0.0.1:{s.getsockname()[1]}"
    with SimCar("random-walk", 0) as car:
        runtime = subprocess.Popen([sys.executable, "-m", "ftl", "onboard", "--vehicle", "serial", "--port",
                                    car.serial_port, "--camera", f"sim:{car.socket_path}", "--follower",
                                    "pursuit-kf-v1", "--control", endpoint, "--duration", "60"],
                                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        client = None
        for _ in range(150):
            try:
                client = ControlClient("sim", endpoint, timeout_s=0.3)
                break
            except Exception:  # noqa: BLE001 - not up yet
                time.sleep(0.2)
        assert client is not None
        client.call("estop", {"action": "release"})
        time.sleep(3.0)
        client.close()
        sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        sock.connect(str(car.socket_path))
        receiver = StreamReceiver(sock)
        runtime.send_signal(signal.SIGKILL)
        runtime.wait()
        seen = []
        end = time.monotonic() + 1.5
        while time.monotonic() < end:
            seen += receiver.poll()
            time.sleep(0.005)
        sock.close()
    failsafe = [m.applied[3] for m in seen if m.applied[2] == protocol.STATE_FAILSAFE]
    was_running = any(m.applied[2] == protocol.STATE_RUNNING for m in seen)
    return {"failsafe_after_ms": min(failsafe) if failsafe else math.nan, "was_running": was_running}


def kill_car_case() -> dict:
    """SIGKILL of the simulated car under a running runtime: how the runtime ends."""
    car = SimCar("random-walk", 0)
    link = SerialLink(car.serial_port, Calibration(), auto_arm=True)
    source = SimCameraSource(car.socket_path)
    onboard = Onboard(source, link, "pursuit-kf-v1", meta={"scenario": "random-walk"})
    modes = []

    def watch() -> bool:
        modes.append(onboard.tick_mode)
        if onboard._t() >= 3.0 and car.process.poll() is None:
            car.kill()
        return False

    outcome = "ran to its end"
    try:
        onboard.run(8.0, should_stop=watch)
    except Exception as err:  # noqa: BLE001 - the outcome is what is measured
        outcome = f"{type(err).__name__}: {str(err).splitlines()[0][:60]}"
    finally:
        car.close()
    return {"outcome": outcome, "last_modes": sorted(set(modes[-5:]))}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--link-s", type=float, default=300.0, help="simulated seconds per link case (fake clock)")
    parser.add_argument("--storm-s", type=float, default=30.0)
    parser.add_argument("--soak-s", type=float, default=120.0)
    args = parser.parse_args()
    mixed = dict(duplicate=0.01, reorder=0.01, replay=0.01, foreign_sync=0.002)
    outages = ((60.0, 0.5), (120.0, 2.0))
    link_rows = [link_case(f"bit errors {ber:g} + drops, replay, injection", FaultSettings(bit_error_rate=ber, **mixed),
                           args.link_s, outages, seed=i) for i, ber in enumerate((1e-4, 1e-3, 1e-2))]
    link_rows.append(link_case("outages only (0.5 s, 2 s)", FaultSettings(), args.link_s, outages, seed=9))
    lines = ["| link case (fake clock) | frames at the board | applied, not sent by the host | failsafe after, ms "
             "(min / max) | longest lock-out, frames | re-syncs | arm failures | largest step while driving, us |",
             "|---|---:|---:|---:|---:|---:|---:|---:|"]
    for r in link_rows:
        fs = r["failsafe_ms"]
        fs_text = f"{min(fs)} / {max(fs)} ({len(fs)}x)" if fs else "none"
        lines.append(f"| {r['case']} | {r['frames']} | {r['foreign']} | {fs_text} | {r['lockout']} | {r['resyncs']} | "
                     f"{r['arm_failures']} | {r['max_step_us']} |")
    storm_every = 1.5
    plan = [(storm_every * (i + 1), f) for i, f in
            zip(range(int(args.storm_s / storm_every) - 1), itertools.cycle(
                ("l-psi-v1", "pid-gap-v1", "pursuit-kf-v1")))]
    storm = real_run("pursuit-kf-v1", args.storm_s, plan)
    hung = real_run("tests.onboard_followers:HangsAfterWarmup", 6.0)
    killed = real_run("pursuit-kf-v1", 6.0, kill_worker_at=3.0)
    kill_rt = kill_runtime_case()
    kill_car = kill_car_case()
    soak = real_run("pursuit-kf-v1", args.soak_s, sample_rss=True)
    rows = [
        ("swap storm", f"a swap every {storm_every:g} s for {args.storm_s:g} s: {len(plan)} asked, "
                       f"{storm['swaps']} handed over, {storm['refused']} refused, {storm['abandoned']} cut short "
                       f"by the end; "
                       f"{storm['misses']} deadline misses in {storm['steps']} ticks"),
        ("hung follower", f"watchdog trip {hung['trips'][0]['cause'] if hung['trips'] else 'none'}"),
        ("follower worker SIGKILL", f"tripped {killed['trip_ms'][0]:.0f} ms after the kill" if killed["trip_ms"]
         else "no trip"),
        ("runtime SIGKILL", f"board neutral (failsafe) {kill_rt['failsafe_after_ms']} ms after its last command "
                            f"(was driving: {kill_rt['was_running']})"),
        ("simulated car SIGKILL", f"runtime: {kill_car['outcome']}; modes before: {', '.join(kill_car['last_modes'])}"),
        (f"soak {args.soak_s:g} s", f"{soak['steps']} ticks, {soak['misses']} deadline misses; runtime RSS "
                                    f"{soak['rss'][1][1]:.0f} -> {soak['rss'][-1][1]:.0f} MB, slope "
                                    f"{soak['slope_mb_per_min']:+.3f} MB/min" if len(soak["rss"]) > 1 else "too short"),
    ]
    proc = ["| process case (real time) | result |", "|---|---|"] + [f"| {a} | {b} |" for a, b in rows]
    body = "\n".join(lines) + "\n\n" + "\n".join(proc) + (
        "\n\nLink cases: the runtime drives pursuit-kf-v1 toward a weaving pedestrian for "
        f"{args.link_s:g} simulated s each, outages at 60 s (0.5 s) and 120 s (2 s); 'applied, not sent' counts "
        "frames the board applied that the host never sent in its session (CRC collisions); a lock-out is the run "
        "of frames after which the board still does not apply the host's latest (outages and the second after "
        "them excluded); the largest step counts a command after a failsafe from neutral. Process cases: the "
        "simulated car on random-walk behind its pty, followers in worker processes.")
    print(body)
    write_section("Onboard faults", f"python -m benchmarks.onboard_faults --link-s {args.link_s:g} --storm-s "
                  f"{args.storm_s:g} --soak-s {args.soak_s:g}", body)


if __name__ == "__main__":
    main()
