"""ftl benchmark: a paired leaderboard over a suite, resumable, with families, correlation and tuned settings."""

from __future__ import annotations

import csv
import json
import textwrap
from pathlib import Path

import pytest
import yaml

from eval.sweep.benchmark import benchmark_entries, better_than_matrix, occlusion_table, rank_correlation
from ftl import main
from tools.freeze_suite import freeze

FAMILIES = "[curve, step-back, lateral-exit]"


@pytest.fixture(scope="module")
def mini_suite(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("suite") / "mini.yaml"
    path.write_text(textwrap.dedent(f"""
        name: mini
        version: 1
        kind: tune
        splits:
          train: {{walks: {{per_family: 1, first_seed: 5000, families: {FAMILIES}}}, seeds: [0], digest: ""}}
          val: {{walks: {{per_family: 1, first_seed: 6000, families: {FAMILIES}}}, seeds: [0, 1], digest: ""}}
        """))
    freeze(path)
    return path


def test_a_benchmark_pairs_every_follower_on_the_same_walks_and_resumes(tmp_path, mini_suite, capsys):
    tuned = tmp_path / "tuned.yaml"
    tuned.write_text(yaml.safe_dump({"follower": "pid-gap-v1", "params": {"kp_rc_per_m": 45.0}}))
    args = ["benchmark", "pid-gap-v1", "l-psi-v1", "--suite", f"{mini_suite}/val", "--suite", f"{mini_suite}/train",
            "--tuned", str(tuned), "--out", str(tmp_path / "bench"), "--workers", "1"]
    assert main(args) == 0
    capsys.readouterr()
    board = (tmp_path / "bench" / "leaderboard.md").read_text()
    for section in ("## Ranking", "## Paired comparisons", "## Better than", "## Success by walk family",
                    "## Rank correlation of success", "### Provenance of"):
        assert section in board
    with (tmp_path / "bench" / "rows.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 3 * (3 * 2 + 3 * 1)
    val = [r for r in rows if r["suite"].endswith("/val")]
    episodes = {label: {(r["scenario"], r["seed"]) for r in val if r["label"] == label}
                for label in {r["label"] for r in val}}
    assert set(episodes) == {"pid-gap-v1", "l-psi-v1", "pid-gap-v1 (tuned)"}
    assert len({frozenset(e) for e in episodes.values()}) == 1  # paired: the same walks and seeds for all
    assert "| 6 |" in board  # six paired episodes per pair
    parts = sorted((tmp_path / "bench").glob("*/results/*.parquet"))
    assert main(args) == 0  # resumed: nothing to run again
    assert sorted((tmp_path / "bench").glob("*/results/*.parquet")) == parts
    assert (tmp_path / "bench" / "family-curve.png").is_file()
    assert (tmp_path / "bench" / "success-by-family.png").is_file()


def test_tuned_settings_that_are_the_defaults_share_their_row_and_a_missing_file_is_an_error(tmp_path, capsys):
    same = tmp_path / "same.yaml"
    same.write_text(yaml.safe_dump({"follower": "pid-gap-v1", "params": {}}))
    assert [e.name for e in benchmark_entries(["pid-gap-v1"], [same])] == ["pid-gap-v1 (= tuned)"]
    mpc = benchmark_entries(["mpc-v1"])[0]
    assert mpc.params == {"problem": {"timing": "iterations"}}
    assert main(["benchmark", "pid-gap-v1", "--tuned", str(tmp_path / "none"), "--out", str(tmp_path / "b")]) == 2
    assert "no tuned.yaml" in capsys.readouterr().err
    assert main(["benchmark", "nobody-v1", "--out", str(tmp_path / "b")]) == 2
    assert "unknown follower 'nobody-v1'" in capsys.readouterr().err


def test_the_better_than_matrix_is_antisymmetric():
    pairs = [["A", "B", "n", "d", "p", "g", "verdict"], ["a", "b", "", "", "", "", "a better"],
             ["a", "c", "", "", "", "", "tie"], ["b", "c", "", "", "", "", "c better"]]
    matrix = better_than_matrix(pairs, ["a", "b", "c"])
    assert matrix[1][1:] == ["", ">", "="]
    assert matrix[2][1:] == ["<", "", "<"]
    assert matrix[3][1:] == ["=", ">", ""]


def _rows(rates: dict[str, float], n: int = 10) -> list[dict]:
    return [{"label": label, "status": "ok", "success": float(i < rate * n)} for label, rate in rates.items()
            for i in range(n)]


def test_rank_correlation_is_spearmans_over_the_shared_followers():
    first = _rows({"a": 0.9, "b": 0.5, "c": 0.2, "d": 0.7})
    assert rank_correlation(first, _rows({"a": 0.8, "b": 0.4, "c": 0.1, "d": 0.6}))[0] == pytest.approx(1.0)
    assert rank_correlation(first, _rows({"a": 0.1, "b": 0.6, "c": 0.9, "d": 0.3}))[0] == pytest.approx(-1.0)
    rho, _, n = rank_correlation(first, _rows({"a": 0.9, "b": 0.5}))
    assert n == 2 and rho != rho  # fewer than three shared followers: no correlation


def test_an_earlier_suite_shows_beside_the_ranking_for_the_same_settings_only(tmp_path, mini_suite, capsys):
    first, second = tmp_path / "first.yaml", tmp_path / "second.yaml"
    first.write_text(yaml.safe_dump({"follower": "pid-gap-v1", "params": {"kp_rc_per_m": 45.0}}))
    second.write_text(yaml.safe_dump({"follower": "pid-gap-v1", "params": {"kp_rc_per_m": 35.0}}))
    out = tmp_path / "bench"
    common = ["pid-gap-v1", "l-psi-v1", "--out", str(out), "--workers", "1"]
    assert main(["benchmark", *common, "--suite", f"{mini_suite}/train", "--tuned", str(first)]) == 0
    assert main(["benchmark", *common, "--suite", f"{mini_suite}/val", "--tuned", str(second),
                 "--beside", f"{mini_suite}/train", "--json"]) == 0
    printed = capsys.readouterr().out
    ranking = json.loads(printed[printed.index("\n{") + 1:] if not printed.startswith("{") else printed)
    ranking = ranking["tables"]["ranking"]
    column = ranking[0].index(f"success on {mini_suite}/train")
    with (out / "rows.csv").open() as f:
        train = [r for r in csv.DictReader(f) if r["suite"].endswith("/train")]
    for row in ranking[1:]:
        label = row[1]
        if label == "pid-gap-v1 (tuned)":  # tuned again, to other settings: not run on train
            assert row[column] == "-"
        else:  # the same settings: their train episodes, by hand
            outcomes = [float(r["success"]) for r in train if r["label"] == label]
            assert len(outcomes) == 3 and row[column].startswith(f"{100 * sum(outcomes) / 3:.0f}%")


def test_the_occlusion_table_averages_each_people_familys_hidden_time():
    info = {"w1": {"family": "crossing"}, "w2": {"family": "crossing"}, "w3": {"family": "curve"}}

    def row(label, scenario, hidden, alone=False):
        return {"label": label, "scenario": scenario, "status": "ok", "leader_occluded_s": hidden,
                "min_distance_m": 1.0, "min_distance_anyone_m": 1.0 if alone else 0.8}

    rows = [row("a", "w1", 0.5), row("a", "w2", 1.5), row("b", "w1", 2.0), row("b", "w2", 4.0),
            row("a", "w3", 0.0, alone=True), row("b", "w3", 0.0, alone=True)]
    table = occlusion_table(rows, info)
    assert [r[0] for r in table[1:]] == ["crossing"]  # a family without others has no row
    family, episodes, mean, means, long = table[1]
    assert episodes == "4" and mean.startswith("2.00 ± ")  # (0.5 + 1.5 + 2 + 4) / 4
    assert means == "1.00 to 3.00"
    assert long.startswith("75%")  # 3 of 4 hidden >= 1 s
    assert occlusion_table(rows[4:], info) == []


def test_a_benchmark_with_the_safety_filter_runs_every_follower_twice_and_reports_them_side_by_side(
        tmp_path, mini_suite, capsys):
    out = tmp_path / "bench"
    args = ["benchmark", "pid-gap-v1", "--suite", f"{mini_suite}/val", "--safety", "ttc", "--out", str(out),
            "--workers", "1"]
    assert main(args) == 0
    capsys.readouterr()
    board = (out / "leaderboard.md").read_text()
    assert "## The time-to-collision brake under each follower (without / with)" in board
    with (out / "rows.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert {(r["label"], r["safety"]) for r in rows} == {("pid-gap-v1", "none"), ("pid-gap-v1 +ttc", "ttc")}
    braked = [r for r in rows if r["safety"] == "ttc"]
    assert len(braked) == 3 * 2 and all(float(r["safety_interventions"]) >= 0 for r in braked)
    assert "| pid-gap-v1 | 6 |" in board and "| all followers (pooled) | 6 |" in board
    # the twin is compared with its follower in its own table, not in the pairs of every follower
    assert "pid-gap-v1 +ttc | pid-gap-v1 |" not in board.split("## Paired comparisons")[1].split("## Better")[0]
