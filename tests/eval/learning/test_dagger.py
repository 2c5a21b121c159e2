"""``ftl dagger`` end to end at a tiny scale: rollouts with mixing, aggregation, training, evaluation, resume."""

from __future__ import annotations

import dataclasses
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from eval.learning.dagger import DaggerRun, DaggerSettings, read_rows
from eval.learning.drive_log import read_drive_log
from eval.learning.recorder import record_drive
from followers.dnn.shipped import shipped
from followers.netfiles import load_network
from ftl import main
from vehicle_model.errors import ConfigError
from vehicle_model.render import RenderSettings

VALIDATION_YAML = """
name: tiny-validation
duration_s: 2.0
walk:
  start: [3.0, 0.0]
  legs:
    - {to: [6.0, 0.0], speed: 1.2}
"""


@pytest.fixture(scope="module")
def validation_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("validation") / "tiny-validation.yaml"
    path.write_text(VALIDATION_YAML)
    return path


def _settings(data, validation, **changes) -> DaggerSettings:
    base = dict(data=(str(data),), mcn_init=str(shipped("mcn")), rn_init=str(shipped("rn")), rounds=1,
                rollout_scale=0.03, validation=(str(validation),), validation_seeds=(100,), rn_epochs=1,
                mcn_epochs=1, episodes_together=8)
    return DaggerSettings(**{**base, **changes})


def test_one_round_rolls_out_labels_aggregates_trains_and_evaluates(tiny_extended, validation_file, tmp_path):
    run = DaggerRun(_settings(tiny_extended, validation_file), tmp_path / "run")
    best = run.run()
    rows = read_rows(tmp_path / "run")
    assert [int(r["round"]) for r in rows] == [0, 1]
    manifest = json.loads((tmp_path / "run" / "round-01" / "logs" / "manifest.json").read_text())
    assert len(manifest["logs"]) == len(run.walks) and all(log["dataset"] == "both" for log in manifest["logs"])
    added = sum(log["frames"] for log in manifest["logs"])
    assert int(rows[1]["frames_added"]) == added
    assert int(rows[1]["frames_total"]) == int(rows[0]["frames_total"]) + added
    log = read_drive_log(tmp_path / "run" / "round-01" / "logs" / manifest["logs"][0]["file"])
    assert log.meta.follower_id == "dnn-hierarchy-v2/expert-v2" and log.frames.shape[1:] == (6, 64, 128)
    # both networks were fine-tuned from round 0's on the initial data plus the round's logs
    for network in ("mcn", "rn"):
        _, meta = load_network(tmp_path / "run" / "round-01" / network / f"{network}.pt", network)
        assert meta["init"] == str(shipped(network)) and meta["epochs"] == 1
        assert meta["data"] == [str(tiny_extended), str(tmp_path / "run" / "round-01" / "logs")]
    assert meta["throttle_label"] == "signed-brake"
    trained = json.loads((tmp_path / "run" / "round-01" / "evaluation.json").read_text())
    assert 0.0 <= trained["success"] <= 1.0 and trained["episodes"] == 1
    assert best["round"] in (0, 1)
    assert (tmp_path / "run" / "best" / "rn.pt").is_file() and (tmp_path / "run" / "learning-curve.png").is_file()


def test_with_beta_one_the_expert_drives_and_labels_every_state(tiny_extended, validation_file, tmp_path):
    run = DaggerRun(_settings(tiny_extended, validation_file, beta=1.0), tmp_path / "run")
    run.start(resume=False)
    folder = run.rollout(1)
    plan = run.walks[0]
    rolled = read_drive_log(folder / f"round-01-{plan.name}.h5")
    scenario = plan.scenario()
    reference = read_drive_log(record_drive(tmp_path / "expert.h5", scenario, plan.seed + 10_000, len(rolled),
                                            RenderSettings(), follower_id="expert-v2"))
    assert np.allclose(rolled.series["vehicle_pose"], reference.series["vehicle_pose"])
    assert np.allclose(rolled.steering, reference.steering) and np.allclose(rolled.throttle, reference.throttle)
    assert np.array_equal(rolled.frames, reference.frames)  # the learner's own frames are the log's


def _cli(data, validation, out, *extra) -> list[str]:
    return ["dagger", "--data", str(data), "--mcn", str(shipped("mcn")), "--rn", str(shipped("rn")),
            "--out", str(out), "--rounds", "1", "--rollout-scale", "0.03", "--validation", str(validation),
            "--validation-seeds", "100", "--rn-epochs", "1", "--mcn-epochs", "1", "--threads", "1", *extra]


@pytest.mark.parametrize("change, message", [
    (("--data", "/no/such/folder"), "manifest.json not found"),
    (("--learner", "pursuit-kf-v1"), "does not drive from the stereo camera"),
    (("--expert", "pursuit-kf-v1"), "does not read the true state"),
    (("--beta", "1.5"), "--beta must be in \\[0, 1\\]"),
    (("--beta-decay", "-0.1"), "--beta-decay must be in \\[0, 1\\]"),
    (("--validation", "no-such-walk"), "validation scenario: unknown scenario 'no-such-walk'"),
])
def test_bad_input_is_named_exits_2_and_writes_nothing(tiny_extended, validation_file, tmp_path, capsys, change,
                                                       message):
    args = _cli(tiny_extended, validation_file, tmp_path / "run")
    flag, value = change
    if flag in args:
        args[args.index(flag) + 1] = value
    else:
        args += [flag, value]
    assert main(args) == 2
    assert re.search(message, capsys.readouterr().err)
    assert not (tmp_path / "run").exists()


@pytest.mark.slow
def test_a_run_killed_mid_round_resumes_to_the_uninterrupted_result(tiny_extended, validation_file, tmp_path):
    assert main(_cli(tiny_extended, validation_file, tmp_path / "whole")) == 0
    for marker in ("round-01/logs/manifest.json", "round-01/rn/checkpoint.pt"):
        out = tmp_path / marker.split("/")[1]
        proc = subprocess.Popen([sys.executable, "-m", "ftl", *_cli(tiny_extended, validation_file, out)],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                env={**os.environ, "PYTHONHASHSEED": "0"})
        deadline = time.monotonic() + 300
        while not (out / marker).exists():
            if proc.poll() is not None or time.monotonic() > deadline:
                proc.kill()
                pytest.fail(f"the run ended or stalled before writing {marker}")
            time.sleep(0.05)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
        assert not (out / "dagger.csv").exists() or len(read_rows(out)) < 2
        assert main(_cli(tiny_extended, validation_file, out, "--resume")) == 0
        assert (out / "dagger.csv").read_text() == (tmp_path / "whole" / "dagger.csv").read_text()
    assert main(_cli(tiny_extended, validation_file, tmp_path / "whole")) == 2  # no silent overwrite


def test_zero_rounds_evaluate_the_start_and_a_resumed_run_goes_on_with_more(tiny_extended, validation_file, tmp_path):
    out = tmp_path / "run"
    assert main(_cli(tiny_extended, validation_file, out, "--rounds", "0")) == 0  # the later --rounds wins
    start = read_rows(out)
    assert [int(r["round"]) for r in start] == [0] and not (out / "round-01").exists()
    assert main(_cli(tiny_extended, validation_file, out, "--resume", "--beta", "0.7")) == 2  # other settings: no
    assert main(_cli(tiny_extended, validation_file, out, "--resume")) == 0
    rows = read_rows(out)
    assert [int(r["round"]) for r in rows] == [0, 1] and (out / "round-01" / "evaluation.json").is_file()
    same = [k for k in start[0] if not k.startswith(("kept", "vs_kept"))]
    assert {k: rows[0][k] for k in same} == {k: start[0][k] for k in same}  # round 0 was not re-run


def test_a_run_folder_keeps_the_built_in_walks_relative_so_it_resumes_in_another_checkout(tiny_extended, tmp_path):
    from eval.learning.dagger import VALIDATION

    settings = dataclasses.replace(_settings(tiny_extended, VALIDATION[0]), validation=VALIDATION)
    run = DaggerRun(settings, tmp_path / "run")
    run.start(resume=False)
    saved = json.loads((tmp_path / "run" / "settings.json").read_text())
    assert saved["validation"] == [f"eval/specs/validation/{Path(p).name}" for p in VALIDATION]
    saved["validation"] = list(VALIDATION)  # as an older version wrote them: absolute, in this checkout
    (tmp_path / "run" / "settings.json").write_text(json.dumps(saved))
    run.start(resume=True)
    saved["validation"] = saved["validation"][:1]
    (tmp_path / "run" / "settings.json").write_text(json.dumps(saved))
    with pytest.raises(ConfigError, match=r"other settings \(validation\)"):
        run.start(resume=True)
