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


def test_the_page_breaks_the_difference_down_by_the_suites_walk_families(tmp_path, capsys):
    from eval.sweep.benchmark import walk_documents

    family = {ref: doc["walk_info"]["family"] for ref, doc in walk_documents("tune-v2/val").items()}
    crossing = [ref for ref, f in family.items() if f == "crossing"][:3]
    curve = [ref for ref, f in family.items() if f == "curve"][:3]
    # the first arm loses every crossing the second wins, and switches identity there; curves are a draw
    first = {(w, s): {"success": float(w in curve), "identity_switches": 1.0 if w in crossing else 0.0}
             for w in crossing + curve for s in (1, 2)}
    second = {(w, s): {"success": 1.0, "identity_switches": 0.0} for w in crossing + curve for s in (1, 2)}
    runs = []
    for name, episodes_of in (("first", first), ("second", second)):
        folder = tmp_path / name / "round-00"
        folder.mkdir(parents=True)
        per_episode = [{"scenario": w, "seed": s, **v} for (w, s), v in episodes_of.items()]
        (folder / "evaluation.json").write_text(json.dumps(
            {"round": 0, "episodes": 12, "success": 0.5, "success_low": 0.2, "success_high": 0.8,
             "collisions_per_episode": 0.0, "gap_error_rms_m": 0.4, "rn_worst_lap_rmse_pct": 9.0,
             "per_episode": per_episode}))
        runs.append(str(tmp_path / name))
    assert main(runs) == 0
    lines = {line.split(" | ")[0].strip("| "): line for line in capsys.readouterr().out.splitlines()}
    assert "| crossing | 6 | 0% | 100% | -100 | 1.00 | 0.00 |" in lines["crossing"]
    assert "| curve | 6 | 100% | 100% | +0 | 0.00 | 0.00 |" in lines["curve"]
