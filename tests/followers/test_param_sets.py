"""Named parameter sets: shipped tuned settings beside the released defaults."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

import followers
from eval.sweep.benchmark import benchmark_entries
from eval.sweep.spec import parse_spec
from followers.param_sets import TUNED_DIR, parameter_set, parameter_set_file, parameter_sets
from ftl import main
from tools.ship_parameter_set import ship
from vehicle_model.errors import ConfigError

ROOT = Path(__file__).resolve().parents[2]
TUNED_RESULTS = ROOT / "docs" / "leaderboard" / "test-v1" / "tuned"


@pytest.mark.parametrize("follower_id", sorted(p.name for p in TUNED_RESULTS.iterdir()))
def test_the_shipped_sets_are_the_committed_tuning_results(follower_id):
    assert "tuned-tune-v1" in parameter_sets(follower_id)
    committed = yaml.safe_load((TUNED_RESULTS / follower_id / "tuned.yaml").read_text())
    assert committed["suite"] == "tune-v1"  # tuned on the tune suite, never a test suite
    assert parameter_set(follower_id, "tuned-tune-v1") == committed["params"]
    followers.make(follower_id, **parameter_set(follower_id, "tuned-tune-v1"))


def test_an_unknown_set_is_refused_naming_the_shipped_ones():
    with pytest.raises(ConfigError, match=r"klancar-v1 has no parameter set 'best' \(shipped: tuned-tune-v1\)"):
        parameter_set("klancar-v1", "best")
    with pytest.raises(ConfigError, match=r"shipped: none"):
        parameter_set("expert-v1", "tuned-tune-v1")  # the experts are never tuned
    with pytest.raises(ConfigError, match="no parameter set"):
        parameter_set_file("klancar-v1", "../pid-gap-v1/tuned-tune-v1")


def test_a_spec_entry_takes_a_set_with_its_own_params_over_it():
    shipped = parameter_set("klancar-v1", "tuned-tune-v1")
    spec = parse_spec({"name": "s", "scenarios": ["lap-ccw-12"], "seeds": [0], "followers": [
        {"id": "klancar-v1", "param_set": "tuned-tune-v1"},
        {"id": "klancar-v1", "param_set": "tuned-tune-v1", "params": {"k_x": 2.0}, "label": "mine"}]}, "s")
    plain, changed = spec.followers
    assert plain.params == shipped and plain.name == "klancar-v1 [tuned-tune-v1]"
    assert changed.params["k_x"] == 2.0 and changed.name == "mine"
    assert changed.params["tracker"] == shipped["tracker"]
    with pytest.raises(ConfigError, match=r"followers\[0\].*no parameter set 'nope'"):
        parse_spec({"name": "s", "scenarios": ["lap-ccw-12"], "seeds": [0],
                    "followers": [{"id": "klancar-v1", "param_set": "nope"}]}, "s")


def test_the_benchmark_runs_a_set_beside_the_defaults():
    entries = benchmark_entries(["klancar-v1", "pid-gap-v1"],
                                [parameter_set_file("klancar-v1", "tuned-tune-v1"),
                                 parameter_set_file("pid-gap-v1", "tuned-tune-v1")])
    names = [e.name for e in entries]
    assert "klancar-v1 (tuned)" in names and "klancar-v1" in names
    pid_kept_defaults = parameter_set("pid-gap-v1", "tuned-tune-v1") == {}
    assert ("pid-gap-v1 (= tuned)" in names) == pid_kept_defaults


def test_ftl_run_refuses_an_unknown_set(capsys):
    assert main(["run", "--follower", "klancar-v1", "--scenario", "lap-ccw-12", "--param-set", "best"]) != 0
    assert "no parameter set 'best'" in capsys.readouterr().err


def test_shipping_refuses_held_out_tuning_and_never_overwrites(tmp_path):
    source = tmp_path / "run"
    source.mkdir()
    doc = {"follower": "pid-gap-v1", "suite": "tune-v1", "params": {"kp_rc_per_m": 30.0}}
    (source / "tuned.yaml").write_text(yaml.safe_dump(doc))
    root = tmp_path / "tuned"
    target = ship(source, "mine-v1", root)
    assert target == root / "pid-gap-v1" / "mine-v1.yaml"
    assert parameter_set("pid-gap-v1", "mine-v1", root) == {"kp_rc_per_m": 30.0}
    assert ship(source, "mine-v1", root) == target  # the same content again is fine
    (source / "tuned.yaml").write_text(yaml.safe_dump(dict(doc, params={"kp_rc_per_m": 40.0})))
    with pytest.raises(ConfigError, match="exists with other content"):
        ship(source, "mine-v1", root)
    assert parameter_set("pid-gap-v1", "mine-v1", root) == {"kp_rc_per_m": 30.0}  # untouched
    (source / "tuned.yaml").write_text(yaml.safe_dump(dict(doc, suite="test-v1")))
    with pytest.raises(ConfigError, match="held-out"):
        ship(source, "other-v1", root)
    with pytest.raises(ConfigError, match="name 'Bad Name'"):
        ship(source, "Bad Name", root)
    assert not (root / "pid-gap-v1" / "other-v1.yaml").exists()


def test_every_shipped_set_fits_its_follower():
    for folder in sorted(p for p in TUNED_DIR.iterdir() if p.is_dir()):
        followers.spec(folder.name)
        for name in parameter_sets(folder.name):
            followers.check_params(folder.name, parameter_set(folder.name, name))
