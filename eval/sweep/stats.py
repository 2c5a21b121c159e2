"""The statistics of a verdict: intervals of success rates and paired comparisons of followers.

- :func:`wilson_interval`: the Wilson score interval of a success rate (a
  0/1 outcome: Student's t gives nonsense such as ``50 ± 635%`` for two
  episodes, and intervals past 0 and 100%).
- :func:`paired_difference`: the difference of two followers' means on the
  episodes both ran (same walk, seed and conditions), with a bootstrap
  interval that resamples whole walks (the seeds of one walk are not
  independent) and a two-sided bootstrap p-value.
- :func:`holm`: Holm's step-down correction of several p-values (family-wise
  error rate), for the "better than" matrix of every pair.
"""

from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import dataclass
from typing import Any, Hashable, Mapping, Sequence

import numpy as np
from scipy import stats

#: Bootstrap resamples of :func:`paired_difference`.
BOOTSTRAP_RESAMPLES = 2000


def succeeded(row: dict[str, Any]) -> bool:
    """Whether a result row is a successful episode (a failed cell, where the follower raised, is not)."""
    return row["status"] == "ok" and bool(row["success"])


def wilson_interval(successes: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a success rate ``successes / n`` (fractions in [0, 1]; NaN for ``n = 0``)."""
    if n == 0:
        return math.nan, math.nan
    if not 0 <= successes <= n:
        raise ValueError(f"successes must be in [0, {n}], got {successes}")
    z = float(stats.norm.ppf(0.5 + confidence / 2))
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def format_rate(values: Sequence[float]) -> str:
    """A success rate and its Wilson interval in percent: ``83% [71, 91]`` (``n/a`` when empty)."""
    n = len(values)
    if n == 0:
        return "n/a"
    k = int(round(float(np.sum(values))))
    low, high = wilson_interval(k, n)
    return f"{100 * k / n:.0f}% [{100 * low:.0f}, {100 * high:.0f}]"


@dataclass(frozen=True)
class PairedDifference:
    """Mean of ``a - b`` over paired episodes, its bootstrap interval and two-sided p-value."""

    mean: float
    low: float
    high: float
    p_value: float
    pairs: int
    clusters: int


def paired_difference(a: Mapping[Any, float], b: Mapping[Any, float], cluster_of: Mapping[Any, Hashable],
                      *, confidence: float = 0.95, resamples: int = BOOTSTRAP_RESAMPLES,
                      seed: int = 0) -> PairedDifference:
    """The difference ``a - b`` on the episodes both ran, bootstrapped by cluster (walk).

    Parameters
    ----------
    a, b
        Episode key -> metric value of each follower (NaN values drop the pair).
    cluster_of
        Episode key -> its cluster (the walk); whole clusters are resampled.
    confidence
        Of the percentile interval.
    resamples
        Bootstrap resamples.
    seed
        Seeds the resampling (the same inputs give the same interval).

    Returns
    -------
    PairedDifference
        NaN everywhere when no episode is shared.
    """
    keys = [k for k in a if k in b and math.isfinite(a[k]) and math.isfinite(b[k])]
    if not keys:
        return PairedDifference(math.nan, math.nan, math.nan, math.nan, 0, 0)
    mean, low, high, boot, clusters = _cluster_ratio({k: a[k] - b[k] for k in keys}, {k: 1.0 for k in keys},
                                                     cluster_of, confidence, resamples, seed)
    if np.all(boot == 0.0):
        p_value = 1.0
    else:
        p_value = float(min(1.0, 2 * min(np.mean(boot <= 0.0), np.mean(boot >= 0.0))))
    return PairedDifference(mean, low, high, p_value, len(keys), clusters)


def ratio_interval(numerator: Mapping[Any, float], denominator: Mapping[Any, float],
                   cluster_of: Mapping[Any, Hashable], *, confidence: float = 0.95,
                   resamples: int = BOOTSTRAP_RESAMPLES, seed: int = 0) -> tuple[float, float, float]:
    """``sum(numerator) / sum(denominator)`` over episodes, with its interval bootstrapped by cluster (walk).

    E.g. the share of time spent on the wrong person: seconds on the wrong person over the walks' durations.

    Parameters
    ----------
    numerator, denominator
        Episode key -> value (the same keys); keys whose values are not finite are dropped.
    cluster_of
        Episode key -> its cluster; whole clusters are resampled.
    confidence, resamples, seed
        As :func:`paired_difference`.

    Returns
    -------
    tuple of float
        The ratio and its percentile interval's low and high ends; NaN for no episode.
    """
    keys = [k for k in numerator if math.isfinite(numerator[k]) and math.isfinite(denominator[k])]
    if not keys:
        return math.nan, math.nan, math.nan
    mean, low, high, _, _ = _cluster_ratio({k: numerator[k] for k in keys}, {k: denominator[k] for k in keys},
                                           cluster_of, confidence, resamples, seed)
    return mean, low, high


def _cluster_ratio(numerator: Mapping[Any, float], denominator: Mapping[Any, float],
                   cluster_of: Mapping[Any, Hashable], confidence: float, resamples: int,
                   seed: int) -> tuple[float, float, float, np.ndarray, int]:
    """Ratio of sums, its percentile interval resampling whole clusters, the bootstrap ratios, the clusters."""
    sums: dict[Hashable, list[float]] = defaultdict(lambda: [0.0, 0.0])
    for k, value in numerator.items():
        entry = sums[cluster_of[k]]
        entry[0] += value
        entry[1] += denominator[k]
    totals = np.array([v[0] for v in sums.values()])
    weights = np.array([v[1] for v in sums.values()])
    rng = np.random.default_rng(seed)
    picks = rng.integers(0, len(totals), size=(resamples, len(totals)))
    boot = totals[picks].sum(axis=1) / weights[picks].sum(axis=1)
    alpha = 1 - confidence
    low, high = (float(v) for v in np.quantile(boot, [alpha / 2, 1 - alpha / 2]))
    return float(totals.sum() / weights.sum()), low, high, boot, len(totals)


def holm(p_values: Sequence[float]) -> list[float]:
    """Holm-adjusted p-values (same order as given; NaN stays NaN)."""
    indexed = sorted((p, i) for i, p in enumerate(p_values) if math.isfinite(p))
    adjusted = [math.nan] * len(p_values)
    running = 0.0
    m = len(indexed)
    for rank, (p, i) in enumerate(indexed):
        running = max(running, min(1.0, (m - rank) * p))
        adjusted[i] = running
    return adjusted


def episode_key(row: dict[str, Any]) -> tuple:
    """What pairs two followers' episodes: the walk, the seed and every condition."""
    return (row["scenario"], row["seed"], tuple(sorted((k, row[k]) for k in row if k.startswith("cond_"))))


def pairwise_table(rows: list[dict[str, Any]], labels: Sequence[str], *, alpha: float = 0.05) -> list[list[str]]:
    """Every pair of followers on their shared episodes: success and gap-error differences, Holm-corrected.

    ``labels`` in ranking order; a pair reads "row minus column".  A
    difference counts as a win only when its Holm-adjusted p-value is below
    ``alpha``; otherwise the pair is a tie.
    """
    by_label: dict[str, list[dict]] = defaultdict(list)
    for r in rows:
        by_label[r["label"]].append(r)
    pairs, results = [], []
    for i, first in enumerate(labels):
        for second in labels[i + 1:]:
            out = []
            for metric in ("success", "distance_error_rms_m"):
                a = {episode_key(r): float(r[metric]) for r in by_label[first]}
                b = {episode_key(r): float(r[metric]) for r in by_label[second]}
                clusters = {episode_key(r): r["scenario"] for r in by_label[first] + by_label[second]}
                out.append(paired_difference(a, b, clusters))
            pairs.append((first, second))
            results.append(out)
    adjusted = holm([r[0].p_value for r in results])
    table = [["follower A", "follower B", "paired episodes", "success A - B [points]", "p (Holm)",
              "gap error A - B [m]", "verdict"]]
    for (first, second), (succ, gap), p in zip(pairs, results, adjusted):
        if not succ.pairs:
            continue
        if math.isfinite(p) and p < alpha:
            verdict = f"{first} better" if succ.mean > 0 else f"{second} better"
        else:
            verdict = "tie"
        table.append([first, second, str(succ.pairs),
                      f"{100 * succ.mean:+.1f} [{100 * succ.low:+.1f}, {100 * succ.high:+.1f}]",
                      f"{p:.3f}" if p >= 1 / BOOTSTRAP_RESAMPLES else f"< {1 / BOOTSTRAP_RESAMPLES:g}",
                      f"{gap.mean:+.3f} [{gap.low:+.3f}, {gap.high:+.3f}]" if gap.pairs else "n/a", verdict])
    return table
