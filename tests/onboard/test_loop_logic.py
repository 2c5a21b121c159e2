"""The onboard loop's logic on a fake clock, in milliseconds: skip-ahead, arming, swap phases, the watchdog,
the deadman and the board's failsafe.  The followers and the board's C core really run (in this process); only
time is simulated, so every deadline is exact and no assertion depends on the machine's speed."""

from __future__ import annotations

import math
from functools import partial

import pytest

from onboard import protocol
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


def car(follower: str = "pursuit-kf-v1", compute_s=lambda n: 0.001, stream=None, auto_arm=True,
        keep_records=True, **settings):
    """A runtime on a fake clock with the board's core in this process (``stream(board)`` wraps its stream)."""
    clock = FakeClock()
    board = BoardStream(clock)
    link = SerialLink("core", Calibration(), clock=clock, stream=stream(board) if stream else board,
                      auto_arm=auto_arm)
    settings = {"safety": "none", **settings}  # its perception is a real process: not on a fake clock
    onboard = Onboard(StandingPedestrian(clock), link, follower, settings=OnboardSettings(**settings), clock=clock,
                      worker_factory=partial(InProcessWorker, compute_s=compute_s), keep_records=keep_records)
    return onboard, board, clock


def topic(onboard: Onboard, record_type):
    return onboard.memory[record_type.TOPIC]


def test_the_rate_keeper_skips_ahead_after_an_overrun_and_counts_the_misses():
    clock = FakeClock()
    rate = Ratekeeper(10.0, clock)
    assert rate.wait() == 1 and clock.now() == pytest.approx(rate.start + 0.1)
    clock.advance(0.35)  # the tick's work overran 3 deadlines and a half
    assert rate.wait() == 5 and rate.deadline_misses == 3
    assert clock.now() == pytest.approx(rate.start + 0.5)
    assert rate.jitter_s.count == 2 and rate.jitter_s.max == 0.0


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


class Applied:
    """Samples what the board applies every time the link reads it (one sample per tick)."""

    def __init__(self, board: BoardStream) -> None:
        self.board, self.samples = board, []
        self.outage = False

    def write(self, data: bytes) -> int:
        return len(data) if self.outage else self.board.write(data)

    def read(self, size: int) -> bytes:
        self.samples.append(self.board.applied())
        return b"" if self.outage else self.board.read(size)

    def close(self) -> None:
        pass


def largest_steps_us(samples) -> tuple[int, int]:
    """The largest tick-to-tick change of the pulses while the board drives (its own drop to neutral or brake on
    a failsafe or e-stop is not a command's step)."""
    cal = Calibration()
    pairs = [(a, b) for a, b in zip(samples, samples[1:]) if b.state_name == "running"]
    # from a board that did not drive (neutral, or the ESC's brake pulse) a command starts at rest: neutral
    before = [(a.steering_us, a.throttle_us) if a.state_name == "running" else
              (cal.steering_center_us, cal.throttle_neutral_us) for a, _ in pairs]
    return (max(abs(s - b.steering_us) for (s, _), (_, b) in zip(before, pairs)),
            max(abs(t - b.throttle_us) for (_, t), (_, b) in zip(before, pairs)))


def slew_bound_us(calibration: Calibration) -> tuple[float, float]:
    """The most one tick's command may change the pulses, us (plus one for rounding)."""
    steer_rc = calibration.steering_slew_rc_per_s * PERIOD
    rise_rc = max(calibration.throttle_rise_rc_per_s, calibration.throttle_fall_rc_per_s) * PERIOD
    steer_us = abs(calibration.steering_left_us - calibration.steering_center_us) / 100.0
    throttle_us = abs(calibration.throttle_full_us - calibration.throttle_neutral_us) / 100.0
    return steer_rc * steer_us + 1, rise_rc * throttle_us + 1


def at(onboard: Onboard, *actions):
    """A ``should_stop`` for :meth:`Onboard.run` that does each ``(t_s, action)`` once its time has come."""
    pending = sorted(actions, key=lambda a: a[0])

    def check() -> bool:
        while pending and onboard._t() >= pending[0][0]:
            pending.pop(0)[1]()
        return False
    return check


def test_after_a_link_outage_the_board_resumes_from_rest_slewed_and_only_after_a_rearm():
    streams = {}

    def record(board):
        streams["applied"] = Applied(board)
        return streams["applied"]

    onboard, board, clock = car(stream=record)
    applied = streams["applied"]
    states = {}

    def cut():
        applied.outage = True  # half a second without a byte either way: the board's failsafe latches

    def restore():
        states["during"] = board.applied().state_name
        applied.outage = False

    onboard.run(4.0, should_stop=at(onboard, (1.5, cut), (2.0, restore)))
    modes = [m.mode for m in topic(onboard, ModeRecord)]
    assert "link-lost" in modes  # the runtime says so instead of "follow"
    assert states["during"] == "failsafe" and board.applied().state_name == "running"
    steer_step, throttle_step = largest_steps_us(applied.samples)
    steer_bound, throttle_bound = slew_bound_us(Calibration())
    # the old runtime slewed from its own last command: the board stepped from neutral to that in one frame
    assert steer_step <= steer_bound and throttle_step <= throttle_bound, (steer_step, throttle_step)


def test_an_estop_release_whose_arm_is_lost_reports_disarmed_and_never_jumps_from_the_brake():
    lost = {"arm_frames": 0}

    class LoseArm(Applied):
        def write(self, data: bytes) -> int:
            body = protocol.unframe(bytes(data)[:-1])
            message = protocol.decode(body) if body else None
            if isinstance(message, protocol.Command) and message.flags & protocol.FLAG_ARM and lost["arm_frames"]:
                lost["arm_frames"] -= 1
                return len(data)
            return self.board.write(data)

    streams = {}

    def record(board):
        streams["applied"] = LoseArm(board)
        return streams["applied"]

    onboard, board, clock = car(stream=record)
    seen = {}

    def release():
        seen["braking"] = board.applied().state_name
        lost["arm_frames"] = 6  # the release's ARM frames are lost
        onboard.release()

    def look():
        seen["after"] = (board.applied().state_name, onboard.tick_mode)

    onboard.run(5.0, should_stop=at(onboard, (2.0, lambda: onboard.estop("operator")), (3.0, release),
                                    (3.3, look)))
    assert seen["braking"] == "estop"
    assert seen["after"] == ("estop", "disarmed")  # the old runtime said "follow" while the board braked
    assert board.applied().state_name == "running" and onboard.tick_mode == "follow"
    steer_step, throttle_step = largest_steps_us(streams["applied"].samples)
    assert throttle_step <= slew_bound_us(Calibration())[1]  # brake -> neutral -> slewed, never brake -> full


def test_swaps_asked_for_during_a_swap_wait_their_turn_and_one_cut_short_is_reported():
    onboard, _, _ = car(shadow_ticks=5)
    stats = onboard.run(4.0, [(1.0, "l-psi-v1"), (1.1, "pid-gap-v1"), (1.2, "pursuit-kf-v1")])
    assert [s["to"] for s in stats.swaps] == ["l-psi-v1", "pid-gap-v1", "pursuit-kf-v1"]  # none dropped
    assert [e.event for e in topic(onboard, SwapEvent)].count("queued") == 2
    onboard, _, _ = car(shadow_ticks=100)
    stats = onboard.run(2.0, [(1.0, "l-psi-v1"), (1.1, "pid-gap-v1")])
    assert [(a["to"], a["phase"]) for a in stats.abandoned] == [("l-psi-v1", "shadow"), ("pid-gap-v1", "queued")]
    assert [e.event for e in topic(onboard, SwapEvent)][-2:] == ["abandoned", "abandoned"]


def per_tick_sizes(onboard: Onboard) -> dict[str, int]:
    """The length of every container the runtime, its link and its rate keeper hold."""
    import collections.abc

    sizes = {}
    for owner_name, owner in (("onboard", onboard), ("link", onboard.link), ("rate", onboard.rate),
                              ("stats", onboard.stats), ("mux", onboard.mux), ("reader", onboard.link.reader)):
        for name, value in vars(owner).items():
            if isinstance(value, collections.abc.Sized) and not isinstance(value, (str, bytes)):
                sizes[f"{owner_name}.{name}"] = len(value)
            if isinstance(value, dict):
                for key, inner in value.items():
                    if isinstance(inner, collections.abc.Sized) and not isinstance(inner, str):
                        sizes[f"{owner_name}.{name}[{key}]"] = len(inner)
    return sizes


@pytest.mark.parametrize("hours", [pytest.param(0.5), pytest.param(8.0, marks=[pytest.mark.slow, pytest.mark.soak])])
def test_a_day_long_run_holds_every_per_tick_container_bounded(hours):
    onboard, _, clock = car("tests.onboard_followers:HoldStill", keep_records=False)
    ticks = int(hours * 3600 * 15)
    sizes = {}
    onboard.run(ticks * PERIOD, should_stop=at(onboard, (ticks * PERIOD / 10,
                                                         lambda: sizes.setdefault("early", per_tick_sizes(onboard)))))
    late = per_tick_sizes(onboard)
    assert onboard.stats.steps >= ticks  # 432,000 ticks for 8 hours
    grown = {k: (sizes["early"].get(k), v) for k, v in late.items() if v > max(sizes["early"].get(k, 0), 16)}
    assert grown == {}, grown
