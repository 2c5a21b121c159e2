"""Naming of the report's files."""

from __future__ import annotations

from eval.sweep.report import plot_stem


def test_a_scenario_file_gets_a_plot_name_without_folders():
    assert plot_stem("/data/walks/my-walk.yaml") == "my-walk"
    assert plot_stem("lap-ccw-12-v1") == "lap-ccw-12-v1"
