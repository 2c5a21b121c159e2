"""The extended recording protocol and DART exploration."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from eval.episode.scenarios import get_scenario
from eval.learning.drive_log import read_drive_log
from eval.learning.protocols import extended_protocol, paper_protocol, protocol_logs
from eval.learning.recorder import Exploration, record_drive
from eval.learning.samples import load_samples, manifest_logs
from vehicle_model.actuators import Command
from vehicle_model.errors import ConfigError
from vehicle_model.render import RenderSettings


def test_the_extended_protocol_adds_what_the_paper_lacks_and_keeps_the_paper_protocol():
    plans = extended_protocol(1.0)
    names = [p.name for p in plans]
    assert len(set(names)) == len(names)
    directions = {p.direction for p in plans if p.dataset == "both"}
    assert {"lap-stop-cw", "lap-stop-ccw", "stop-and-go", "approach", "lateral-exit", "leave"} <= directions
    assert all(p.driver == "expert-v2" for p in plans)
    assert any(p.explore for p in plans) and not all(p.explore for p in plans)
    assert {p.name for p in protocol_logs("paper")} == {p.name for p in paper_protocol()}
    assert all(p.driver == "expert-v1" and not p.explore for p in paper_protocol())
    with pytest.raises(ConfigError, match="unknown protocol 'mine'"):
        protocol_logs("mine")


def test_laps_of_the_extended_protocol_end_with_the_pedestrian_standing():
    for plan in (p for p in extended_protocol(1.0) if p.direction.startswith("lap-stop")):
        scenario = plan.scenario()
        walk = scenario.walk(np.random.default_rng(0), 1.0, "A")
        assert 0.6 * scenario.duration_s <= walk.duration_s <= 0.85 * scenario.duration_s, plan.name


def test_both_logs_serve_both_networks(tiny_extended):
    both = [log["file"] for log in json.loads((tiny_extended / "manifest.json").read_text())["logs"]
            if log["dataset"] == "both"]
    for dataset in ("classifier", "regression"):
        assert set(both) <= {log["file"] for log in manifest_logs(tiny_extended, dataset, "train")}
    samples = load_samples(tiny_extended, "regression", "train", (64, 128), throttle_label="signed-brake")
    assert samples.targets[:, 1].min() == pytest.approx((-25.0 - 50.0) / 50.0)  # the brake label, normalised


def test_exploration_noise_has_the_stated_spread_and_correlation_time():
    noise = Exploration(steering_std_rc=10.0, steering_time_s=0.5, throttle_std_rc=4.0)
    perturb = noise.noise(np.random.default_rng(0), 1 / 15)
    offsets = np.array([[c.steering, c.throttle - 50.0] for c in (perturb(Command(0.0, 50.0)) for _ in range(40_000))])
    assert np.std(offsets[:, 0]) == pytest.approx(10.0, rel=0.1)
    assert np.std(offsets[:, 1]) == pytest.approx(4.0, rel=0.1)
    lag1 = np.corrcoef(offsets[:-1, 0], offsets[1:, 0])[0, 1]
    assert lag1 == pytest.approx(math.exp(-(1 / 15) / 0.5), abs=0.02)


def test_exploration_moves_the_car_but_not_the_labels(tmp_path):
    scenario = get_scenario("lap-ccw-12")
    clean = read_drive_log(record_drive(tmp_path / "c.h5", scenario, 0, 40, RenderSettings(), "expert-v2"))
    noisy = read_drive_log(record_drive(tmp_path / "n.h5", scenario, 0, 40, RenderSettings(), "expert-v2",
                                        exploration=Exploration()))
    assert noisy.steering[0] == clean.steering[0] and noisy.throttle[0] == clean.throttle[0]  # same first state
    assert not np.allclose(noisy.series["vehicle_pose"][10:], clean.series["vehicle_pose"][10:])
