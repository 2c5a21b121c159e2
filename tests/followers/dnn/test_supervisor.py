"""The paper's supervisory loop, driven by scripted MCN verdicts and RN commands."""

from __future__ import annotations

import pytest

from followers.dnn.supervisor import Supervisor, SupervisorParams
from vehicle_model.actuators import esc_drive_and_brake, saturate
from vehicle_model.errors import ConfigError
from vehicle_model.params import ActuatorParams

DT = 1.0 / 15.0


def test_in_view_the_rn_drives():
    sup = Supervisor()
    cmd = sup.step(True, -42.0, 20.0, DT)
    assert sup.mode == "track"
    assert (cmd.steering, cmd.throttle, cmd.emergency_stop) == (-42.0, 20.0, False)


def test_lost_with_hard_rn_steering_follows_the_rn():
    sup = Supervisor(SupervisorParams(steering_threshold_rc=30.0))
    sup.step(True, 0.0, 10.0, DT)
    cmd = sup.step(False, 55.0, 10.0, DT)
    assert sup.mode == "rn-search"
    assert cmd.steering == 55.0


def test_lost_with_small_rn_steering_sweeps_toward_the_last_steering_side():
    params = SupervisorParams(steering_threshold_rc=30.0, sweep_steering_rc=80.0, sweep_throttle_rc=12.0)
    sup = Supervisor(params)
    sup.step(True, -20.0, 12.0, DT)     # last steering to the right
    cmd = sup.step(False, 5.0, 12.0, DT)  # RN now steers slightly left, below the threshold
    assert sup.mode == "sweep"
    assert cmd.steering == -80.0
    assert cmd.throttle == pytest.approx(12.0)


def test_ten_seconds_of_sweeping_end_in_an_emergency_stop_held_until_reacquired():
    sup = Supervisor()
    sup.step(True, 10.0, 10.0, DT)
    sweep_steps = 0
    for _ in range(int(60 / DT)):  # far more than the 10 s it should take
        cmd = sup.step(False, 0.0, 10.0, DT)
        if sup.mode != "sweep":
            break
        sweep_steps += 1
    assert sup.mode == "stop" and cmd.emergency_stop and cmd.throttle == 0.0
    assert sweep_steps == pytest.approx(10.0 / DT, abs=1)
    # Stopped: a hard RN steering does not restart the car, only the MCN does.
    assert sup.step(False, 90.0, 30.0, DT).emergency_stop
    cmd = sup.step(True, 15.0, 30.0, DT)
    assert sup.mode == "track" and not cmd.emergency_stop and cmd.steering == 15.0


def test_the_sweep_clock_survives_rn_search_and_restarts_on_reacquisition():
    sup = Supervisor(SupervisorParams(sweep_timeout_s=1.0))
    for _ in range(10):                      # 10 of the 15 sweep steps the timeout allows
        sup.step(False, 0.0, 10.0, DT)
    sup.step(False, 60.0, 10.0, DT)          # rn-search does not reset the clock
    assert sup.mode == "rn-search"
    assert sup.sweep_time_s == pytest.approx(10 * DT)
    sup.step(True, 0.0, 10.0, DT)
    assert sup.sweep_time_s == 0.0


def test_throttle_is_the_moving_average_of_the_last_ten_frames():
    sup = Supervisor()
    asked = [float(v) for v in range(0, 60, 4)]  # 15 values
    sent = [sup.step(True, 0.0, value, DT).throttle for value in asked]
    for k, value in enumerate(sent):
        window = asked[max(0, k - 9):k + 1]
        assert value == pytest.approx(sum(window) / len(window))


def test_bad_parameters_name_the_field():
    with pytest.raises(ConfigError, match="steering_threshold_rc"):
        SupervisorParams(steering_threshold_rc=150.0)
    with pytest.raises(ConfigError, match="sweep_timeout_s"):
        SupervisorParams(sweep_timeout_s=0.0)


def test_rn_search_lasts_at_most_rn_search_max_s_then_sweeps():
    sup = Supervisor(SupervisorParams(rn_search_max_s=0.5))
    sup.step(True, 10.0, 10.0, DT)
    modes = [sup.step(False, 90.0, 10.0, DT) and sup.mode for _ in range(20)]
    searched = modes.count("rn-search")
    assert searched == pytest.approx(0.5 / DT, abs=1)
    assert modes[:searched] == ["rn-search"] * searched and set(modes[searched:]) == {"sweep"}


def _frames_until_esc_brakes(supervisor: Supervisor, drive_rc: float, brake_rc: float) -> int:
    """Frames of a brake request after 20 frames of driving until the ESC brakes (throttle below its dead-band)."""
    deadband = ActuatorParams().throttle_deadband_rc
    for _ in range(20):
        supervisor.step(True, 0.0, drive_rc, 1 / 15)
    for k in range(1, 50):
        command = supervisor.step(True, 0.0, brake_rc, 1 / 15)
        drive, brake = esc_drive_and_brake(saturate(command).throttle, command.emergency_stop, ActuatorParams())
        if brake > 0:
            assert drive == 0.0 and saturate(command).throttle < deadband
            return k
    raise AssertionError("the ESC never braked")


def test_with_the_paper_average_a_brake_request_reaches_the_esc_after_nine_frames():
    # mean of (10 - k) frames at 15 RC and k at 0 drops below the 2 RC dead-band when 15 (10 - k) / 10 < 2: k = 9
    assert _frames_until_esc_brakes(Supervisor(), 15.0, 0.0) == 9


def test_with_the_brake_bypass_a_brake_request_brakes_on_its_first_frame_and_driving_resumes_fresh():
    supervisor = Supervisor(SupervisorParams(brake_below_rc=2.0))
    assert _frames_until_esc_brakes(supervisor, 15.0, -25.0) == 1
    # the window was cleared: the next drive request is sent as it is, not averaged with the old frames
    assert supervisor.step(True, 0.0, 12.0, 1 / 15).throttle == 12.0


def test_the_brake_bypass_leaves_the_sweep_alone():
    supervisor = Supervisor(SupervisorParams(brake_below_rc=2.0, sweep_throttle_rc=14.0))
    supervisor.step(False, 0.0, -25.0, 1 / 15)
    assert supervisor.mode == "sweep" and supervisor.step(False, 0.0, -25.0, 1 / 15).throttle == 14.0


def test_a_brake_threshold_outside_the_throttle_range_is_refused():
    with pytest.raises(ConfigError, match="brake_below_rc"):
        SupervisorParams(brake_below_rc=-1.0)


def test_a_pedestrian_lost_while_braking_is_waited_for_then_searched():
    supervisor = Supervisor(SupervisorParams(brake_below_rc=2.0, hold_after_brake_s=1.0))
    supervisor.step(True, 10.0, -25.0, DT)  # braking, then the pedestrian drops out of the view
    commands, modes = [], []
    for _ in range(20):
        commands.append(supervisor.step(False, 60.0, 20.0, DT))
        modes.append(supervisor.mode)
    held = modes.count("hold")
    assert held in (15, 16) and modes[:held] == ["hold"] * held  # 1 s at 15 Hz (to float rounding)
    assert all(c.throttle == 0.0 and not c.emergency_stop for c in commands[:held])
    # then search as usual: the RN-steered search is over too (the pedestrian unseen for 1 s)
    assert set(modes[held:]) == {"sweep"}


def test_a_pedestrian_lost_while_driving_is_searched_at_once():
    supervisor = Supervisor(SupervisorParams(brake_below_rc=2.0, hold_after_brake_s=1.0))
    supervisor.step(True, 10.0, 20.0, DT)
    supervisor.step(False, 60.0, 20.0, DT)
    assert supervisor.mode == "rn-search"


def test_the_hold_needs_a_brake_threshold():
    with pytest.raises(ConfigError, match="hold_after_brake_s needs brake_below_rc"):
        SupervisorParams(hold_after_brake_s=1.0)
