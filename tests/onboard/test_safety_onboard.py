"""The TTC brake on the simulated car, all real: detector v2 in its own worker on the car's frames, the brake pulse
on the link without the e-stop flag, its interventions in the MCAP log, and a dead filter braking."""

from __future__ import annotations

import os
import signal

from onboard.calibration import Calibration
from onboard.link import SerialLink
from onboard.runlog import RunLog, read_run
from onboard.runtime import Onboard, OnboardSettings
from onboard.simcar import SimCar
from onboard.sources import SimCameraSource

STRAIGHT = "tests.onboard_followers:DrivesStraight"


def drive(tmp_path, safety: str, seconds: float = 7.0, kill_filter_at: float | None = None):
    """DrivesStraight toward the person standing at 12 o'clock (stand-12), logged; the run's records."""
    with SimCar("stand-12", 0) as car:
        link = SerialLink(car.serial_port, Calibration(), auto_arm=True)
        source = SimCameraSource(car.socket_path)
        log = RunLog(tmp_path / f"{safety}.mcap")
        onboard = Onboard(source, link, STRAIGHT, settings=OnboardSettings(safety=safety), log=log,
                          meta={"scenario": "stand-12"}, keep_records=True)
        stop = None
        if kill_filter_at is not None:
            killed = {"done": False}

            def stop() -> bool:
                if not killed["done"] and onboard.k / 15.0 >= kill_filter_at:
                    os.kill(onboard.safety.worker.process.pid, signal.SIGKILL)
                    killed["done"] = True
                return False
        onboard.run(seconds, should_stop=stop)
        log.close()
        link.close()
        source.close()
    return onboard, read_run(tmp_path / f"{safety}.mcap")


def test_the_ttc_brake_stops_a_follower_driving_into_a_person_and_shows_in_the_log(tmp_path):
    from eval.episode.metrics import compute_metrics
    from onboard.eval_adapter import trajectory_from_run

    without, alone = drive(tmp_path, "none", seconds=12.0)  # time to reach them on a loaded machine too
    assert compute_metrics(trajectory_from_run(alone))["collisions"] >= 1  # straight into them
    assert alone["/meta"][0].safety == "none" and [e.reason for e in alone["/events/safety"]] == ["off"]
    onboard, records = drive(tmp_path, "ttc")
    assert records["/meta"][0].safety == "ttc"
    events = records["/events/safety"]
    assert {e.reason for e in events} >= {"stale"}  # braked while detector v2 loaded
    seen = [e for e in events if e.reason in ("ttc", "cannot-stop", "ghost")]
    assert seen and {e.action for e in seen} <= {"limit", "brake"} and all(0 < e.forward_m < 4 for e in seen)
    assert compute_metrics(trajectory_from_run(records))["collisions"] == 0
    assert not any(c.flags & 0x01 or c.emergency_stop for c in records["/command"])  # never the latched e-stop
    assert {m.mode for m in records["/mode"]} <= {"follow", "idle", "disarmed"}  # no latch, no operator needed
    assert onboard.stats.counts["safety_brake"] + onboard.stats.counts["safety_limit"] >= len(events)
    # a real car's log has no truth: its interventions still count, as runs of ticks as in a trajectory
    from onboard.eval_adapter import metrics_without_truth

    counted = metrics_without_truth({k: v for k, v in records.items() if k != "/truth"})[0]
    ticks = sorted(e.tick for e in events if e.action in ("limit", "brake"))
    assert counted["safety_interventions"] == 1 + sum(b - a > 1 for a, b in zip(ticks, ticks[1:]))


def test_a_dead_safety_filter_brakes(tmp_path):
    onboard, records = drive(tmp_path, "ttc", seconds=5.0, kill_filter_at=2.5)
    dead = [e for e in records["/events/safety"] if e.reason == "dead"]
    assert dead and all(e.action == "brake" for e in dead)
    after = [c for c in records["/command"] if c.tick > dead[0].tick and c.source == "follower"]
    # the ESC's brake pulse, unlatched (no e-stop flag: the board stays running)
    assert after and all(c.throttle_us == Calibration().throttle_brake_us and c.flags == 0 for c in after)
    assert records["/link"][-1].board_state == "running"
