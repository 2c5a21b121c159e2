"""The onboard loop's logic on a fake clock, in milliseconds: skip-ahead, arming, swap phases, the watchdog,
the deadman and the board's failsafe.  The followers and the board's C core really run (in this process); only
time is simulated, so every deadline is exact and no assertion depends on the machine's speed."""

from __future__ import annotations

import math
from functools import partial

import pytest

from onboard.calibration import Calibration
from onboard.clock import FakeClock
from onboard.firmware_core import BoardStream
from onboard.link import SerialLink
from onboard.rate import Ratekeeper
from onboard.records import CommandRecord, ModeRecord, ShadowRecord, SwapEvent
from onboard.runtime import Onboard, OnboardSettings
from onboard.sensor_stream import SensorMessage
from onboard.worker import InProcessWorker
from vehicle_model.actuators import Command
from vehicle_model.sensors import Detection, Observation, Odometry

PERIOD = 1.0 / 15.0


class StandingPedestrian:
    """An observation source: a pedestrian seen 3 m ahead, every tick, on the loop's clock."""

    finished = False

    def __init__(self, clock: FakeClock) -> None:
        self.clock, self.k, self.start = clock, 0, clock.now()

    def poll(self) -> SensorMessage:
        t = self.clock.now() - self.start
        self.k += 1
        return SensorMessage(self.k, Observation(t, Odometry(0.0, 0.0), Detection(3.0, 0.05, t)), (0, 0, 0, 0))

    def close(self) -> None:
        pass


def car(follower: str = "pursuit-kf-v1", compute_s=lambda n: 0.001, **settings):
    clock = FakeClock()
    board = BoardStream(clock)
    link = SerialLink("core", Calibration(), clock=clock, stream=board)
    onboard = Onboard(StandingPedestrian(clock), link, follower, settings=OnboardSettings(**settings),
                      clock=clock, worker_factory=partial(InProcessWorker, compute_s=compute_s))
    return onboard, board, clock


def topic(onboard: Onboard, record_type):
    return onboard.memory[record_type.TOPIC]


def test_the_rate_keeper_skips_ahead_after_an_overrun_and_counts_the_misses():
    clock = FakeClock()
    rate = Ratekeeper(10.0, clock)
    assert rate.wait() == 1 and clock.now() == pytest.approx(rate.start + 0.1)
    clock.advance(0.35)  # the tick's work overran 3 deadlines and a half
    assert rate.wait() == 5 and rate.deadline_misses == 3
    assert clock.now() == pytest.approx(rate.start + 0.5) and rate.jitter_s == [0.0, 0.0]


def test_throttle_is_held_neutral_while_the_esc_arms_then_the_follower_drives():
    onboard, board, _ = car()
    onboard.run(3.0)
    neutral, arming_ticks = Calibration().throttle_neutral_us, round(Calibration().arming_s / PERIOD)
    sent = [r.throttle_us for r in topic(onboard, CommandRecord)]
    assert all(us == neutral for us in sent[:arming_ticks - 1])
    assert max(sent[arming_ticks + 1:]) > neutral  # the pedestrian is 3 m ahead: the follower closes in
    assert board.applied().state_name == "running"


def test_a_swap_builds_shadows_for_exactly_shadow_ticks_then_hands_over_at_a_tick_boundary():
    onboard, _, _ = car(shadow_ticks=10)
    stats = onboard.run(4.0, [(1.0, "l-psi-v1")])
    (swap,) = stats.swaps
    assert [e.event for e in topic(onboard, SwapEvent)] == ["requested", "handover"]
    shadows = topic(onboard, ShadowRecord)
    assert len(shadows) == 10 and {s.follower for s in shadows} == {"l-psi-v1"}
    requested = topic(onboard, SwapEvent)[0].tick
    # building and priming take one tick each on the fake clock, then 10 shadow ticks
    assert swap["handover_tick"] == requested + 1 + 10 + 1
    by_tick = {m.tick: m.follower for m in topic(onboard, ModeRecord)}
    assert all(f == ("l-psi-v1" if k >= swap["handover_tick"] else "pursuit-kf-v1") for k, f in by_tick.items())


def test_a_hung_follower_trips_the_watchdog_after_exactly_watchdog_misses_deadlines():
    onboard, _, _ = car(compute_s=lambda n: 0.001 if n < 30 else math.inf, watchdog_misses=3)
    stats = onboard.run(4.0)
    (trip,) = stats.trips
    assert "missed 3 deadlines" in trip["cause"]
    assert trip["tick"] == 30 + 3 - 1  # submissions 0..29 answered; ticks 30, 31, 32 miss
    after = [m for m in topic(onboard, ModeRecord) if m.tick > trip["tick"]]
    assert after and all(m.mode == "fallback" for m in after)
    assert all(c.throttle == 0.0 for c in topic(onboard, CommandRecord) if c.tick > trip["tick"] + 1)


def test_a_follower_that_raises_trips_the_watchdog_at_once():
    onboard, _, _ = car("tests.onboard_followers:CreepsThenRaises")
    stats = onboard.run(2.0)
    (trip,) = stats.trips
    assert trip["cause"].startswith("raised: RuntimeError: deliberate failure") and trip["tick"] == 3


def test_the_deadman_latches_the_estop_once_heartbeats_stop():
    onboard, board, clock = car(deadman_s=0.5)
    onboard.heartbeat()  # armed at t0; the operator's UI then goes silent
    onboard.run(2.0)
    modes = topic(onboard, ModeRecord)
    first = next(m for m in modes if m.mode == "estop")
    assert first.t_s == pytest.approx(0.5 + PERIOD, abs=PERIOD)
    assert all(m.mode == "estop" for m in modes if m.tick >= first.tick)
    assert onboard.mux.estop_cause.startswith("deadman")
    assert board.applied().state_name == "estop"


def test_the_board_fails_safe_on_its_own_clock_when_the_host_goes_silent():
    clock = FakeClock()
    board = BoardStream(clock)
    link = SerialLink("core", Calibration(), clock=clock, stream=board)
    link.arm()
    for _ in range(20):
        clock.advance(PERIOD)
        link.send(Command(0.0, 20.0))
        link.poll()
    assert board.applied().state_name == "running"
    clock.advance(0.24)
    assert board.applied().state_name == "running"
    clock.advance(0.02)  # 260 ms after the last valid command: past the firmware's 250 ms
    state = board.applied()
    assert state.state_name == "failsafe" and state.throttle_us == Calibration().throttle_neutral_us
