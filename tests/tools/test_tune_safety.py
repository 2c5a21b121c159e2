"""tools.tune_safety: its replay is the closed loop's brake up to the first intervention; test suites are refused."""

from __future__ import annotations

import dataclasses
import pickle
from pathlib import Path

import numpy as np
import pytest

import followers
from eval.episode.runner import run_episode
from eval.episode.scenarios import load_scenario_text
from eval.episode.suites import suite_scenarios
from followers.safety.ttc import TTCSettings
from tools import tune_safety
from vehicle_model.errors import ConfigError


def test_the_replay_acts_exactly_where_the_closed_loop_brake_first_acts(tmp_path):
    # klancar-v1 on a step-back walk of tune-v2/train (a tuning split: recording it is allowed)
    (path,) = tune_safety.record("tune-v2/train", ["klancar-v1"], tmp_path, workers=1, walks=["step-back-3032"])
    episodes = pickle.loads(path.read_bytes())
    texts, seeds = suite_scenarios("tune-v2/train")
    (name,) = [n for n in texts if n.endswith("/step-back-3032")]
    assert sorted(e["seed"] for e in episodes) == sorted(seeds)
    acted = 0
    for episode in episodes:
        scenario = dataclasses.replace(load_scenario_text(texts[name], "step-back-3032"), source=name)
        braked = run_episode(followers.make("klancar-v1"), scenario, episode["seed"], safety="ttc")
        closed = np.asarray(braked.safety["action"])
        replayed, _ = tune_safety.replay_episode(episode, TTCSettings())
        assert len(replayed) == len(episode["steps"]) == len(episode["touching"])
        if closed.any():
            first = int(np.argmax(closed > 0))
            assert int(np.argmax(replayed > 0)) == first and replayed[first] == closed[first]
            acted += 1
        else:
            assert not replayed.any()
    assert acted >= 1
    summary = tune_safety.summarise(episodes, TTCSettings())
    assert summary["collided"] == sum(e["collisions"] > 0 for e in episodes)


def test_a_test_suite_and_unknown_names_are_refused(tmp_path, capsys):
    with pytest.raises(ConfigError, match="held-out test suite"):
        tune_safety.record("test-v2", ["pursuit-kf-v2"], tmp_path)
    with pytest.raises(ConfigError, match="no walk 'nowhere-1'"):
        tune_safety.record("tune-v2/train", ["pursuit-kf-v2"], tmp_path, walks=["nowhere-1"])
    assert tune_safety.main(["replay", str(tmp_path), "--set", "history_s=fast"]) == 2
    assert "'fast' is not a number" in capsys.readouterr().err
    assert tune_safety.main(["replay", str(tmp_path), "--set", "speed=1"]) == 2
    assert "NAME one of" in capsys.readouterr().err
    assert tune_safety.main(["replay", str(tmp_path)]) == 2
    assert "no recordings" in capsys.readouterr().err
    assert not list(Path(tmp_path).iterdir())
