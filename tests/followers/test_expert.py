"""The privileged demonstrators: expert-v2 succeeds on every built-in scenario, without lateness."""

from __future__ import annotations

import numpy as np
import pytest

import followers
from eval.episode.metrics import collisions, min_distance_m, success
from eval.episode.runner import run_episode
from eval.episode.scenarios import SCENARIOS, get_scenario
from followers.pure_pursuit import path_aim_point
from vehicle_model.actuators import esc_acceleration
from vehicle_model.params import ActuatorParams


@pytest.mark.parametrize("scenario_id", list(SCENARIOS))
def test_expert_v2_succeeds_on_every_built_in_scenario(scenario_id):
    for seed in (0, 1):
        traj = run_episode(followers.make("expert-v2"), get_scenario(scenario_id), seed)
        assert success(traj), f"{scenario_id} seed {seed}"
        assert collisions(traj) == 0


def test_expert_v2_stops_smoothly_behind_a_standing_pedestrian():
    traj = run_episode(followers.make("expert-v2"), get_scenario("stand-12"), 0)
    assert traj.vehicle_speed[-30:].max() < 0.05  # stopped for the last 2 s
    assert min_distance_m(traj) > followers.make("expert-v2").settings.min_gap_m
    # a stop, not a crash stop: no emergency brake, never harder than the ordinary brake plus drag
    params = ActuatorParams()
    hardest = esc_acceleration(0.0, params.brake_decel_mps2, traj.vehicle_speed.max(), params)
    assert not traj.cmd_estop.any() and traj.accel_mps2.min() >= hardest - 1e-9


def test_expert_v2_reacts_at_once():
    """No reaction delay: the first command already steers toward a pedestrian off to the side."""
    expert = followers.make("expert-v2")
    world = get_scenario("lap-cw-3").make_world()
    expert.reset(0)
    obs = world.reset(0, expert.sensors)
    assert expert.act(obs).steering < -5.0  # the pedestrian starts at 3 o'clock (right)


def test_the_aim_point_lies_on_the_path_at_the_look_ahead_distance():
    path = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0]])
    aim = path_aim_point(path, np.array([4.0, -1.0]), 3.0)
    assert np.isclose(np.hypot(*(aim - [4.0, -1.0])), 3.0) and np.isclose(aim[0], 4.0)  # on the last segment
    assert np.array_equal(path_aim_point(path, np.array([4.0, 3.0]), 2.0), path[-1])  # newest point inside
