"""The leaderboard's account of the safety filter: every follower without and with the TTC brake under it.

A follower's twin is the entry labelled ``<label> +ttc`` (``ftl benchmark --safety ttc``).  Per follower, on
the episodes both ran: collisions with anyone per episode, success (95% Wilson intervals), the paired success
difference with minus without (95% bootstrap interval over walks), and the brake's interventions per minute of
driving, overall and on the episodes that were collision-free without it.  The pooled row pairs every
follower's episodes at once (walks as the bootstrap's clusters).
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

from eval.sweep.report import format_mean_ci, mean_ci
from eval.sweep.stats import episode_key, format_rate, paired_difference

SUFFIX = " +ttc"


def twins(labels: Sequence[str]) -> list[tuple[str, str]]:
    """``(without, with)`` label pairs present among ``labels``."""
    present = set(labels)
    return [(label, label + SUFFIX) for label in labels if not label.endswith(SUFFIX) and label + SUFFIX in present]


def _collided(row: dict[str, Any]) -> float:
    return float(row["collisions"]) + float(row.get("collisions_others", 0.0))


def safety_table(ok: list[dict[str, Any]], labels: Sequence[str],
                 duration_s: Mapping[str, float]) -> list[list[str]] | None:
    """The table (None when no follower ran with its twin); ``duration_s``: each walk's length, s."""
    pairs = twins(labels)
    if not pairs:
        return None
    by_label: dict[str, dict[tuple, dict[str, Any]]] = {}
    for r in ok:
        by_label.setdefault(r["label"], {})[episode_key(r)] = r
    table = [["follower", "paired episodes", "collisions with anyone / episode without", "with",
              "success without", "with", "success with - without [points]", "interventions / min",
              "on episodes collision-free without"]]
    pooled_a: dict[tuple, float] = {}
    pooled_b: dict[tuple, float] = {}
    pooled_cluster: dict[tuple, str] = {}
    totals = [0.0, 0.0, 0.0, 0.0]  # interventions, minutes; the same on collision-free episodes
    for without, with_ in pairs:
        a, b = by_label.get(with_, {}), by_label.get(without, {})
        keys = [k for k in a if k in b]
        if not keys:
            continue
        diff = paired_difference({k: float(a[k]["success"]) for k in keys}, {k: float(b[k]["success"]) for k in keys},
                                 {k: k[0] for k in keys})
        mine = [0.0, 0.0, 0.0, 0.0]
        for k in keys:
            minutes = duration_s[k[0]] / 60.0
            mine[0] += float(a[k]["safety_interventions"])
            mine[1] += minutes
            if _collided(b[k]) == 0.0:
                mine[2] += float(a[k]["safety_interventions"])
                mine[3] += minutes
            pooled_a[(without, *k)], pooled_b[(without, *k)] = float(a[k]["success"]), float(b[k]["success"])
            pooled_cluster[(without, *k)] = k[0]
        totals = [t + m for t, m in zip(totals, mine)]
        table.append([without, str(len(keys)), format_mean_ci(*mean_ci([_collided(b[k]) for k in keys])),
                      format_mean_ci(*mean_ci([_collided(a[k]) for k in keys])),
                      format_rate([float(b[k]["success"]) for k in keys]),
                      format_rate([float(a[k]["success"]) for k in keys]),
                      f"{100 * diff.mean:+.1f} [{100 * diff.low:+.1f}, {100 * diff.high:+.1f}]",
                      _per_minute(mine[0], mine[1]), _per_minute(mine[2], mine[3])])
    if len(table) == 1:
        return None
    pooled = paired_difference(pooled_a, pooled_b, pooled_cluster)
    table.append(["all followers (pooled)", str(pooled.pairs), "", "", "", "",
                  f"{100 * pooled.mean:+.1f} [{100 * pooled.low:+.1f}, {100 * pooled.high:+.1f}]",
                  _per_minute(totals[0], totals[1]), _per_minute(totals[2], totals[3])])
    return table


def _per_minute(count: float, minutes: float) -> str:
    return f"{count / minutes:.2f}" if minutes > 0 and math.isfinite(count) else "n/a"
