"""tools.check_rerun: a re-run's figures against a model card's intervals."""

from __future__ import annotations

import json

from tools.check_rerun import main


def write(path, **figures):
    path.write_text(json.dumps(figures))
    return str(path)


def test_inside_and_outside_are_told_apart(tmp_path, capsys):
    card = write(tmp_path / "card.json", recall=0.90, exact_frames=0.78,
                 intervals={"recall": [0.89, 0.91], "exact_frames": [0.76, 0.80]})
    same = write(tmp_path / "same.json", recall=0.905, exact_frames=0.76)
    assert main([card, same]) == 0
    assert "2 of 2 figures inside" in capsys.readouterr().out
    worse = write(tmp_path / "worse.json", recall=0.905, exact_frames=0.7599)
    assert main([card, worse]) == 1
    assert "outside: exact_frames" in capsys.readouterr().out


def test_an_undefined_figure_must_stay_undefined(tmp_path):
    card = write(tmp_path / "card.json", leader_picked=float("nan"), intervals={"leader_picked": [float("nan")] * 2})
    assert main([card, write(tmp_path / "a.json", leader_picked=float("nan"))]) == 0
    assert main([card, write(tmp_path / "b.json", leader_picked=0.5)]) == 1


def test_bad_input_is_one_line_naming_the_file(tmp_path, capsys):
    folder = tmp_path / "eval"
    folder.mkdir()
    assert main([str(folder), str(folder)]) == 2
    assert str(folder / "people-eval.json") in capsys.readouterr().err
    old = write(tmp_path / "old.json", recall=0.9)
    assert main([old, old]) == 2
    assert "holds no intervals" in capsys.readouterr().err
    card = write(tmp_path / "card.json", recall=0.9, intervals={"recall": [0.8, 1.0]})
    assert main([card, write(tmp_path / "r.json", precision=0.9)]) == 2
    assert "lacks the figure 'recall'" in capsys.readouterr().err


def test_the_page_holds_the_table_and_the_verdict(tmp_path, capsys):
    card = write(tmp_path / "card.json", recall=0.90, intervals={"recall": [0.89, 0.91]})
    page = tmp_path / "check.md"
    assert main([card, write(tmp_path / "r.json", recall=0.95), "--out", str(page)]) == 1
    text = page.read_text()
    assert "## Check" in text and "| recall | 0.9 | [0.89, 0.91] | 0.95 | NO |" in text
    assert text.rstrip().endswith("0 of 1 figures inside the card's intervals; outside: recall.")
