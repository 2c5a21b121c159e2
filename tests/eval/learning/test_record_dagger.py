"""Recording with a driver other than the labeller (DAgger): the driver's path, the expert's commands."""

from __future__ import annotations

import numpy as np

import followers
from eval.episode.runner import run_episode
from eval.episode.scenarios import get_scenario
from eval.learning.drive_log import read_drive_log
from eval.learning.recorder import record_drive
from vehicle_model.render import RenderSettings


def test_the_driver_drives_and_the_expert_labels(tmp_path):
    scenario = get_scenario("lap-ccw-12")
    log = read_drive_log(record_drive(tmp_path / "d.h5", scenario, 0, 60, RenderSettings(),
                                      driver_id="pursuit-kf-v1"))
    assert log.meta.follower_id == "pursuit-kf-v1/expert-v1"
    driven = run_episode(followers.make("pursuit-kf-v1"), scenario, 0)
    assert np.allclose(log.series["vehicle_pose"][:, 0], driven.columns["vehicle_x"][:60])
    assert np.allclose(log.series["vehicle_pose"][:, 1], driven.columns["vehicle_y"][:60])
    assert not np.allclose(log.steering, driven.columns["cmd_steering"][:60], atol=1.0)
    expert = read_drive_log(record_drive(tmp_path / "e.h5", scenario, 0, 60, RenderSettings()))
    assert expert.meta.follower_id == "expert-v1"
    assert not np.allclose(expert.series["vehicle_pose"][:, 0], log.series["vehicle_pose"][:, 0])
