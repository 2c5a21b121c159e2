"""The shared lost-target policy: forecast, search toward the last bearing, stop after the timeout."""

from __future__ import annotations

import pytest

from followers.lost_target import LostTargetParams, LostTargetPolicy
from vehicle_model.errors import ConfigError
from vehicle_model.params import ActuatorParams

AP = ActuatorParams()


def test_mode_sequence_after_a_loss_and_the_return_on_reacquisition():
    policy = LostTargetPolicy(LostTargetParams(forecast_s=1.0, timeout_s=10.0))
    assert policy.mode(0.0, lost=False, has_track=True) == "track"
    assert policy.mode(5.0, lost=True, has_track=True) == "forecast"
    assert policy.mode(5.9, lost=True, has_track=True) == "forecast"
    assert policy.mode(6.0, lost=True, has_track=True) == "search"
    assert policy.mode(14.9, lost=True, has_track=True) == "search"
    assert policy.mode(15.0, lost=True, has_track=True) == "stop"
    assert policy.mode(30.0, lost=False, has_track=True) == "track"
    assert policy.mode(31.0, lost=True, has_track=True) == "forecast"  # a new loss starts a new clock


def test_without_any_track_the_follower_searches_at_once():
    policy = LostTargetPolicy()
    assert policy.mode(0.0, lost=True, has_track=False) == "search"


def test_search_turns_toward_the_last_bearing_and_stop_is_an_emergency_stop():
    policy = LostTargetPolicy()
    left = policy.command("search", 0.6, 4.0, AP)
    right = policy.command("search", -0.6, 4.0, AP)
    assert left.steering == 100.0 and right.steering == -100.0 and left.throttle > 0
    stop = policy.command("stop", 0.6, 4.0, AP)
    assert stop.emergency_stop and stop.throttle == 0.0


def test_a_pedestrian_lost_straight_ahead_at_close_range_is_waited_for_not_searched():
    policy = LostTargetPolicy()
    assert policy.command("search", 0.05, 0.6, AP).throttle == 0.0
    assert policy.command("search", 0.7, 0.6, AP).throttle > 0.0  # left sideways: search


def test_bad_policy_parameters_are_named():
    with pytest.raises(ConfigError, match=r"LostTargetParams.timeout_s must be > 0"):
        LostTargetParams(timeout_s=0.0)
