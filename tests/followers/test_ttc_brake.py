"""The time-to-collision brake by hand-computed cases: head-on, a car that cannot stop in time, a person stepping
back toward a stopped and a moving car, a crossing, a car turning toward a person, people beside the corridor,
dropouts, occlusion and ghosts; and it never steers.

Every expected step is worked out here from the rule of ``followers/safety/ttc.py``'s docstring with the default
car: it acts when the gap (forward distance - 0.3 m) is within 0.15 m (throttle cut) of what the ESC's 2.5 m/s^2
brake uses up, or within 0.05 m (emergency brake) of what the 5 m/s^2 emergency brake uses up, after 0.25 s
(0.15 s reaction + the ESC's 0.1 s lag): ``D(a) = c tau + (c^2 - max(u, 0)^2) / (2 a)``.
"""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from followers.safety.ttc import TTCBrake, TTCSettings, along_path
from vehicle_model.actuators import Command
from vehicle_model.params import ActuatorParams
from vehicle_model.sensors import Detection

DT = 1.0 / 15.0
DRIVE = Command(10.0, 30.0)
TAU = 0.25


def use_m(c: float, u: float, a: float) -> float:
    """By hand, the gap braking at ``a`` uses up: closing ``c``, the person's approach ``u``."""
    return c * TAU + (c * c - max(u, 0.0) ** 2) / (2 * a)


def test_the_defaults_are_the_car_the_expectations_assume():
    a, s = ActuatorParams(), TTCSettings()
    assert (a.esc_time_constant_s, a.brake_decel_mps2, a.emergency_brake_decel_mps2) == (0.1, 2.5, 5.0)
    assert (s.reaction_s, s.clearance_m, s.limit_margin_m, s.brake_margin_m) == (0.15, 0.3, 0.15, 0.05)


def at(forward: float, left: float = 0.0, t: float = 0.0) -> Detection:
    return Detection(math.hypot(forward, left), math.atan2(left, forward), t)


def walk(brake: TTCBrake, speed: float, positions, yaw_rate: float = 0.0) -> list:
    return [brake(k * DT, speed, (at(f, left, k * DT),), DRIVE, yaw_rate) for k, (f, left) in enumerate(positions)]


def actions(steps) -> list[str]:
    return [why.action if why else "none" for _, why in steps]


def expected(forwards, c: float, u: float, fitted_from: int = 2) -> list[str]:
    """By hand: brake where the gap is within 0.05 m of D(5), cut where within 0.15 m of D(2.5) (fitted only)."""
    out = []
    for k, forward in enumerate(forwards):
        gap = forward - 0.3
        if gap <= use_m(c, u, 5.0) + 0.05:
            out.append("brake")
        elif k >= fitted_from and gap <= use_m(c, u, 2.5) + 0.15:
            out.append("limit")
        else:
            out.append("none")
    return out


def test_a_standing_person_ahead_cuts_the_throttle_then_brakes_as_the_car_closes_in():
    # the car at 1 m/s toward a standing person: the cut at 0.9 m ahead (0.6 m gap), the brake at 0.7 m
    forwards = [2.02 - k * DT for k in range(24)]
    steps = walk(TTCBrake(), 1.0, [(f, 0.0) for f in forwards])
    assert (use_m(1.0, 0.0, 2.5), use_m(1.0, 0.0, 5.0)) == pytest.approx((0.45, 0.35))
    assert actions(steps) == expected(forwards, 1.0, 0.0) == ["none"] * 17 + ["limit"] * 3 + ["brake"] * 4
    assert steps[17][0] == Command(10.0, 0.0, False) and steps[20][0] == Command(10.0, 0.0, True)
    first = steps[17][1]
    assert first.reason == "ttc" and first.closing_mps == pytest.approx(1.0)
    assert first.ttc_s == pytest.approx(forwards[17] - 0.3) and first.cause.startswith(f"TTC {forwards[17] - 0.3:.2f}")
    assert steps[20][1].reason == "cannot-stop"


def test_a_car_that_cannot_stop_in_time_brakes_at_once():
    # 2 m/s toward a person seen for the first time (taken as standing): the emergency brake needs 0.9 m
    assert use_m(2.0, 0.0, 5.0) == pytest.approx(0.9)
    command, why = TTCBrake()(0.0, 2.0, (at(1.2),), DRIVE)  # 0.9 m gap: within 0.05 m of it
    assert command == Command(10.0, 0.0, True) and why.action == "brake" and why.reason == "cannot-stop"
    assert why.cause.startswith("cannot stop in 0.90 m") and "new person" in why.cause
    assert TTCBrake()(0.0, 2.0, (at(1.3),), DRIVE) == (DRIVE, None)  # 1.0 m: it still can


def test_the_car_braking_shows_in_the_closing_speed_at_once():
    # a standing person 1 m ahead; the car's odometry says it slows from 1.5 m/s at 2.5 m/s^2: the closing
    # speed is the car's speed of the step (the person's fitted ground velocity is 0), not a lagging fit
    brake, x, v, seen = TTCBrake(), 0.0, 1.5, []
    for k in range(6):
        why = brake.danger(k * DT, v, (at(1.0 - x, 0.0, k * DT),))
        seen.append((k, v, why))
        x += (v - 0.5 * 2.5 * DT) * DT
        v -= 2.5 * DT
    fitted = [(v, why) for k, v, why in seen if k >= 2 and why is not None]
    assert len(fitted) >= 2  # 0.3 m of gap at 0.83 m/s: within what even the emergency brake needs
    assert all(why.closing_mps == pytest.approx(v, abs=1e-9) for v, why in fitted)


def test_a_person_stepping_back_toward_a_stopped_car_keeps_it_from_driving_off():
    # the car stands; the person backs toward it at 1 m/s: c = u = 1, D(a) = 0.25 m whatever the brake
    forwards = [2.02 - k * DT for k in range(26)]
    steps = walk(TTCBrake(), 0.0, [(f, 0.0) for f in forwards])
    assert actions(steps) == expected(forwards, 1.0, 1.0)
    assert actions(steps)[:20] == ["none"] * 20 and actions(steps)[20] == "limit" and actions(steps)[-1] == "brake"
    assert steps[20][1].closing_mps == pytest.approx(1.0)


def test_a_person_stepping_back_toward_a_moving_car_adds_to_the_closing_speed():
    # car 1 m/s forward, person 1 m/s toward it: c = 2, u = 1 -> the cut at 1.25 m of gap, the brake at 0.85 m
    forwards = [3.02 - 2.0 * k * DT for k in range(16)]
    steps = walk(TTCBrake(), 1.0, [(f, 0.0) for f in forwards])
    assert (use_m(2.0, 1.0, 2.5), use_m(2.0, 1.0, 5.0)) == pytest.approx((1.1, 0.8))
    assert actions(steps) == expected(forwards, 2.0, 1.0)
    assert actions(steps).index("limit") == 12 and actions(steps).index("brake") == 15
    assert steps[12][1].closing_mps == pytest.approx(2.0)


def test_a_crossing_person_counts_only_if_in_the_corridor_when_the_car_gets_there():
    # car 1 m/s; a person crosses from the left at 0.6 m/s, standing still along the car's way
    positions = [(1.52 - k * DT, 0.9 - 0.6 * k * DT) for k in range(16)]
    steps = walk(TTCBrake(), 1.0, positions)
    want = []
    for action, (forward, left) in zip(expected([f for f, _ in positions], 1.0, 0.0), positions):
        ttc = (forward - 0.3) / 1.0
        want.append(action if abs(left - 0.6 * ttc) <= 0.45 else "none")
    assert actions(steps) == want and want.count("limit") >= 3
    # 3 m ahead at 1.5 m/s sideways: the person is long gone when the car arrives
    assert all(why is None for _, why in walk(TTCBrake(), 1.0, [(3.0 - k * DT, 1.5 - 1.5 * k * DT)
                                                                 for k in range(30)]))


def test_the_path_coordinates_of_a_turn_are_its_arc():
    # a left turn of radius 2 m: a point a quarter circle on lies pi m along, on the arc; the centre's side is inside
    along, off, along_v, out_v = along_path(2.0, 2.0, 0.0, -1.0, 0.5)
    assert (along, off) == pytest.approx((math.pi, 0.0)) and (along_v, out_v) == pytest.approx((-1.0, 0.0))
    assert along_path(1.0, 0.3, 0.2, 0.1, 0.0) == (1.0, 0.3, 0.2, 0.1)  # straight: the mount frame itself
    right = along_path(2.0, -2.0, 0.0, 1.0, -0.5)  # the mirror image
    assert right == pytest.approx((math.pi, 0.0, -1.0, 0.0))
    assert along_path(0.0, 1.0, 0.0, 0.0, 0.5)[1] == pytest.approx(-1.0)  # halfway to the centre: 1 m inside


def test_a_car_turning_toward_a_person_beside_it_brakes_for_them():
    # 2 m/s, a person 0.6 m to the left and 0.8 m ahead: outside the straight corridor, but on a left turn of 1 m
    # radius (yaw rate 2 rad/s) they stand 0.11 m inside the arc, 1.11 m along it (c = 2: D(5) = 0.9 m)
    straight = walk(TTCBrake(), 2.0, [(0.8, 0.6)] * 3)
    assert all(why is None for _, why in straight)
    along, off, _, _ = along_path(0.8, 0.6, 0.0, 0.0, 1.0)
    assert off == pytest.approx(math.hypot(0.8, 0.4) - 1.0) and along == pytest.approx(math.atan2(0.8, 0.4))
    assert abs(off) < 0.45 and along - 0.3 <= use_m(2.0, 0.0, 5.0) + 0.05
    command, why = TTCBrake()(0.0, 2.0, (at(0.8, 0.6),), DRIVE, 2.0)
    assert command == Command(10.0, 0.0, True) and why.reason == "cannot-stop"


def test_people_beside_the_corridor_and_a_leader_walking_away_are_left_alone():
    beside = walk(TTCBrake(), 1.5, [(1.0, 0.8)] * 10)  # standing 0.8 m to the side: outside the 0.45 m corridor
    assert all(why is None for _, why in beside)
    ahead = walk(TTCBrake(), 1.5, [(1.5, 0.0)] * 10)  # a leader 1.5 m ahead at the car's speed: closing 0
    assert all(why is None for _, why in ahead[3:])


def test_a_follower_that_already_brakes_or_sends_no_throttle_is_not_overruled():
    assert TTCBrake()(0.0, 2.0, (at(0.8),), Command(5.0, 0.0, True)) == (Command(5.0, 0.0, True), None)
    limited = walk(TTCBrake(), 1.0, [(0.95 - k * DT, 0.0) for k in range(3)])
    assert limited[-1][1].action == "limit"  # 0.82 m ahead at 1 m/s, with throttle: cut
    brake = TTCBrake()
    for k in range(3):
        out = brake(k * DT, 1.0, (at(0.95 - k * DT, 0.0, k * DT),), Command(5.0, 0.0))
    assert out == (Command(5.0, 0.0), None)  # without: nothing to cut


@given(st.lists(st.tuples(st.floats(-1.0, 8.0), st.floats(-3.0, 3.0)), max_size=5),
       st.floats(0.0, 3.0), st.floats(-100.0, 100.0), st.floats(0.0, 100.0), st.booleans(), st.floats(-3.0, 3.0))
def test_it_never_steers_never_adds_throttle_and_only_brakes_harder(people, speed, steering, throttle, estop, yaw):
    brake = TTCBrake()
    for k in range(4):
        command = Command(steering, throttle, estop)
        seen = () if k == 2 else tuple(at(f, left, k * DT) for f, left in people)
        out, why = brake(k * DT, speed, seen, command, yaw)
        assert out.steering == steering and out.throttle <= throttle and (out.emergency_stop or not estop)
        assert (why is None) == (out == command)


def test_bad_settings_are_refused_by_name():
    with pytest.raises(ValueError, match="brake_margin_m"):
        TTCSettings(brake_margin_m=0.3, limit_margin_m=0.1)
    with pytest.raises(ValueError, match="reaction_s"):
        TTCSettings(reaction_s=-0.1)
    with pytest.raises(Exception, match="clearance_m"):
        TTCSettings(clearance_m=0.0)


def test_a_person_lost_from_view_close_ahead_is_still_there_until_someone_is_seen_again():
    brake = TTCBrake()
    for k in range(3):  # a standing car; the person 0.6 m ahead, then under the detector's 0.5 m minimum depth
        assert brake(k * DT, 0.0, (at(0.6, 0.0, k * DT),), DRIVE) == (DRIVE, None)  # they stand: nothing closes
    for k in range(3, 11):  # kept 0.5 s as a standing track: the standing car may not start toward them...
        out, why = brake(k * DT, 0.0, (), DRIVE)
    # ...then a ghost 0.3 m beyond the clearance: within the 0.2 m + 0.15 m a ghost blocks the throttle
    assert out == Command(10.0, 0.0, False) and why.reason == "ghost"
    for k in range(11, 70):  # four seconds later they are still kept (they stood)
        out, why = brake(k * DT, 0.0, (), DRIVE)
    assert out.throttle == 0.0 and why.reason == "ghost"
    out, why = brake(70 * DT, 0.0, (at(2.5, 0.1, 70 * DT),), DRIVE)  # seen again, in the corridor further on
    assert (out, why) == (DRIVE, None)


def ghost_of(forward: float, left_mps: float = 0.0, speed: float = 0.0) -> TTCBrake:
    """A brake that saw a person ``forward`` m ahead for 0.2 s (walking left at ``left_mps``), then lost them 0.6 s."""
    brake = TTCBrake()
    for k in range(4):
        brake(k * DT, speed, (at(forward, left_mps * k * DT, k * DT),), DRIVE)
    for k in range(4, 13):
        brake(k * DT, speed, (), DRIVE)
    return brake


def test_a_ghost_moves_with_the_car_and_goes_when_the_car_turns_away():
    brake = ghost_of(0.6)
    _, why = brake(13 * DT, 0.0, (), DRIVE)
    assert why.reason == "ghost" and why.forward_m == pytest.approx(0.6)
    _, why = brake(14 * DT, 0.15, (), DRIVE)  # the car rolls on at 0.075 m/s mean: the ghost is nearer
    assert why.forward_m == pytest.approx(0.6 - 0.075 * DT)
    out = None
    for k in range(15, 50):  # turning on the spot at 1.5 rad/s: the ghost leaves the corridor
        out, why = brake(k * DT, 0.0, (), DRIVE, yaw_rate_radps=1.5)
    assert out == DRIVE and why is None
    assert ghost_of(1.0)(13 * DT, 0.0, (), DRIVE) == (DRIVE, None)  # lost 1 m ahead (beyond 0.9 m): gone
    assert ghost_of(3.0)(13 * DT, 0.0, (), DRIVE) == (DRIVE, None)


def test_a_person_walking_out_of_the_view_to_the_side_leaves_no_ghost_in_the_way():
    # seen 0.6 m ahead walking left at 1.2 m/s: lost, they have walked on out of the corridor
    assert ghost_of(0.6, 1.2)(13 * DT, 0.0, (), DRIVE) == (DRIVE, None)


def test_a_person_hidden_behind_another_is_no_ghost():
    brake = TTCBrake()
    for k in range(4):  # someone 0.85 m ahead, a second person 0.5 m ahead walks in front of them
        brake(k * DT, 0.0, (at(0.85, 0.0, k * DT), at(0.5, 0.6 - 0.15 * k, k * DT)), DRIVE)
    for k in range(4, 14):  # the nearer one now stands in front (moving off slowly); the far one is hidden
        out, why = brake(k * DT, 0.0, (at(0.55 + 0.02 * (k - 4), 0.0, k * DT),), DRIVE)
    assert all(g.since < 4 * DT for g in brake._ghosts) and not brake._ghosts


def test_a_detector_dropout_does_not_turn_the_leader_into_a_stranger():
    # car and leader at 2 m/s, 1.2 m apart; the detector misses the leader for 3 frames (0.2 s)
    brake, out = TTCBrake(), []
    for k in range(30):
        seen = () if 10 <= k < 13 else (at(1.2, 0.0, k * DT),)
        out.append(brake(k * DT, 2.0, seen, DRIVE))
    # first seen, the leader counts as standing: 0.9 m of gap at 2 m/s is within 0.05 m of the 0.9 m the
    # emergency brake needs; once fitted (3 sightings) the closing speed is 0, and the track is kept (moving on
    # with the car) through the dropout, so the leader is not a new, standing person when seen again
    assert [why.reason for _, why in out[:2]] == ["cannot-stop"] * 2
    assert all(why is None for _, why in out[2:])
