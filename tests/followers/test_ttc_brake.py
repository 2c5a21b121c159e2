"""The time-to-collision brake by hand-computed cases: head-on, a car that cannot stop in time, a person stepping
back toward a stopped and a moving car, a crossing, people beside the corridor; and it never steers."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from followers.safety.ttc import TTCBrake, TTCSettings
from vehicle_model.actuators import Command
from vehicle_model.params import ActuatorParams
from vehicle_model.sensors import Detection

DT = 1.0 / 15.0
DRIVE = Command(10.0, 30.0)


def at(forward: float, left: float = 0.0, t: float = 0.0) -> Detection:
    return Detection(math.hypot(forward, left), math.atan2(left, forward), t)


def stopping_m(v: float) -> float:
    """By hand: 0.15 s reaction and the ESC's 0.1 s lag at speed, then its 2.5 m/s^2 brake."""
    a = ActuatorParams()
    assert (a.esc_time_constant_s, a.brake_decel_mps2) == (0.1, 2.5)
    return v * (0.15 + 0.1) + v * v / (2 * 2.5)


def test_a_standing_person_ahead_cuts_the_throttle_then_brakes_as_the_time_to_collision_shrinks():
    # the car at 1 m/s toward a standing person: the forward distance falls at 1 m/s, fitted from the 3rd sighting
    steps = walk(TTCBrake(), 1.0, [(2.0 - k * DT, 0.0) for k in range(20)])
    actions = [why.action if why else "none" for _, why in steps]
    # TTC = (2 - k/15 - 0.3) / 1: below 1.2 s from k = 8 (limit), below 0.6 s from k = 17 (brake); the ordinary
    # brake's 0.45 m at 1 m/s is less than what is left until then
    assert actions == ["none"] * 8 + ["limit"] * 9 + ["brake"] * 3
    assert stopping_m(1.0) < 2.0 - 17 * DT - 0.3
    assert steps[8][0] == Command(10.0, 0.0, False) and steps[17][0] == Command(10.0, 0.0, True)
    assert steps[17][1].cause.startswith("TTC 0.5") and steps[8][1].closing_mps == pytest.approx(1.0)
    # a person first seen (no motion fitted yet) is not braked for on a guess while the car can still stop
    assert TTCBrake()(0.0, 1.0, (at(0.9),), DRIVE) == (DRIVE, None)


def test_a_car_that_cannot_stop_in_time_brakes_at_once():
    # 2 m/s, 1.25 m left (gap 1.55 - 0.3), seen for the first time: stopping takes 1.3 m, so brake now
    assert stopping_m(2.0) == pytest.approx(1.3) and 1.25 < stopping_m(2.0)
    command, why = TTCBrake()(0.0, 2.0, (at(1.55),), DRIVE)
    assert command == Command(10.0, 0.0, True) and why.action == "brake"
    assert why.cause.startswith("cannot stop in 1.25 m") and "new person" in why.cause
    assert TTCBrake()(0.0, 2.0, (at(1.65),), DRIVE) == (DRIVE, None)  # 1.35 m: it still can


def walk(brake: TTCBrake, speed: float, positions) -> list:
    return [brake(k * DT, speed, (at(f, left, k * DT),), DRIVE) for k, (f, left) in enumerate(positions)]


def test_a_person_stepping_back_toward_a_stopped_car_stops_its_throttle_exactly_when_ttc_falls_below_the_limit():
    # the car stands (0 m/s); the person backs toward it at 1 m/s from 2 m: closing 1 m/s (fitted after 3 sightings)
    steps = walk(TTCBrake(), 0.0, [(2.0 - k * DT, 0.0) for k in range(12)])
    actions = [why.action if why else "none" for _, why in steps]
    # TTC = (forward - 0.3) / 1 < 1.2 s  <=>  forward < 1.5 m  <=>  k > 7.5
    assert actions[:8] == ["none"] * 8 and actions[8] == "limit"
    assert steps[8][1].closing_mps == pytest.approx(1.0)


def test_a_person_stepping_back_toward_a_moving_car_adds_to_the_closing_speed():
    # car 1 m/s forward, person 1 m/s toward it: the forward distance shrinks at 2 m/s
    steps = walk(TTCBrake(), 1.0, [(3.0 - 2.0 * k * DT, 0.0) for k in range(15)])
    first = next(k for k, (_, why) in enumerate(steps) if why is not None)
    # fitted from the 3rd sighting on: TTC = (3 - 2k/15 - 0.3) / 2 < 1.2  <=>  k > 2.25; k = 3 is the first
    assert first == 3 and steps[3][1].closing_mps == pytest.approx(2.0) and steps[3][1].action == "limit"
    assert any(why is not None and why.action == "brake" for _, why in steps)


def test_a_crossing_person_counts_only_if_in_the_corridor_when_the_car_gets_there():
    # car 1 m/s; a person crosses from the left at 0.6 m/s, 1.5 m ahead (the forward distance falls at 1 m/s)
    positions = [(1.5 - k * DT, 0.9 - 0.6 * k * DT) for k in range(12)]
    steps = walk(TTCBrake(), 1.0, positions)
    expected = []
    for k, (forward, left) in enumerate(positions):
        ttc = (forward - 0.3) / 1.0
        expected.append(k >= 2 and abs(left - 0.6 * ttc) <= 0.45 and ttc < 1.2)  # fitted from the 3rd sighting
    assert [why is not None for _, why in steps] == expected and sum(expected) >= 5
    # 3 m ahead at 1.5 m/s: the person is long gone when the car arrives
    assert all(why is None for _, why in walk(TTCBrake(), 1.0, [(3.0 - k * DT, 1.5 - 1.5 * k * DT)
                                                                 for k in range(12)]))


def test_people_beside_the_corridor_and_a_leader_walking_away_are_left_alone():
    beside = walk(TTCBrake(), 1.5, [(1.0, 0.8)] * 10)  # standing 0.8 m to the side: outside the 0.45 m corridor
    assert all(why is None for _, why in beside)
    ahead = walk(TTCBrake(), 1.5, [(1.5, 0.0)] * 10)  # a leader 1.5 m ahead at the car's speed: closing 0
    assert all(why is None for _, why in ahead[3:])


def test_a_follower_that_already_brakes_or_sends_no_throttle_is_not_overruled():
    assert TTCBrake()(0.0, 2.0, (at(0.8),), Command(5.0, 0.0, True)) == (Command(5.0, 0.0, True), None)
    limited = walk(TTCBrake(), 1.0, [(1.35 - k * DT, 0.0) for k in range(3)])
    assert limited[-1][1].action == "limit"  # with throttle: cut
    brake = TTCBrake()
    for k in range(3):
        out = brake(k * DT, 1.0, (at(1.35 - k * DT, 0.0, k * DT),), Command(5.0, 0.0))
    assert out == (Command(5.0, 0.0), None)  # without: nothing to cut


@given(st.lists(st.tuples(st.floats(-1.0, 8.0), st.floats(-3.0, 3.0)), max_size=5),
       st.floats(0.0, 3.0), st.floats(-100.0, 100.0), st.floats(0.0, 100.0), st.booleans())
def test_it_never_steers_never_adds_throttle_and_only_brakes_harder(people, speed, steering, throttle, estop):
    brake = TTCBrake()
    for k in range(3):
        command = Command(steering, throttle, estop)
        out, why = brake(k * DT, speed, tuple(at(f, left, k * DT) for f, left in people), command)
        assert out.steering == steering and out.throttle <= throttle and (out.emergency_stop or not estop)
        assert (why is None) == (out == command)


def test_bad_settings_are_refused_by_name():
    with pytest.raises(ValueError, match="ttc_brake_s"):
        TTCSettings(ttc_brake_s=2.0, ttc_limit_s=1.0)
    with pytest.raises(Exception, match="clearance_m"):
        TTCSettings(clearance_m=0.0)


def test_a_person_lost_from_view_close_ahead_is_still_there_until_someone_is_seen_again():
    brake = TTCBrake()
    for k in range(3):  # a standing car; the person 0.7 m ahead, then under the detector's 0.5 m minimum depth
        assert brake(k * DT, 0.0, (at(0.7, 0.0, k * DT),), DRIVE) == (DRIVE, None)  # TTC infinite: they stand
    out, why = brake(3 * DT, 0.0, (), DRIVE)  # lost from view, close by: a ghost 0.7 m ahead
    assert out == Command(10.0, 0.0, False) and why.reason == "ghost"  # no driving into them
    for k in range(4, 60):  # four seconds later they are still kept
        out, why = brake(k * DT, 0.0, (), DRIVE)
    assert out.throttle == 0.0 and why.reason == "ghost"
    out, why = brake(60 * DT, 0.0, (at(2.5, 0.1, 60 * DT),), DRIVE)  # seen again, in the corridor further on
    assert (out, why) == (DRIVE, None)


def test_a_ghost_moves_with_the_car_and_goes_when_the_car_turns_away():
    brake = TTCBrake()
    for k in range(3):
        brake(k * DT, 0.0, (at(0.75, 0.0, k * DT),), DRIVE)
    _, why = brake(3 * DT, 0.0, (), DRIVE)  # 0.45 m beyond the clearance: within the 0.5 m a ghost blocks
    assert why.forward_m == pytest.approx(0.75)
    _, why = brake(4 * DT, 0.6, (), DRIVE)  # the car rolls on at 0.3 m/s mean: the ghost is nearer
    assert why.forward_m == pytest.approx(0.75 - 0.3 * DT)
    out = None
    for k in range(5, 40):  # turning on the spot at 1.5 rad/s: the ghost leaves the corridor
        out, why = brake(k * DT, 0.0, (), DRIVE, yaw_rate_radps=1.5)
    assert out == DRIVE and why is None
    beyond = TTCBrake()  # a ghost 1 m ahead of a standing car (0.7 m beyond the clearance) does not block
    for k in range(3):
        beyond(k * DT, 0.0, (at(1.0, 0.0, k * DT),), DRIVE)
    assert beyond(3 * DT, 0.0, (), DRIVE) == (DRIVE, None)
    far = TTCBrake()  # lost from view far away (beyond 1.2 m): simply gone
    for k in range(3):
        far(k * DT, 0.0, (at(3.0, 0.0, k * DT),), DRIVE)
    assert far(3 * DT, 0.0, (), DRIVE) == (DRIVE, None)


def test_a_detector_dropout_does_not_turn_the_leader_into_a_stranger():
    # car and leader at 2 m/s, 1.5 m apart; the detector misses the leader for 3 frames (0.2 s)
    brake, out = TTCBrake(), []
    for k in range(30):
        seen = () if 10 <= k < 13 else (at(1.5, 0.0, k * DT),)
        out.append(brake(k * DT, 2.0, seen, DRIVE))
    # first seen, the leader counts as standing: 1.5 m ahead of a car at 2 m/s cannot be stopped for (1.2 m
    # left, 1.3 m needed); once fitted (3 sightings) the closing speed is 0, and the track is kept through the
    # dropout, so the leader is not a new (standing) person when seen again: nothing to do
    assert [why.reason for _, why in out[:2]] == ["cannot-stop"] * 2
    assert all(why is None for _, why in out[2:])
