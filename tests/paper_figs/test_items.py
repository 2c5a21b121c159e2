"""Each paper item builds from tiny data, and every number it prints comes from the project's code."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from paper_figs import architecture, closed_loop, grouped, hierarchy, offline, schedule, throughput
from paper_figs.build import build, remember, write_readme
from paper_figs.common import Context
from paper_figs.items import NAMES


def test_the_grouped_table_is_what_ftl_nets_summary_prints(tmp_path):
    result = grouped.TABLE.build(Context(tmp_path))
    done = subprocess.run([sys.executable, "-m", "ftl", "nets", "summary", "--json"], capture_output=True,
                          text=True, check=True)
    cli = {(r["network"], r["size"]): r for r in json.loads(done.stdout)}
    for row in result.numbers["rows"]:
        theirs = cli[(row["network"], row["size"])]
        for key in ("params_standard", "params_grouped", "flops_standard", "flops_grouped"):
            assert row[key] == theirs[key]
        assert f"{row['params_standard']:,}" in result.ours


def test_the_grouped_layer_divides_weights_and_flops_by_its_groups(tmp_path):
    c = grouped.FIGURE.build(Context(tmp_path)).numbers
    p, q, k, g = c["in"], c["out"], c["kernel"], c["groups"]
    assert c["params_standard"] == q * p * k * k + q and c["params_grouped"] == q * (p // g) * k * k + q
    assert c["flops_standard"] == g * c["flops_grouped"]


def test_the_architecture_tables_count_what_the_networks_hold(tmp_path):
    from followers.dnn.config import preset
    from followers.dnn.nets import ClassifierNet, RegressionNet
    from followers.dnn.summary import trainable_parameters

    mcn = architecture.MCN_ITEM.build(Context(tmp_path)).numbers
    rn = architecture.RN_ITEM.build(Context(tmp_path)).numbers
    for size in architecture.SIZES:
        m, r = preset(size)
        assert mcn[size]["params"] == trainable_parameters(ClassifierNet(m))
        assert rn[size]["params"] == trainable_parameters(RegressionNet(r))
        assert [row["groups"] for row in mcn[size]["layers"] if row["layer"] == "Conv2d"][-1] == 4
        assert any(row["layer"] == "LSTM" and row["out"] == 60 for row in rn[size]["layers"])


def test_the_hierarchy_is_drawn_from_the_supervisors_own_modes_and_defaults(tmp_path):
    from dataclasses import asdict

    from followers.dnn.supervisor import MODES, SupervisorParams

    result = hierarchy.build(Context(tmp_path))
    assert result.numbers["modes"] == list(MODES) and result.numbers["params"] == asdict(SupervisorParams())
    assert (tmp_path / "hierarchy.png").stat().st_size > 0


def test_the_schedule_reads_the_protocol_and_the_shipped_files(tmp_path):
    import torch

    from followers.dnn.shipped import shipped

    numbers = schedule.build(Context(tmp_path)).numbers
    assert numbers["protocol_logs"] == {"regression": 18, "classifier": 16}  # the paper's counts
    meta = torch.load(shipped("rn", "compact", "v1"), weights_only=True)["meta"]
    assert numbers["rn-v1"]["train_samples"] == meta["train_samples"]


def test_throughput_is_measured_for_both_networks_and_sizes(tmp_path):
    numbers = throughput.build(Context(tmp_path, quick=True)).numbers
    assert set(numbers) == {"MCN-compact", "RN-compact", "MCN-paper", "RN-paper"}
    assert all(v > 0 for v in numbers.values())


def test_the_offline_figures_match_ftl_evaluate_on_the_same_logs(tiny_protocol, tmp_path):
    from eval.learning.offline_eval import evaluate_mcn, evaluate_rn
    from followers.dnn.nets import load_mcn, load_rn
    from followers.dnn.shipped import shipped

    ctx = Context(tmp_path, data=tiny_protocol)
    conf = offline.CONFUSION.build(ctx).numbers
    assert conf["all"]["accuracy"] == pytest.approx(evaluate_mcn(load_mcn(shipped("mcn")), tiny_protocol)["accuracy"])
    assert sum(map(sum, conf["clear"]["counts"])) + sum(map(sum, conf["hazy"]["counts"])) == \
        sum(map(sum, conf["all"]["counts"]))
    panels = offline.RN_INFERENCE.build(ctx).numbers
    laps = {lap["file"]: lap for lap in evaluate_rn(load_rn(shipped("rn")), tiny_protocol)["laps"]}
    for panel in panels.values():
        assert panel["steering_rmse_pct"] == pytest.approx(laps[panel["file"]]["steering_rmse_pct"])
    assert len(panels) == 4


def test_missing_logs_name_the_command_and_the_other_items_still_build(tmp_path):
    ctx = Context(tmp_path, data=tmp_path / "nowhere")
    built, failed = build(ctx, ["mcn-confusion", "grouped-table"])
    assert set(built) == {"grouped-table"} and "ftl record --protocol paper" in failed["mcn-confusion"]
    remember(ctx, built, failed)
    readme = write_readme(ctx, failed).read_text()
    assert "Not built: no drive logs" in readme and "Comparing Grouped Convolutions" in readme
    done = subprocess.run([sys.executable, "-m", "paper_figs", "--out", str(tmp_path), "--only", "mcn-confusion",
                           "--data", str(tmp_path / "nowhere")], capture_output=True, text=True)
    assert done.returncode == 1 and "FAILED mcn-confusion" in done.stderr and "Traceback" not in done.stderr


def test_the_random_walk_gifs_and_metrics(tmp_path):
    result = closed_loop.RANDOM_WALK.build(Context(tmp_path, quick=True))
    assert [f.name for f in result.files] == [f"random-walk-{f}.gif" for f in closed_loop.WALKERS]
    assert set(result.numbers) == set(closed_loop.WALKERS)


@pytest.mark.slow
def test_the_quick_closed_loop_comparison_covers_every_registered_follower(tmp_path):
    import followers

    result = closed_loop.COMPARISON.build(Context(tmp_path, quick=True, seeds=(0,)))
    assert set(result.numbers) == {s.id for s in followers.registered()}


def test_every_item_has_a_unique_name_in_the_papers_order():
    assert len(set(NAMES)) == len(NAMES) and NAMES[0] == "hierarchy" and NAMES[-1] == "closed-loop"
    assert Path("paper_figs/__main__.py").exists()


def test_a_quoted_table_starts_on_its_own_line_so_markdown_renders_it():
    from paper_figs.build import labelled

    table = "| a | b |\n|---|---|\n| 1 | 2 |"
    assert labelled("The paper.", table)[:3] == ["**The paper.**", "", table]
    assert labelled("The paper.", "Two conv blocks.") == ["**The paper.** Two conv blocks.", ""]
    readme = (Path(__file__).resolve().parents[2] / "docs" / "paper" / "README.md").read_text()
    assert "**The paper.** |" not in readme and "**Where and why they differ.** |" not in readme
