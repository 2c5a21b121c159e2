"""ftl benchmark: a paired leaderboard over a suite, resumable, with families, correlation and tuned settings."""

from __future__ import annotations

import csv
import textwrap
from pathlib import Path

import pytest
import yaml

from eval.sweep.benchmark import benchmark_entries, better_than_matrix, rank_correlation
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
