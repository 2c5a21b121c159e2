"""The closed-loop runner, trajectory files, the CLI and the Gymnasium environment."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import followers
from eval.episode.metrics import compute_metrics
from eval.episode.runner import run_episode
from eval.episode.scenarios import get_scenario
from eval.episode.trajectory import COLUMNS, Trajectory
from ftl import main
from vehicle_model.errors import DataFileError


@pytest.fixture(scope="module")
def lap():
    return run_episode(followers.make("expert-v1"), get_scenario("lap-ccw-12"), 4)


def test_episode_length_and_columns(lap):
    assert len(lap) == 40 * 15
    assert set(lap.columns) == set(COLUMNS)
    assert np.allclose(np.diff(lap.t_s), 1 / 15)
    assert lap.scenario_id == "lap-ccw-12-v1" and lap.follower_id == "expert-v1" and lap.seed == 4


def test_same_seed_same_trajectory_other_seed_differs(lap):
    again = run_episode(followers.make("expert-v1"), get_scenario("lap-ccw-12"), 4)
    other = run_episode(followers.make("expert-v1"), get_scenario("lap-ccw-12"), 5)
    for name in COLUMNS:
        if name != "compute_s":
            np.testing.assert_array_equal(again.columns[name], lap.columns[name], err_msg=name)
    assert not np.array_equal(other.vehicle_x, lap.vehicle_x)


def test_the_expert_follows_a_lap_without_collision(lap):
    m = compute_metrics(lap)
    # measured on seeds 0-4: in view 0.93-0.96, gap RMS 0.2-0.35 m; margins below
    assert m["collisions"] == 0 and m["in_view_fraction"] > 0.85 and m["distance_error_rms_m"] < 0.6


def test_trajectory_file_round_trip(lap, tmp_path):
    path = lap.save(tmp_path / "lap.npz")
    back = Trajectory.load(path)
    for name in COLUMNS:
        np.testing.assert_array_equal(back.columns[name], lap.columns[name])
    assert back.config == lap.config and back.meta() == lap.meta()
    assert compute_metrics(back) == compute_metrics(lap)


def test_corrupted_and_foreign_files_are_named_in_the_error(lap, tmp_path):
    good = lap.save(tmp_path / "lap.npz").read_bytes()
    broken = tmp_path / "broken.npz"
    broken.write_bytes(good[: len(good) // 2])
    with pytest.raises(DataFileError, match=r"broken.npz: not a readable trajectory file"):
        Trajectory.load(broken)
    foreign = tmp_path / "foreign.npz"
    np.savez(foreign, x=np.arange(3))
    with pytest.raises(DataFileError, match=r"foreign.npz: not a readable trajectory file"):
        Trajectory.load(foreign)


def test_cli_run_prints_metrics_json_and_writes_its_files(tmp_path, capsys):
    assert main(["run", "--follower", "expert-v1", "--scenario", "vanish", "--seed", "2", "--json",
                 "--out", str(tmp_path)]) == 0
    metrics = json.loads(capsys.readouterr().out)
    assert metrics["success"] is True and metrics["collisions"] == 0
    stem = "expert-v1__vanish-v1__seed2"
    assert {p.name for p in tmp_path.iterdir()} == {f"{stem}.npz", f"{stem}.png", f"{stem}.metrics.json"}
    assert (tmp_path / f"{stem}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert compute_metrics(Trajectory.load(tmp_path / f"{stem}.npz"))["path_length_m"] == metrics["path_length_m"]


def test_cli_list_shows_followers_and_scenarios(capsys):
    assert main(["list", "--json"]) == 0
    listed = json.loads(capsys.readouterr().out)
    assert "expert-v1" in {f["id"] for f in listed["followers"]}
    assert "lap-ccw-12-v1" in {s["id"] for s in listed["scenarios"]}


@pytest.mark.parametrize("args, message", [
    (["run", "--follower", "nobody-v1", "--scenario", "vanish"], "unknown follower 'nobody-v1'"),
    (["run", "--follower", "expert-v1", "--scenario", "moonwalk"], "unknown scenario 'moonwalk'"),
    (["run", "--follower", "expert-v1", "--scenario", "missing.yaml"], "missing.yaml: no such scenario file"),
    (["run", "--follower", "expert-v1", "--scenario", "vanish", "--seed", "-1"], "--seed must be >= 0"),
    (["run", "--follower", "os.path:join", "--scenario", "vanish"], "os.path:join is a function, not a follower"),
    (["run", "--follower", "collections:OrderedDict", "--scenario", "vanish"], "is not a follower (it lacks"),
])
def test_cli_user_errors_exit_2_with_one_line_and_no_traceback(args, message, tmp_path):
    out = subprocess.run([sys.executable, "-m", "ftl", *args, "--out", str(tmp_path)],
                         capture_output=True, text=True)
    assert out.returncode == 2
    assert message in out.stderr and "Traceback" not in out.stderr
    assert list(tmp_path.iterdir()) == []


def test_gymnasium_environment_passes_the_env_checker():
    import gymnasium
    from gymnasium.utils.env_checker import check_env

    env = gymnasium.make("eval.gym_env:ftl/FollowTheLeader-v0", scenario="random-walk")
    check_env(env.unwrapped, skip_render_check=True)
    obs, info = env.reset(seed=3)
    assert env.observation_space.contains(obs)
    total, done = 0.0, False
    while not done:
        obs, reward, terminated, truncated, _ = env.step(np.array([0.0, 30.0], dtype=np.float32))
        total += reward
        done = terminated or truncated
    assert total < 0
    # once the module is imported, the bare id works too
    assert gymnasium.make("ftl/FollowTheLeader-v0").unwrapped.scenario.id == "lap-ccw-12-v1"


def test_ftl_version_names_the_installed_distribution():
    from importlib import metadata

    out = subprocess.run([sys.executable, "-m", "ftl", "--version"], capture_output=True, text=True)
    assert out.returncode == 0 and out.stdout.strip() == f"ftl {metadata.version('follow-the-leader')}"
