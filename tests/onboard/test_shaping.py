"""Calibration, the mux, the slew limiter and the rate keeper."""

from __future__ import annotations

import time

import pytest

from onboard import protocol
from onboard.calibration import Calibration, load_calibration, servo_slew_rc_per_s
from onboard.mux import CommandMux, SlewLimiter
from onboard.rate import Ratekeeper
from vehicle_model.actuators import Command
from vehicle_model.errors import ConfigError
from vehicle_model.params import ActuatorParams


def test_rc_maps_linearly_onto_the_calibrated_pulses_and_back():
    cal = Calibration(steering_left_us=1900, steering_right_us=1050, throttle_full_us=1800)
    assert cal.pulses(Command(100.0, 100.0)) == (1900, 1800, 0)
    assert cal.pulses(Command(-100.0, 0.0)) == (1050, 1500, 0)
    assert cal.pulses(Command(50.0, 50.0)) == (1700, 1650, 0)
    assert cal.pulses(Command(-50.0, 0.0, True)) == (1500, 1000, protocol.FLAG_ESTOP)
    for steering, throttle in ((40.0, 20.0), (-80.0, 90.0), (0.0, 0.0)):
        back = cal.command(*cal.pulses(Command(steering, throttle))[:2], protocol.STATE_RUNNING)
        assert back.steering == pytest.approx(steering, abs=0.6) and back.throttle == pytest.approx(throttle, abs=0.4)
    assert cal.command(1500, 1000, protocol.STATE_ESTOP).emergency_stop


def test_the_steering_slew_default_is_the_servos_rate():
    a = ActuatorParams()
    assert Calibration().steering_slew_rc_per_s == pytest.approx(a.servo_rate_radps / a.max_steer_rad * 100)
    assert servo_slew_rc_per_s(a) == pytest.approx(1000.0)


def test_a_calibration_file_with_an_unknown_key_or_a_bad_pulse_is_refused_by_name(tmp_path):
    bad_key = tmp_path / "a.yaml"
    bad_key.write_text("steering_centre_us: 1500\n")
    with pytest.raises(ConfigError, match="steering_centre_us"):
        load_calibration(bad_key)
    bad_pulse = tmp_path / "b.yaml"
    bad_pulse.write_text("throttle_full_us: 2500\n")
    with pytest.raises(ConfigError, match="throttle_full_us = 2500"):
        load_calibration(bad_pulse)
    good = tmp_path / "c.yaml"
    good.write_text("steering_left_us: 1950\narming_s: 0.5\n")
    assert load_calibration(good).steering_left_us == 1950


def test_the_mux_ranks_estop_teleop_follower_and_times_inputs_out():
    mux = CommandMux()
    assert mux.output(0.0) == (Command(0.0, 0.0), "none")
    mux.set("follower", Command(10.0, 30.0), 0.0)
    assert mux.output(0.1)[1] == "follower"
    mux.set("teleop", Command(-5.0, 5.0), 0.1)
    assert mux.output(0.2) == (Command(-5.0, 5.0), "teleop")
    assert mux.output(0.35)[1] == "none"          # both older than 0.2 s
    mux.set("follower", Command(10.0, 30.0), 0.4)
    assert mux.output(0.45)[1] == "follower"      # teleop timed out, the follower is back
    mux.estop("test")
    assert mux.output(0.45) == (Command(0.0, 0.0, True), "estop")
    mux.release()
    assert mux.output(0.45)[1] == "follower"


def test_the_slew_limiter_bounds_each_step_and_lets_an_estop_through():
    slew = SlewLimiter(Calibration(steering_slew_rc_per_s=150.0, throttle_rise_rc_per_s=30.0,
                                   throttle_fall_rc_per_s=60.0), 0.1)
    outs = [slew(Command(100.0, 100.0)) for _ in range(3)]
    assert [(o.steering, o.throttle) for o in outs] == [(15.0, 3.0), (30.0, 6.0), (45.0, 9.0)]
    assert slew(Command(-100.0, 0.0)) == Command(30.0, 3.0)
    assert slew(Command(50.0, 50.0, True)) == Command(50.0, 50.0, True)
    assert slew.last == Command(0.0, 0.0)


def test_an_overrun_skips_to_the_next_deadline_and_counts_the_ones_passed():
    rate = Ratekeeper(50.0)
    assert rate.wait() == 1
    time.sleep(0.075)               # tick 1's work runs past deadlines 2, 3 (and maybe 4)
    k = rate.wait()
    assert k >= 5 and rate.deadline_misses == k - 2
    assert time.monotonic() >= rate.deadline(k)
    assert rate.wait() == k + 1     # no burst of catch-up ticks afterwards
