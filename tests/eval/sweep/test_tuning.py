"""ftl tune: declared tunables, the score, refusals, and a run killed with SIGKILL that resumes to its budget."""

from __future__ import annotations

import csv
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

import followers
from eval.episode.suites import HeldOutError
from eval.sweep.tuning import TuneBudget, Tuner, benchmark_params, score
from followers.tunables import Tunable, default_values, nested_params, tunables
from ftl import main
from vehicle_model.errors import ConfigError
from vehicle_model.sensors import Sensor

REPO = Path(__file__).resolve().parents[3]


@pytest.mark.parametrize("follower_id", [s.id for s in followers.registered()])
def test_every_follower_but_the_experts_declares_tunables_whose_ranges_hold_the_defaults(follower_id):
    cls = followers.spec(follower_id).load()
    declared = tunables(cls.settings_type)
    if Sensor.PRIVILEGED_TRUTH in cls.sensors:
        assert declared == {}
        return
    assert len(declared) >= 4
    for name, value in default_values(cls.settings_type, list(declared)).items():
        t = declared[name]
        assert t.low <= value <= t.high, f"{follower_id}: {name} = {value} outside [{t.low}, {t.high}]"
    # the values a trial suggests build the follower (nested names become nested params)
    extremes = {name: (int(t.high) if t.integer else t.high) for name, t in declared.items()}
    followers.check_params(follower_id, {**nested_params(extremes), **benchmark_params(follower_id)})


def test_a_tunable_naming_no_field_or_a_bad_range_is_refused():
    from followers.pid_gap import PidGapSettings

    class Broken(PidGapSettings):
        TUNABLES = {"kp_gain": Tunable(1.0, 2.0)}

    with pytest.raises(ConfigError, match="names 'kp_gain', which is not a field"):
        tunables(Broken)
    with pytest.raises(ConfigError, match="low < high"):
        Tunable(2.0, 1.0)
    with pytest.raises(ConfigError, match="low > 0 on a log scale"):
        Tunable(0.0, 1.0, log=True)
    assert nested_params({"problem.w_view": 2.0, "kp": 1.0}) == {"problem": {"w_view": 2.0}, "kp": 1.0}


def test_the_score_is_success_less_gap_error_and_collisions():
    row = {"status": "ok", "success": 1.0, "distance_error_rms_m": 0.5, "collisions": 0.0}
    assert score([row]) == pytest.approx(1.0 - 0.1 * 0.5)
    bad = dict(row, success=0.0, distance_error_rms_m=math.nan, collisions=2.0)
    assert score([row, bad]) == pytest.approx(0.5 - 0.1 * (0.5 + 2.0) / 2 - 0.5 * 1.0)
    failed = dict(row, status="failed", success=math.nan, collisions=math.nan)
    assert score([failed]) == pytest.approx(0.0 - 0.1 * 2.0)
    assert score([]) == -math.inf


def test_tuning_refuses_a_test_suite_an_expert_and_a_folder_of_another_run(tmp_path, capsys):
    with pytest.raises(HeldOutError, match="test-v1 is a held-out test suite"):
        Tuner("pid-gap-v1", "test-v1", tmp_path / "a")
    with pytest.raises(ConfigError, match="experts are not tuned"):
        Tuner("expert-v2", "tune-v1", tmp_path / "a")
    with pytest.raises(ConfigError, match="needs a tune suite with train and val"):
        Tuner("pid-gap-v1", "tune-v1/train", tmp_path / "a")
    Tuner("pid-gap-v1", "tune-v1", tmp_path / "run", TuneBudget(trials=3)).start()
    saved = (tmp_path / "run" / "tune.json").read_text()
    assert main(["tune", "pid-gap-v1", "--trials", "4", "--out", str(tmp_path / "run")]) == 2
    assert "holds a tuning run with another trials (trials=3)" in capsys.readouterr().err
    assert main(["tune", "l-psi-v1", "--trials", "3", "--out", str(tmp_path / "run")]) == 2
    assert "another follower, tunables (follower='pid-gap-v1', other search ranges)" in capsys.readouterr().err
    assert (tmp_path / "run" / "tune.json").read_text() == saved
    assert main(["tune", "pid-gap-v1", "--episodes", "3", "--out", str(tmp_path / "b")]) == 2
    assert "--episodes must be even" in capsys.readouterr().err


def test_every_mpc_is_tuned_in_its_iteration_capped_mode():
    for spec in followers.registered():
        if spec.id.startswith("mpc"):
            assert followers.make(spec.id, **benchmark_params(spec.id)).deterministic is True


@pytest.mark.slow
def test_a_tuning_run_killed_mid_trial_resumes_to_its_budget(tmp_path):
    out = tmp_path / "tune"
    args = ["tune", "pid-gap-v1", "--trials", "3", "--episodes", "4", "--chunks", "2", "--top", "1",
            "--val-walks", "2", "--workers", "1", "--out", str(out)]
    proc = subprocess.Popen([sys.executable, "-m", "ftl", *args], cwd=REPO, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.monotonic() + 300
    while not list((out / "train").glob("*/results/*.parquet")):
        assert proc.poll() is None and time.monotonic() < deadline, "the run ended or stalled before a result"
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not (out / "tuned.yaml").exists()
    assert main(args) == 0
    tuned = yaml.safe_load((out / "tuned.yaml").read_text())
    with (out / "history.csv").open() as f:
        history = list(csv.DictReader(f))
    assert len(history) == 3 and {r["state"] for r in history} <= {"complete", "pruned"}
    assert tuned["chosen"] in {r["setting"] for r in tuned["rescored"]} and tuned["rescored"][0]["setting"] == "default"
    assert all(r["val_episodes"] == 4 for r in tuned["rescored"])
    assert (out / "history.png").is_file() and (out / "importances.csv").is_file()
    # the chosen parameters run as sweep params
    spec = {"name": "t", "followers": [{"id": "pid-gap-v1", "params": tuned["params"]}], "scenarios": ["vanish"],
            "seeds": [0]}
    from eval.sweep.spec import parse_spec

    parse_spec(json.loads(json.dumps(spec)), "t.yaml")
