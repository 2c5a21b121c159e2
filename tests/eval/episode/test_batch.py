"""Batched closed-loop evaluation against one-at-a-time runs (the independent reference)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import followers
from eval.episode.batch import run_batch
from eval.episode.metrics import compute_metrics
from eval.episode.runner import run_episode
from eval.episode.scenarios import get_scenario
from vehicle_model.actuators import Command
from vehicle_model.errors import ConfigError

TIMING = {"compute_ms_p50", "compute_ms_p99", "deadline_misses"}


def _short(name: str, seconds: float):
    return dataclasses.replace(get_scenario(name), duration_s=seconds)


def _same_metrics(a, b) -> None:
    ma, mb = compute_metrics(a), compute_metrics(b)
    for key in set(ma) - TIMING:
        assert ma[key] == mb[key] or (ma[key] != ma[key] and mb[key] != mb[key]), key


def test_classical_followers_batched_equal_one_at_a_time_runs_bit_for_bit():
    jobs = [(_short("lap-cw-3", 6.0), 0), (_short("vanish", 9.0), 1), (_short("stop-and-go", 4.0), 2),
            (_short("lap-ccw-12", 5.0), 3), (_short("random-walk", 7.0), 4)]
    batched = run_batch(lambda: followers.make("pursuit-kf-v1"), jobs, batch_size=3)  # refills as episodes end
    for (scenario, seed), traj in zip(jobs, batched):
        single = run_episode(followers.make("pursuit-kf-v1"), scenario, seed)
        assert (traj.scenario_id, traj.seed) == (single.scenario_id, single.seed)
        for name, column in single.columns.items():
            if name != "compute_s":
                assert np.array_equal(column, traj.columns[name], equal_nan=column.dtype.kind == "f"), name
        _same_metrics(single, traj)


def test_the_dnn_in_a_batch_of_one_equals_its_one_at_a_time_run_bit_for_bit():
    jobs = [(_short("lap-cw-12", 3.0), 0), (_short("vanish", 2.0), 1)]
    batched = run_batch(lambda: followers.make("dnn-hierarchy-v1"), jobs, batch_size=1)
    for (scenario, seed), traj in zip(jobs, batched):
        single = run_episode(followers.make("dnn-hierarchy-v1"), scenario, seed)
        for name in ("vehicle_x", "vehicle_y", "cmd_steering", "cmd_throttle", "mode"):
            assert np.array_equal(single.columns[name], traj.columns[name]), name
        _same_metrics(single, traj)


def test_a_camera_follower_batched_equals_its_one_at_a_time_runs_bit_for_bit():
    """The detector sees every frame alone, so a batch of episodes drives as each would alone (this onnxruntime)."""
    jobs = [(_short("lap-cw-3", 4.0), 0), (_short("stop-and-go", 3.0), 1), (_short("lateral-exit", 5.0), 2)]
    batched = run_batch(lambda: followers.make("pursuit-kf-vision-v1"), jobs, batch_size=2)
    for (scenario, seed), traj in zip(jobs, batched):
        single = run_episode(followers.make("pursuit-kf-vision-v1"), scenario, seed)
        for name, column in single.columns.items():
            if name != "compute_s":
                assert np.array_equal(column, traj.columns[name], equal_nan=column.dtype.kind == "f"), name
        _same_metrics(single, traj)


def test_the_batched_networks_give_each_episode_its_own_answer_to_float_rounding():
    """One network call for 6 episodes equals 6 single calls (up to the batched kernels' rounding)."""
    scenario = get_scenario("lap-ccw-3")
    follower = followers.make("dnn-hierarchy-v1")
    renderer = scenario.renderer(follower.render_settings)
    worlds = [scenario.make_world() for _ in range(6)]
    for seed, world in enumerate(worlds):
        world.reset(seed)
    net = follower.net
    single_windows = [net.new_window() for _ in worlds]
    batch_windows = [net.new_window() for _ in worlds]
    for step in range(8):
        frames = renderer.render([renderer.frame_of(w) for w in worlds])
        in_view, steering, throttle = net.infer_batch(frames, batch_windows)
        for k, frame in enumerate(frames):
            v, s, t = net.infer_batch(frame[None], [single_windows[k]])
            assert in_view[k] == v[0]
            assert abs(steering[k] - s[0]) < 1e-3 and abs(throttle[k] - t[0]) < 1e-3
        for world in worlds:
            world.step(Command(10.0 * (step % 3 - 1), 20.0))


def test_a_step_hook_chooses_the_executed_command():
    def hold(world, obs, command):
        return Command(0.0, 0.0)

    (traj,) = run_batch(lambda: followers.make("pursuit-kf-v1"), [(_short("lap-ccw-12", 3.0), 0)],
                        hook_for=lambda index: hold)
    assert np.all(traj.cmd_throttle == 0.0) and np.all(traj.vehicle_speed == 0.0)


def test_act_batch_refuses_followers_of_different_configurations():
    a = followers.make("dnn-hierarchy-v1")
    b = followers.make("dnn-hierarchy-v1", supervisor={"throttle_window": 1})
    with pytest.raises(ConfigError, match="one configuration"):
        type(a).act_batch([a, b], [None, None])
    with pytest.raises(ConfigError, match="batch_size"):
        run_batch(lambda: a, [], batch_size=0)
