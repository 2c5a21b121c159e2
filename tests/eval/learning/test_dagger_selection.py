"""ftl dagger's selection that is not noise: paired differences on the same validation episodes, and a suite split
as the validation set (issue "The paper's learned follower generalises")."""

from __future__ import annotations

import math

import pytest

from eval.episode.suites import HeldOutError, get_suite
from eval.learning.dagger import DaggerSettings, select_rounds, validation_episodes
from vehicle_model.errors import ConfigError


def row(r: int, successes: dict[tuple[str, int], int]) -> dict:
    """A round's evaluation row with its per-episode successes (collisions 0, gap error 0.5 m)."""
    n = len(successes)
    return {"round": r, "episodes": n, "success": sum(successes.values()) / n, "collisions_per_episode": 0.0,
            "gap_error_rms_m": 0.5, "per_episode": [{"scenario": w, "seed": s, "success": float(v)}
                                                    for (w, s), v in successes.items()]}


WALKS = [f"walk-{k}" for k in range(40)]


def episodes(success_of_walk) -> dict[tuple[str, int], int]:
    return {(w, seed): int(success_of_walk(k, seed)) for k, w in enumerate(WALKS) for seed in (10, 11)}


def test_a_round_replaces_the_kept_one_only_when_the_whole_interval_is_above_zero():
    base = episodes(lambda k, seed: k < 20)                # 50%
    clearly = episodes(lambda k, seed: k < 32)             # 80%: 12 more walks won, none lost
    noise = episodes(lambda k, seed: k < 33 and k != 5)    # 80% too, one walk won and one lost against round 1
    worse = episodes(lambda k, seed: k < 10)               # 25%
    rows = [row(0, base), row(1, clearly), row(2, noise), row(3, worse)]
    select_rounds(rows, "paired")
    assert [r["kept"] for r in rows] == [False, True, False, False]
    assert math.isnan(rows[0]["vs_kept"])
    assert rows[1]["vs_kept"] == pytest.approx(0.3) and rows[1]["vs_kept_low"] > 0
    # round 2 is compared with the kept round 1, not with round 0: a tie
    assert rows[2]["vs_kept"] == pytest.approx(0.0) and rows[2]["vs_kept_low"] < 0 < rows[2]["vs_kept_high"]
    assert rows[3]["vs_kept"] == pytest.approx(-0.55) and rows[3]["vs_kept_high"] < 0


def test_one_lucky_walk_is_inside_the_noise_where_the_highest_rate_would_take_it():
    base = episodes(lambda k, seed: k < 20)
    lucky = episodes(lambda k, seed: k < 21)               # one walk more: 52.5% against 50%
    paired, best = [row(0, base), row(1, lucky)], [row(0, base), row(1, lucky)]
    select_rounds(paired, "paired")
    select_rounds(best, "best")
    assert [r["kept"] for r in paired] == [True, False]
    assert [r["kept"] for r in best] == [False, True]
    assert paired[1]["vs_kept_low"] <= 0 < paired[1]["vs_kept_high"]


def test_rows_without_their_episodes_cannot_be_paired():
    old = [{k: v for k, v in row(r, episodes(lambda k, s: k < 20)).items() if k != "per_episode"} for r in (0, 1)]
    with pytest.raises(ConfigError, match="round 1's evaluation holds no episodes"):
        select_rounds(old, "paired")
    select_rounds(old, "best")  # the highest rate needs no episodes
    assert [r["kept"] for r in old] == [True, False]
    with pytest.raises(ConfigError, match="selection must be one of paired, best"):
        select_rounds(old, "newest")
    with pytest.raises(ConfigError, match="--selection must be one of paired, best, got 'x'"):
        DaggerSettings(data=("d",), mcn_init="m", rn_init="r", selection="x")


def test_a_tuning_split_validates_on_every_walk_and_seed_and_a_test_suite_is_refused():
    settings = DaggerSettings(data=("d",), mcn_init="m", rn_init="r", validation_suite="tune-v2/val")
    scenarios, seeds = validation_episodes(settings)
    suite, _ = get_suite("tune-v2/val")
    assert seeds == suite.split("val").seeds and len(scenarios) == len(suite.documents("val"))
    assert len(scenarios) * len(seeds) >= 385  # enough for a success rate's 95% interval within +-5 points
    assert {s.source for s in scenarios} == {f"tune-v2/val/{d['name']}" for d in suite.documents("val")}
    with pytest.raises(HeldOutError, match="held-out test suite test-v2"):
        validation_episodes(DaggerSettings(data=("d",), mcn_init="m", rn_init="r", validation_suite="test-v2/test"))
    with pytest.raises(ConfigError, match="--validation-suite: .*no split 'nope'"):
        validation_episodes(DaggerSettings(data=("d",), mcn_init="m", rn_init="r", validation_suite="tune-v2/nope"))


def test_the_rn_trains_on_what_the_learner_shows_it(tmp_path, caplog):
    from eval.learning.dagger import check_settings

    data = str(tmp_path / "no-data")
    gated = "followers.dnn.gated:DnnGatedFollower"
    with pytest.raises(ConfigError, match=f"learner {gated} masks the RN's input but --leader-gate is off"):
        check_settings(DaggerSettings(data=(data,), mcn_init="m", rn_init="r", learner=gated,
                                      validation_suite="tune-v2/val"))
    with pytest.raises(ConfigError, match="learner dnn-hierarchy-v2 does not mask the RN's input but --leader-gate"):
        check_settings(DaggerSettings(data=(data,), mcn_init="m", rn_init="r", leader_gate=True,
                                      validation_suite="tune-v2/val"))
    # consistent: the check goes on to the data (and never builds the learner with the shipped networks,
    # whose RN would be reported as never trained behind the gate)
    with caplog.at_level("WARNING"), pytest.raises(Exception, match="no-data"):
        check_settings(DaggerSettings(data=(data,), mcn_init="m", rn_init="r", learner=gated, leader_gate=True,
                                      validation_suite="tune-v2/val"))
    assert not [r for r in caplog.records if "never trained on" in r.getMessage()]
