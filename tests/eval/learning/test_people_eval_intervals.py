"""The 95% intervals over logs of detector v2's headline figures (eval.learning.people_eval)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from eval.learning.people_eval import INTERVAL_FIGURES, log_bootstrap_intervals, report_markdown, score_people


def one_log(found: list[bool], range_errors_m: list[float] | None = None, picks: tuple[bool, ...] = ()) -> dict:
    """A log of one frame per person shown at 2 m, the leader in each; range sigma 0.1 m, bearing exact."""
    errors = range_errors_m or [0.0] * len(found)
    people = [{"range_m": 2.0, "found": f, "person": 0, "leader": True, "lookalike": False,
               **({"range_error": e, "bearing_error": 0.0, "range_sigma": 0.1, "bearing_sigma": 0.01,
                   "descriptor_error": 0.05} if f else {})}
              for f, e in zip(found, errors)]
    frames = [{"shown": 1, "found": int(f), "false": 0, "false_on_poles": 0, "exact": f} for f in found]
    return {"person": people, "frame": frames, "pick": list(picks)}


def test_identical_logs_give_a_point_interval_at_the_pooled_figure():
    logs = [one_log([True, True, False, True], [0.02, -0.04, 0.0, 0.3], picks=(True, False))] * 12
    intervals = log_bootstrap_intervals(logs, resamples=200)
    assert set(intervals) == set(INTERVAL_FIGURES)
    assert intervals["recall"] == pytest.approx([0.75, 0.75])
    assert intervals["leader_picked"] == pytest.approx([0.5, 0.5])
    # within 1 sigma: 2 of the 3 found (0.3 m > 0.1 m); median of |error| / 2 m of 1, 2 and 15%: 2%
    assert intervals["within_1sigma_range"] == pytest.approx([2 / 3, 2 / 3])
    assert intervals["median_range_error_pct_1_4m"] == pytest.approx([2.0, 2.0])


def test_a_rate_over_independent_logs_matches_the_binomial_interval():
    # 400 logs of one person each, 280 found: the bootstrap over logs is the binomial's normal interval
    logs = [one_log([k < 280]) for k in range(400)]
    low, high = log_bootstrap_intervals(logs, resamples=4000)["recall"]
    half = 1.96 * math.sqrt(0.7 * 0.3 / 400)
    assert low == pytest.approx(0.7 - half, abs=0.006)
    assert high == pytest.approx(0.7 + half, abs=0.006)


def test_logs_not_frames_are_the_draws():
    # 20 logs of 50 frames, each log all found or all missed: 20 draws, not 1000 (the interval is wide)
    logs = [one_log([k < 14] * 50) for k in range(20)]
    low, high = log_bootstrap_intervals(logs, resamples=2000)["recall"]
    assert high - low > 0.3  # binomial over 20 draws: about +-0.2; over 1000 frames it would be +-0.03


def test_undefined_figures_are_nan_and_the_markdown_omits_their_interval():
    logs = [one_log([True, False])] * 3  # no pick frames
    intervals = log_bootstrap_intervals(logs, resamples=50)
    assert all(math.isnan(v) for v in intervals["leader_picked"])
    rows = {key: [v for log in logs for v in log[key]] for key in ("person", "frame", "pick")}
    result = {"threshold": 0.5, "split": "test", "data": "x", "logs": 3, **score_people(rows), "intervals": intervals}
    text = report_markdown(result)
    assert "recall **50.00%** [50.00, 50.00]" in text
    assert "no frame shows the leader beside a look-alike" in text
    assert np.isnan(log_bootstrap_intervals([], resamples=10)["recall"][0])
