"""Intervals and paired comparisons of the verdict, against scipy and analytic cases."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from eval.sweep.stats import format_rate, holm, paired_difference, pairwise_table, ratio_interval, wilson_interval


@pytest.mark.parametrize("k, n", [(0, 2), (1, 2), (2, 2), (17, 54), (45, 54), (200, 414), (0, 1), (1, 1)])
def test_wilson_interval_matches_scipy_and_stays_inside_0_1(k, n):
    expected = stats.binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
    low, high = wilson_interval(k, n)
    assert (low, high) == pytest.approx((expected.low, expected.high), abs=1e-9)
    assert 0.0 <= low <= k / n <= high <= 1.0


def test_format_rate_never_quotes_an_interval_past_100_percent():
    assert format_rate([1.0, 1.0]) == "100% [34, 100]"
    assert format_rate([1.0, 0.0]) == "50% [9, 91]"
    assert format_rate([]) == "n/a"


def test_a_constant_paired_shift_has_a_zero_width_interval():
    a = {(w, s): 0.3 + 0.1 * w for w in range(10) for s in range(2)}
    b = {k: v - 0.25 for k, v in a.items()}
    d = paired_difference(a, b, {k: k[0] for k in a})
    assert d.mean == pytest.approx(0.25) and d.low == pytest.approx(0.25) and d.high == pytest.approx(0.25)
    assert d.pairs == 20 and d.clusters == 10 and d.p_value == 0.0


def test_only_shared_episodes_are_paired_and_equal_followers_tie():
    a = {("w1", 0): 1.0, ("w2", 0): 1.0, ("w3", 0): 0.0}
    b = {("w1", 0): 1.0, ("w2", 0): 1.0, ("w4", 0): 1.0}
    d = paired_difference(a, b, {k: k[0] for k in {**a, **b}})
    assert d.pairs == 2 and d.mean == 0.0 and d.p_value == 1.0
    empty = paired_difference({("x", 0): 1.0}, {("y", 0): 1.0}, {("x", 0): "x", ("y", 0): "y"})
    assert empty.pairs == 0 and math.isnan(empty.mean)


def test_bootstrap_interval_covers_the_mean_difference_of_noisy_pairs():
    rng = np.random.default_rng(3)
    a = {(w, s): float(rng.random() < 0.9) for w in range(100) for s in range(2)}
    b = {(w, s): float(rng.random() < 0.6) for w in range(100) for s in range(2)}
    d = paired_difference(a, b, {k: k[0] for k in a})
    assert d.low < d.mean < d.high and d.low > 0.0 and d.p_value < 0.01
    # a paired t interval on the same pairs is of the same width (within a third)
    diffs = np.array([a[k] - b[k] for k in a])
    t_half = stats.t.ppf(0.975, len(diffs) - 1) * diffs.std(ddof=1) / math.sqrt(len(diffs))
    assert (d.high - d.low) / 2 == pytest.approx(t_half, rel=0.35)


def test_holm_follows_its_definition():
    # sorted p: 0.01 (x3 = 0.03), 0.03 (x2 = 0.06), 0.04 (x1 = 0.04 -> kept monotone at 0.06)
    assert holm([0.04, 0.01, 0.03]) == pytest.approx([0.06, 0.03, 0.06])
    assert holm([0.5, math.nan]) == [0.5, pytest.approx(math.nan, nan_ok=True)]
    assert holm([0.9, 0.8]) == [1.0, 1.0]


def _rows(label, successes, gaps):
    return [{"label": label, "scenario": f"w{i // 2}", "seed": i % 2, "success": s, "distance_error_rms_m": g}
            for i, (s, g) in enumerate(zip(successes, gaps))]


def test_pairwise_table_calls_a_difference_inside_the_interval_a_tie():
    n = 40
    strong = _rows("strong", [1.0] * n, [0.3] * n)
    weak = _rows("weak", [1.0 if i % 4 else 0.0 for i in range(n)], [0.5] * n)
    twin = _rows("twin", [1.0] * (n - 1) + [0.0], [0.3] * n)
    table = pairwise_table(strong + weak + twin, ["strong", "twin", "weak"])
    verdicts = {(r[0], r[1]): r[-1] for r in table[1:]}
    assert verdicts[("strong", "weak")] == "strong better"
    assert verdicts[("strong", "twin")] == "tie"
    assert table[0][3] == "success A - B [points]" and len(table) == 4


def test_a_ratio_of_sums_is_bootstrapped_over_whole_walks():
    # every walk spends the same share of its time on the wrong person: the interval has zero width
    seconds = {(w, s): 0.05 * (10 + w) for w in range(8) for s in range(2)}
    duration = {(w, s): 10.0 + w for w in range(8) for s in range(2)}
    walk = {k: k[0] for k in seconds}
    assert ratio_interval(seconds, duration, walk) == pytest.approx((0.05, 0.05, 0.05))
    # one walk of eight holds it all: the ratio of sums, not the mean of ratios; the interval reaches 0
    seconds = {k: (6.0 if k[0] == 0 else 0.0) for k in seconds}
    mean, low, high = ratio_interval(seconds, duration, walk)
    assert mean == pytest.approx(12.0 / sum(duration.values()))
    assert low == 0.0 and mean < high <= 6.0 / 10.0
    assert all(math.isnan(v) for v in ratio_interval({}, {}, {}))
