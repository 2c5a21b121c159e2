"""The DNN commands of the CLI: user mistakes exit 2 with one line; nets summary prints the paper's figures."""

from __future__ import annotations

import json

import pytest

from followers.dnn.shipped import shipped
from ftl import main


@pytest.mark.parametrize("args, message", [
    (["train", "mcn", "--data", "/nonexistent", "--out", "OUT"], "manifest.json not found"),
    (["train", "rn", "--data", "DATA", "--out", "OUT", "--learning-rate", "-1"], "learning_rate must be > 0"),
    (["nets", "summary", "--resolution", "tall"], "--resolution must look like 96x160"),
    (["evaluate", "--data", "DATA"], "nothing to evaluate"),
    (["export", "--mcn", "/nonexistent.pt", "--out", "OUT"], "network file /nonexistent.pt does not exist"),
])
def test_user_errors_exit_2_with_one_line(tmp_path, capsys, args, message):
    args = [a.replace("OUT", str(tmp_path / "out")).replace("DATA", str(tmp_path)) for a in args]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err and err.count("\n") == 1
    assert not (tmp_path / "out").exists()


def test_nets_summary_json_has_both_sizes_and_the_papers_figures(capsys):
    assert main(["nets", "summary", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert {(r["network"], r["size"]) for r in rows} == {(n, s) for n in ("MCN", "RN") for s in ("compact", "paper")}
    assert all(r["params_grouped"] < r["params_standard"] for r in rows)
    assert {r["paper_params_pct"] for r in rows if r["network"] == "RN"} == {-19.84}


def test_evaluate_scores_the_shipped_networks_of_the_release_asked_for(tiny_extended, tmp_path, capsys):
    assert main(["evaluate", "--data", str(tiny_extended), "--shipped", "--release", "v2", "--out", str(tmp_path),
                 "--json"]) == 0
    mcn, rn = json.loads(capsys.readouterr().out)
    assert mcn["network"] == "mcn" and 0.0 <= mcn["walking"]["accuracy"] <= 1.0
    assert rn["network"] == "rn" and len(rn["laps"]) == 8
    files = ["--mcn", str(shipped("mcn", release="v2")), "--rn", str(shipped("rn", release="v2"))]
    assert main(["evaluate", "--data", str(tiny_extended), *files, "--out", str(tmp_path / "f"), "--json"]) == 0
    by_file = json.loads(capsys.readouterr().out)[1]
    assert by_file["worst_lap_rmse_pct"] == rn["worst_lap_rmse_pct"]
    assert main(["evaluate", "--data", str(tiny_extended), "--shipped", "--out", str(tmp_path / "v1"), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)[1]["worst_lap_rmse_pct"] != rn["worst_lap_rmse_pct"]
    with pytest.raises(SystemExit):
        main(["evaluate", "--data", str(tiny_extended), "--shipped", "--release", "v9"])
