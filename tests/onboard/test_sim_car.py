"""The runtime on the simulated car, all real: car process, pty link, worker processes, zenoh, MCAP."""

from __future__ import annotations

import json
import math
import os
import signal
import socket
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from eval.episode.metrics import compute_metrics
from onboard.calibration import Calibration
from onboard.eval_adapter import trajectory_from_run
from onboard.link import SerialLink
from onboard.runlog import RunLog, read_run
from onboard.runtime import Onboard, OnboardSettings
from onboard.sensor_stream import StreamReceiver
from onboard.simcar import SimCar
from onboard.sources import SimCameraSource
from vehicle_model.errors import ConfigError, LinkError

FTL = [sys.executable, "-m", "ftl"]
TICK = 1.0 / 15.0


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def ftl(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run([*FTL, *args], capture_output=True, text=True, timeout=timeout)


def run_onboard(follower: str, duration: float, swaps=(), **settings):
    with SimCar("random-walk", 0) as car:
        link = SerialLink(car.serial_port, Calibration(), auto_arm=True)
        source = SimCameraSource(car.socket_path)
        onboard = Onboard(source, link, follower, settings=OnboardSettings(**{"safety": "none", **settings}),
                          meta={"scenario": "random-walk"}, keep_records=True)
        stats = onboard.run(duration, list(swaps))
        link.close()
        source.close()
    return onboard, stats


def test_a_swap_mid_drive_is_bumpless_and_logged_from_the_handover_tick(tmp_path):
    log = tmp_path / "run.mcap"
    done = ftl("onboard", "--vehicle", "sim", "--scenario", "random-walk", "--follower", "pursuit-kf-v1",
               "--swap-at", "2:mpc-v1", "--duration", "9", "--log", str(log), "--json", "--no-control")
    assert done.returncode == 0, done.stderr
    summary = json.loads(done.stdout)
    # (deadline misses are the machine's speed, not behaviour: benchmarks/onboard_loop.py measures them)
    (swap,) = summary["swaps"]
    assert (swap["from"], swap["to"], swap["shadow_ticks"]) == ("pursuit-kf-v1", "mpc-v1", 15)
    cal = Calibration()
    assert summary["max_command_step_rc"]["steering"] <= cal.steering_slew_rc_per_s * TICK + 1e-3
    assert summary["max_command_step_rc"]["throttle"] <= cal.throttle_fall_rc_per_s * TICK + 1e-3
    topics = read_run(log)
    followers = {m.tick: m.follower for m in topics["/mode"]}
    assert all(f == ("mpc-v1" if k >= swap["handover_tick"] else "pursuit-kf-v1") for k, f in followers.items())
    assert sum(1 for m in topics["/shadow"] if m.follower == "mpc-v1") >= 15
    metrics = compute_metrics(trajectory_from_run(topics))
    for key in ("success", "collisions", "distance_error_rms_m"):
        assert metrics[key] == summary[key]
    assert summary["link_frames_sent"] == summary["steps"] and summary["link_frames_rejected"]["by_board"] == 0
    assert max(m.throttle_us for m in topics["/command"]) > cal.throttle_neutral_us


def test_a_follower_that_raises_in_shadow_is_refused_and_the_running_one_keeps_driving():
    onboard, stats = run_onboard("pursuit-kf-v1", 4.0, [(0.5, "tests.onboard_followers:CreepsThenRaises")])
    assert not stats.swaps and not stats.trips
    (refused,) = stats.refused
    assert "deliberate failure" in refused["reason"]
    assert {m.follower for m in onboard.memory["/mode"]} == {"pursuit-kf-v1"}


def test_swaps_to_an_unknown_follower_are_refused_and_during_a_swap_they_queue_up_to_the_limit():
    with SimCar("random-walk", 0) as car:
        onboard = Onboard(SimCameraSource(car.socket_path), SerialLink(car.serial_port, Calibration(), auto_arm=True),
                          "pursuit-kf-v1", settings=OnboardSettings(max_queued_swaps=1, safety="none"))
        with pytest.raises(ConfigError, match="unknown follower 'mpc-v9'"):
            onboard.request_swap("mpc-v9")
        assert onboard.request_swap("mpc-v1") == "started"
        assert onboard.request_swap("l-psi-v1") == "queued"
        with pytest.raises(ConfigError, match="a swap to mpc-v1 is in progress .* and 1 more wait"):
            onboard.request_swap("pid-gap-v1")
        onboard.shutdown()
        assert [(a["to"], a["phase"]) for a in onboard.stats.abandoned] == [("mpc-v1", "building"),
                                                                           ("l-psi-v1", "queued")]


def test_a_hung_follower_trips_the_watchdog_within_k_ticks_and_the_car_stops():
    onboard, stats = run_onboard("tests.onboard_followers:HangsAfterWarmup", 6.0, watchdog_misses=3)
    (trip,) = stats.trips
    assert "missed 3 deadlines" in trip["cause"]
    commands = {m.tick: m for m in onboard.memory["/follower/command"]}
    last_answer = max(commands)
    assert trip["tick"] - last_answer <= 3 + 1
    modes = [m for m in onboard.memory["/mode"] if m.tick > trip["tick"]]
    assert modes and all(m.mode == "fallback" for m in modes)
    speed = [m.vehicle.speed for m in onboard.memory["/truth"]]
    assert max(speed) > 0.3 and speed[-1] < 0.02


def wait_for_control(endpoint: str, process: subprocess.Popen):
    from onboard.control import ControlClient

    for _ in range(150):
        try:
            return ControlClient("sim", endpoint, timeout_s=0.3)
        except LinkError:
            assert process.poll() is None, process.stderr.read()
            time.sleep(0.2)
    raise AssertionError("the runtime's control endpoint never came up")


def test_a_real_board_starts_disarmed_drives_once_the_operator_arms_and_brakes_when_the_runtime_is_killed():
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    with SimCar("random-walk", 0) as car:
        runtime = subprocess.Popen([*FTL, "onboard", "--vehicle", "serial", "--port", car.serial_port,
                                    "--camera", f"sim:{car.socket_path}", "--follower", "pursuit-kf-v1",
                                    "--control", endpoint, "--duration", "60"], stdout=subprocess.PIPE,
                                   stderr=subprocess.PIPE, text=True)
        client = wait_for_control(endpoint, runtime)
        time.sleep(1.0)
        status = client.call("status")
        assert status["mode"] == "disarmed" and status["board_state"] == "disarmed"  # no drive before an ARM
        assert client.call("estop", {"action": "release"})["ok"]   # the operator arms it (ftl estop --release)
        deadline = time.monotonic() + 5
        while client.call("status")["mode"] != "follow":
            assert time.monotonic() < deadline, client.call("status")
            time.sleep(0.1)
        time.sleep(2.0)
        client.close()
        runtime.send_signal(signal.SIGKILL)
        runtime.wait()
        sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        sock.connect(str(car.socket_path))
        receiver, seen = StreamReceiver(sock), []
        end = time.monotonic() + 1.0
        while time.monotonic() < end:
            seen += receiver.poll()
            time.sleep(0.01)
        sock.close()
    applied = [m.applied for m in seen]
    assert applied and applied[-1][:3] == (1500, 1500, 0)           # neutral, failsafe
    for steering_us, throttle_us, state, since_ms in applied:
        if since_ms > 250 + 10:                                      # the board's loop wakes every 5 ms
            assert (steering_us, throttle_us, state) == (1500, 1500, 0)
    assert any(state == 1 for _, _, state, _ in applied) or applied[0][3] > 250  # it was driving until the kill


def test_a_real_board_without_control_says_it_can_never_drive_and_still_summarises(tmp_path):
    log = tmp_path / "car.mcap"
    with SimCar("random-walk", 0) as car:
        done = ftl("onboard", "--vehicle", "serial", "--port", car.serial_port, "--camera",
                   f"sim:{car.socket_path}", "--follower", "pursuit-kf-v1", "--no-control", "--duration", "2",
                   "--log", str(log), "--json")
    assert done.returncode == 0, done.stderr            # the old runtime exited 2: "unknown scenario ''"
    assert "will never drive" in done.stderr
    summary = json.loads(done.stdout)
    assert summary["steps"] > 20 and summary["board_state"] == "disarmed" and "success" not in summary
    imported = ftl("import-onboard", str(log))
    assert imported.returncode == 2 and imported.stderr.count("\n") == 1 and "names no scenario" in imported.stderr
    bad = ftl("onboard", "--vehicle", "serial", "--port", "/dev/null", "--auto-arm", "--follower", "pursuit-kf-v1",
              "--no-control")
    assert bad.returncode == 2 and "--auto-arm is for --vehicle sim only" in bad.stderr


def children_of(pid: int) -> list[int]:
    found = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                status = open(f"/proc/{entry}/status").read()
            except OSError:
                continue
            if f"\nPPid:\t{pid}\n" in status:
                found.append(int(entry))
    return found


def alive(pid: int) -> bool:
    try:
        return "\nState:\tZ" not in open(f"/proc/{pid}/status").read()
    except OSError:
        return False


@pytest.mark.skipif(not os.path.isdir("/proc"), reason="reads the process table from /proc (Linux)")
def test_kill_9_of_the_runtime_takes_its_simulated_car_with_it():
    runtime = subprocess.Popen([*FTL, "onboard", "--vehicle", "sim", "--follower", "pursuit-kf-v1",
                                "--no-control", "--duration", "60"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 30
    cars: list[int] = []
    while not cars:
        assert time.monotonic() < deadline and runtime.poll() is None
        cars = [c for c in children_of(runtime.pid) if "onboard.simcar" in open(f"/proc/{c}/cmdline").read()]
        time.sleep(0.2)
    time.sleep(1.0)
    runtime.send_signal(signal.SIGKILL)
    runtime.wait()
    deadline = time.monotonic() + 3
    while alive(cars[0]):                                # the old car drove on forever
        assert time.monotonic() < deadline, "the simulated car outlived the runtime"
        time.sleep(0.05)


def test_sigterm_twice_still_gives_the_summary_and_a_complete_log(tmp_path):
    log = tmp_path / "run.mcap"
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    runtime = subprocess.Popen([*FTL, "onboard", "--vehicle", "sim", "--follower", "pursuit-kf-v1",
                                "--control", endpoint, "--duration", "60", "--log", str(log), "--json"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    client = wait_for_control(endpoint, runtime)
    deadline = time.monotonic() + 30
    while client.call("status")["tick"] < 20:  # the loop drives
        assert time.monotonic() < deadline
        time.sleep(0.1)
    client.close()
    runtime.send_signal(signal.SIGTERM)
    time.sleep(0.05)
    runtime.send_signal(signal.SIGTERM)                  # while it computes the summary: the old ftl died here
    out, err = runtime.communicate(timeout=60)
    assert runtime.returncode == 0, err
    assert json.loads(out)["steps"] >= 20
    records = read_run(log)
    assert records["/meta"] and len(records["/mode"]) >= 20


def test_a_port_that_answers_garbage_or_does_not_exist_is_refused():
    master, slave = os.openpty()
    stop = threading.Event()

    def babble():
        while not stop.is_set():
            os.write(master, b"\x13\x37garbage\x00" * 4)
            time.sleep(0.05)

    threading.Thread(target=babble, daemon=True).start()
    try:
        with pytest.raises(LinkError, match="no READY from the board"):
            SerialLink(os.ttyname(slave), Calibration(), ready_timeout_s=0.5)
    finally:
        stop.set()
    done = ftl("onboard", "--vehicle", "serial", "--port", "/dev/ttyFTL-missing", "--camera", "replay:x.h5",
               "--follower", "pursuit-kf-v1", "--no-control")
    assert done.returncode == 2 and "/dev/ttyFTL-missing: cannot open the serial port" in done.stderr
    assert "Traceback" not in done.stderr


@pytest.mark.parametrize("args, message", [
    (["--follower", "nope-v1"], "unknown follower 'nope-v1'"),
    (["--follower", "pursuit-kf-v1", "--swap-at", "3:nope-v1"], "unknown follower 'nope-v1'"),
    (["--follower", "pursuit-kf-v1", "--calibration", "CAL"], "unknown key 'servo_us'"),
    (["--follower", "pursuit-kf-v1", "--swap-at", "soon"], "--swap-at wants SECONDS:FOLLOWER"),
    (["--follower", "pursuit-kf-v1", "--control", "not an endpoint"], "zenoh endpoint 'not an endpoint' is not"),
])
def test_bad_onboard_input_is_one_line_and_exit_2(tmp_path, args, message):
    cal = tmp_path / "cal.yaml"
    cal.write_text("servo_us: 1500\n")
    control = [] if "--control" in args else ["--no-control"]
    done = ftl("onboard", *control, "--duration", "1", *[str(cal) if a == "CAL" else a for a in args])
    assert done.returncode == 2 and message in done.stderr and "Traceback" not in done.stderr


def test_swap_estop_status_and_the_deadman_over_zenoh(tmp_path):

    endpoint = f"tcp/127.0.0.1:{free_port()}"
    car = subprocess.Popen([*FTL, "onboard", "--follower", "pursuit-kf-v1", "--control", endpoint,
                            "--duration", "25", "--json"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        client = wait_for_control(endpoint, car)
        status = json.loads(ftl("status", "--connect", endpoint).stdout)
        assert status["ok"] and status["follower"] == "pursuit-kf-v1"
        bad = ftl("swap", "--to", "nope-v1", "--connect", endpoint)
        assert bad.returncode == 2 and "unknown follower 'nope-v1'" in bad.stderr
        assert ftl("swap", "--to", "mpc-v1", "--connect", endpoint).returncode == 0
        busy = ftl("swap", "--to", "l-psi-v1", "--connect", endpoint)  # during a swap: it waits its turn
        assert busy.returncode == 0 and json.loads(busy.stdout)["swap"]["state"] == "queued"
        deadline = time.monotonic() + 20
        while client.call("status")["follower"] != "mpc-v1":
            assert time.monotonic() < deadline
            time.sleep(0.2)
        for _ in range(5):              # teleop wins over the follower while fresh
            client.teleop(-30.0, 12.0)
            time.sleep(0.05)
        assert client.call("status")["mode"] == "teleop"
        time.sleep(0.4)
        assert client.call("status")["mode"] == "follow"
        unreachable = ftl("status", "--connect", f"tcp/127.0.0.1:{free_port()}")
        assert unreachable.returncode == 2 and "not reachable" in unreachable.stderr
        for _ in range(10):             # an operator attaches...
            client.heartbeat()
            time.sleep(0.1)
        assert client.call("status")["estop"] is None
        time.sleep(0.8)                 # ...and is lost
        assert client.call("status")["estop"].startswith("deadman")
        assert client.call("estop", {"action": "release"})["estop"] is None
        client.close()
    finally:
        car.send_signal(signal.SIGTERM)
        out, err = car.communicate(timeout=30)
    assert car.returncode == 0, err
    summary = json.loads(out)
    assert [s["to"] for s in summary["swaps"]] == ["mpc-v1", "l-psi-v1"]


def test_the_followers_odometry_is_the_boards_encoder_and_matches_the_simulated_cars_truth():
    onboard, _ = run_onboard("pursuit-kf-v1", 8.0)
    observations, truths = onboard.memory["/observation"], onboard.memory["/truth"]
    assert observations and {o.odometry for o in observations} == {"encoder"}
    # the tick's odometry is telemetry one or two ticks old (how old depends on the machine's load: the car
    # steps at the period's end): compare with the truth at whichever of the two it matches
    truth_at = {t.tick: t.vehicle for t in truths}
    moving = []
    for o in observations:
        then = [v for k in (1, 2) if (v := truth_at.get(o.tick - k)) is not None and v.speed > 0.3]
        if len(then) == 2:
            truth = min(then, key=lambda candidate: abs(o.speed_mps - candidate.speed))
            moving.append((o.speed_mps - truth.speed, o.yaw_rate_radps - truth.yaw_rate))
    assert len(moving) > 40
    speed_error, yaw_error = np.abs(np.array(moving)).T
    assert np.median(speed_error) < 0.12 and np.median(yaw_error) < 0.08  # m/s, rad/s (kinematic, no servo lag)
    xy = np.array([(t.vehicle.x, t.vehicle.y) for t in truths])
    path_m = float(np.sum(np.hypot(*np.diff(xy, axis=0).T)))
    assert path_m > 3.0 and abs(observations[-1].distance_m - path_m) < 0.05 * path_m


def test_on_a_walk_with_other_people_the_log_carries_them_and_the_trajectory_counts_them(tmp_path):
    # a crossing of tune-v2/train (the tuning suite: never a test suite's walk)
    from eval.episode.suites import suite_scenarios

    texts, _ = suite_scenarios("tune-v2/train")
    name = next(n for n in sorted(texts) if "/crossing-" in n)
    walk = tmp_path / "crossing.yaml"
    walk.write_text(texts[name])
    with SimCar(str(walk), 0) as car:
        link = SerialLink(car.serial_port, Calibration(), auto_arm=True)
        source = SimCameraSource(car.socket_path)
        log = RunLog(tmp_path / "run.mcap")
        onboard = Onboard(source, link, "pursuit-kf-v2", settings=OnboardSettings(), log=log,
                          meta={"scenario": str(walk)}, keep_records=True)
        onboard.run(6.0)
        log.close()
        link.close()
        source.close()
    records = read_run(tmp_path / "run.mcap")
    assert all(len(t.others) >= 1 for t in records["/truth"])
    assert any(len(s.people) >= 2 and {p.role for p in s.people} >= {"leader", "other"} for s in records["/scene"])
    trajectory = trajectory_from_run(records)
    assert len(trajectory.other_ids) == len(records["/truth"][0].others) and trajectory.others["present"].any()
    metrics = compute_metrics(trajectory)
    assert math.isfinite(metrics["min_distance_anyone_m"])
    assert metrics["min_distance_anyone_m"] <= metrics["min_distance_m"]
