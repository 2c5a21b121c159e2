"""tools.compare_rounds: two DAgger runs' rounds paired on the same validation episodes."""

from __future__ import annotations

import json

import pytest

from tools.compare_rounds import main

WALKS = [f"walk-{k}" for k in range(30)]


def write_round(run, successes: dict[tuple[str, int], int], round_index: int = 0):
    """A run folder whose round holds these per-episode successes (Wilson bounds as ftl dagger writes them)."""
    n = len(successes)
    rate = sum(successes.values()) / n
    row = {"round": round_index, "episodes": n, "success": rate, "success_low": rate - 0.1, "success_high": rate + 0.1,
           "collisions_per_episode": 0.0, "gap_error_rms_m": 0.4, "rn_worst_lap_rmse_pct": 9.0,
           "per_episode": [{"scenario": w, "seed": s, "success": float(v)} for (w, s), v in successes.items()]}
    folder = run / f"round-{round_index:02d}"
    folder.mkdir(parents=True)
    (folder / "evaluation.json").write_text(json.dumps(row))
    return str(run)


def episodes(won) -> dict[tuple[str, int], int]:
    return {(w, seed): int(won(k)) for k, w in enumerate(WALKS) for seed in (1, 2)}


def test_a_clear_gain_a_tie_and_a_loss_are_told_apart(tmp_path, capsys):
    base = write_round(tmp_path / "base", episodes(lambda k: k < 12))      # 40%
    gated = write_round(tmp_path / "gated", episodes(lambda k: k < 24))    # 80%: 12 walks more, none fewer
    tie = write_round(tmp_path / "tie", episodes(lambda k: k < 13 and k != 3))  # one walk won, one lost
    assert main([gated, base, "--names", "gated,base", "--out", str(tmp_path / "page.md")]) == 0
    page = (tmp_path / "page.md").read_text()
    assert page == capsys.readouterr().out
    assert "+40.0 points" in page and "above 0: the first arm is better" in page and "on the 60 episodes" in page
    assert main([tie, base]) == 0
    assert "+0.0 points" in capsys.readouterr().out.replace("-0.0", "+0.0")
    assert main([base, gated]) == 0
    assert "-40.0 points" in (out := capsys.readouterr().out) and "below 0: the second arm is better" in out


@pytest.mark.parametrize("problem, message", [
    ("missing", "round-00/evaluation.json: cannot read"),
    ("no-episodes", "holds no per-episode results"),
    ("disjoint", "share no validation episode"),
    ("names", "--names: two names"),
])
def test_bad_input_is_one_line_naming_the_file(tmp_path, capsys, problem, message):
    first = write_round(tmp_path / "first", episodes(lambda k: k < 10))
    second = tmp_path / "second"
    extra: list[str] = []
    if problem == "no-episodes":
        (second / "round-00").mkdir(parents=True)
        (second / "round-00" / "evaluation.json").write_text(json.dumps({"round": 0, "per_episode": []}))
    elif problem == "disjoint":
        write_round(second, {("elsewhere", 1): 1})
    elif problem == "names":
        write_round(second, episodes(lambda k: k < 10))
        extra = ["--names", "only-one"]
    assert main([first, str(second), *extra, "--out", str(tmp_path / "page.md")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err
    assert not (tmp_path / "page.md").exists()
