"""The TTC brake under a follower in simulation: a step-back collision prevented on a tune-v2/train walk (the tuning
suite, never a test suite's), the follower's own commands kept apart from what was executed, batched runs equal to
one-at-a-time ones, the arrays saved and read back, old trajectory files read as unfiltered, and ftl run --safety."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import followers
from eval.episode.batch import run_batch
from eval.episode.metrics import compute_metrics
from eval.episode.runner import run_episode
from eval.episode.safety import make_safety
from eval.episode.scenarios import get_scenario
from eval.episode.suites import suite_scenarios
from eval.episode.trajectory import Trajectory
from vehicle_model.errors import ConfigError

DATA = Path(__file__).resolve().parents[2] / "data"


@pytest.fixture(scope="module")
def step_back(tmp_path_factory):
    """tune-v2/train's step-back walk 3032: klancar-v1 starts toward a leader hidden under the camera's 0.5 m."""
    texts, _ = suite_scenarios("tune-v2/train")
    (name,) = [n for n in texts if n.endswith("/step-back-3032")]
    path = tmp_path_factory.mktemp("walks") / "step-back-3032.yaml"
    path.write_text(texts[name])
    return get_scenario(str(path))


def test_the_brake_prevents_a_step_back_collision_and_keeps_the_followers_own_commands_apart(step_back):
    alone = run_episode(followers.make("klancar-v1"), step_back, 0)
    braked = run_episode(followers.make("klancar-v1"), step_back, 0, safety="ttc")
    m0, m1 = compute_metrics(alone), compute_metrics(braked)
    assert m0["collisions"] >= 1 and (m0["safety_interventions"], alone.safety_mode, alone.safety) == (0, "none", {})
    assert m1["collisions"] == 0 and m1["safety_interventions"] >= 1
    acted = braked.safety["action"] > 0
    # where it acted, what was executed differs from what the follower asked for, which is what cmd_* hold
    assert np.all(braked.safety["throttle"][acted] == 0.0) and np.any(braked.cmd_throttle[acted] > 0.0)
    assert np.all(braked.safety["throttle"][~acted] == braked.cmd_throttle[~acted])
    assert np.all(np.isnan(braked.safety["ttc_s"][~acted]))
    assert m1["emergency_stop"] == bool(braked.cmd_estop.any())  # the follower's own e-stops only


def test_batched_runs_with_the_brake_equal_one_at_a_time_runs(step_back):
    jobs = [(step_back, 0), (step_back, 1)]
    batched = run_batch(lambda: followers.make("klancar-v1"), jobs, batch_size=2, safety="ttc")
    for trajectory, (scenario, seed) in zip(batched, jobs):
        alone = run_episode(followers.make("klancar-v1"), scenario, seed, safety="ttc")
        for name in ("vehicle_x", "cmd_throttle"):
            np.testing.assert_array_equal(trajectory.columns[name], alone.columns[name])
        for name, values in alone.safety.items():
            np.testing.assert_array_equal(trajectory.safety[name], values)


def test_the_safety_arrays_are_saved_and_read_back_and_old_files_read_unfiltered(step_back, tmp_path):
    braked = run_episode(followers.make("klancar-v1"), step_back, 0, safety="ttc")
    again = Trajectory.load(braked.save(tmp_path / "t.npz"))
    assert again.safety_mode == "ttc" and set(again.safety) == set(braked.safety)
    for name, values in braked.safety.items():
        np.testing.assert_array_equal(again.safety[name], values)
    old = Trajectory.load(DATA / "trajectory-schema1.npz")
    assert (old.safety_mode, old.safety) == ("none", {}) and compute_metrics(old)["safety_interventions"] == 0
    with pytest.raises(ConfigError, match="safety arrays"):
        Trajectory(braked.columns, braked.follower_id, braked.scenario_id, 0, braked.modes, braked.target_gap_m,
                   braked.success_kind, braked.pedestrian_id, braked.config, safety_mode="ttc")
    with pytest.raises(ConfigError, match="unknown safety mode 'aeb'"):
        make_safety("aeb")


def test_ftl_run_takes_safety(tmp_path):
    done = subprocess.run([sys.executable, "-m", "ftl", "run", "--follower", "pid-gap-v1", "--scenario", "stand-3",
                           "--safety", "ttc", "--json", "--out", str(tmp_path)], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    metrics = json.loads(done.stdout)
    assert {"safety_interventions", "safety_brakes"} <= set(metrics)
    bad = subprocess.run([sys.executable, "-m", "ftl", "run", "--follower", "pid-gap-v1", "--scenario", "stand-3",
                          "--safety", "aeb"], capture_output=True, text=True, timeout=300)
    assert bad.returncode == 2 and "invalid choice: 'aeb'" in bad.stderr
