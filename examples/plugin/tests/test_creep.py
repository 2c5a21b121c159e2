"""The plugin's own tests: the framework finds it, it passes the framework's conformance check, it follows."""

import pytest

import followers
from eval.episode.metrics import compute_metrics, gap_m
from eval.episode.runner import run_episode
from eval.episode.scenarios import get_scenario


def test_the_framework_finds_the_plugin_through_its_entry_point():
    spec = followers.spec("creep-v1")
    assert spec.source == "ftl-creep"
    assert "creep-v1" in [s.id for s in followers.registered()]


def test_the_plugin_passes_check_follower():
    followers.check_follower(followers.make("creep-v1"))


def test_a_bad_setting_is_refused_naming_it():
    with pytest.raises(followers.ConfigError, match="throttle_rc"):
        followers.make("creep-v1", throttle_rc=150.0)


def test_it_closes_on_a_standing_pedestrian_and_stops_short_of_them():
    follower = followers.make("creep-v1")
    trajectory = run_episode(follower, get_scenario("stand-12"), seed=0)
    gap = gap_m(trajectory)
    assert gap[0] > 3 * follower.target_gap_m  # it starts far away ...
    assert abs(gap[-1] - follower.target_gap_m) < 0.5  # ... and ends near its target gap
    assert compute_metrics(trajectory)["collisions"] == 0
