"""The trajectory file: other people round-trip, and files of schema 1 (before others existed) still read."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import followers
from eval.episode.metrics import compute_metrics
from eval.episode.runner import run_episode
from eval.episode.scenarios import get_scenario
from eval.episode.trajectory import OTHER_COLUMNS, Trajectory
from vehicle_model.errors import ConfigError
from vehicle_model.pedestrian import WalkPlan, Waypoint

DATA = Path(__file__).parents[2] / "data"


def test_a_trajectory_with_others_round_trips_every_person(tmp_path):
    crosser = WalkPlan.from_legs((4.0, 3.0), [Waypoint(4.0, -3.0, 1.0)], pedestrian_id="E")
    scenario = dataclasses.replace(get_scenario("lap-cw-12"), duration_s=3.0, others=(crosser,))
    traj = run_episode(followers.make("pid-gap-v1"), scenario, 0)
    assert traj.other_ids == ("E",) and traj.others["y"].shape == (45, 1)
    # the person walks 1 m/s south from y = 3 (the car never stops, so never waits)
    np.testing.assert_allclose(traj.others["y"][:, 0], 3.0 - traj.t_s, atol=1e-12)
    loaded = Trajectory.load(traj.save(tmp_path / "t.npz"))
    assert loaded.other_ids == ("E",)
    for name in OTHER_COLUMNS:
        np.testing.assert_array_equal(loaded.others[name], traj.others[name])


def test_a_schema_1_file_reads_as_a_scene_with_the_leader_alone():
    # written by the code before other people existed (commit 168ca14), 2 s of pid-gap-v1 on lap-cw-12
    traj = Trajectory.load(DATA / "trajectory-schema1.npz")
    assert traj.other_ids == () and traj.others["x"].shape == (30, 0)
    metrics = compute_metrics(traj)
    assert metrics["collisions_others"] == 0 and metrics["collisions"] == 0


def test_others_arrays_must_match_the_people_and_the_steps():
    traj = Trajectory.load(DATA / "trajectory-schema1.npz")
    with pytest.raises(ConfigError, match=r"others\['x'\] has shape \(30, 0\), expected \(30, 1\)"):
        Trajectory(traj.columns, traj.follower_id, traj.scenario_id, traj.seed, traj.modes, traj.target_gap_m,
                   traj.success_kind, traj.pedestrian_id, traj.config, (), ("C",), traj.others)
