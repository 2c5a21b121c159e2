"""Two DAgger runs' rounds on the same validation episodes, paired (``python -m tools.compare_rounds``).

An ablation of ``dnn-hierarchy-v3``'s departure runs ``ftl dagger`` twice on
the same validation suite, with and without it; this prints (and with
``--out`` writes as a Markdown page) each arm's closed-loop figures with
their Wilson 95% intervals and the paired success difference (first arm minus
second), bootstrapped over walks (:func:`eval.learning.dagger.paired_success`),
then the same per walk family, with each arm's identity switches and seconds
on the wrong person per episode (where the other people are).
Exits 2 naming the file when an evaluation cannot be read or holds no
episodes, and when the two arms share no episode.

    python -m tools.compare_rounds docs/dnn-v3/dagger-gated docs/dnn-v3/dagger-base --names gated,base
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import defaultdict
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from eval.learning.dagger import paired_success
from eval.sweep.benchmark import walk_documents
from eval.tables import markdown_table
from vehicle_model.atomic import atomic_write_text
from vehicle_model.errors import ConfigError


def read_round(run: str | Path, round_index: int) -> dict[str, Any]:
    """``RUN/round-RR/evaluation.json``; ``ValueError`` naming the file when unreadable or without episodes."""
    path = Path(run) / f"round-{round_index:02d}" / "evaluation.json"
    try:
        row = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path}: cannot read a round's evaluation ({exc})") from None
    if not isinstance(row, dict) or not row.get("per_episode"):
        raise ValueError(f"{path}: holds no per-episode results (evaluated by an older ftl dagger?)")
    return row


def walk_families(scenarios: Sequence[str]) -> dict[str, str]:
    """Scenario reference -> its walk family, for the walks of a procedural suite (others: their own name)."""
    families: dict[str, str] = {}
    for suite in sorted({ref.rsplit("/", 1)[0] for ref in scenarios if "/" in ref}):
        try:
            families |= {ref: doc["walk_info"]["family"] for ref, doc in walk_documents(suite).items()}
        except (ConfigError, KeyError):
            continue
    return {ref: families.get(ref, Path(ref).stem) for ref in scenarios}


def family_table(rows: Sequence[dict[str, Any]], names: Sequence[str]) -> list[list[str]]:
    """Per walk family, on the episodes both arms ran: success of each, their difference, people metrics."""
    episodes = [{(e["scenario"], int(e["seed"])): e for e in row["per_episode"]} for row in rows]
    shared = sorted(set(episodes[0]) & set(episodes[1]))
    family = walk_families([scenario for scenario, _ in shared])
    by_family: dict[str, list[tuple[str, int]]] = defaultdict(list)
    for key in shared:
        by_family[family[key[0]]].append(key)

    def mean(arm: int, keys: list[tuple[str, int]], field: str) -> float:
        return float(np.mean([float(episodes[arm][k].get(field, np.nan)) for k in keys]))

    table = [["family", "episodes", *(f"{n} success" for n in names), f"{names[0]} - {names[1]} [points]",
              *(f"{n} identity switches / episode" for n in names), *(f"{n} s on the wrong person / episode"
                                                                      for n in names)]]
    for name in sorted(by_family):
        keys = by_family[name]
        rates = [mean(arm, keys, "success") for arm in (0, 1)]
        table.append([name, str(len(keys)), *(f"{100 * r:.0f}%" for r in rates), f"{100 * (rates[0] - rates[1]):+.0f}",
                      *(f"{mean(arm, keys, 'identity_switches'):.2f}" for arm in (0, 1)),
                      *(f"{mean(arm, keys, 'wrong_person_s'):.2f}" for arm in (0, 1))])
    return table


def comparison_page(rows: Sequence[dict[str, Any]], names: Sequence[str], round_index: int) -> str:
    """The Markdown page: one line per arm, then the paired difference of the first minus the second."""
    diff = paired_success(rows[0], rows[1])
    if diff.pairs == 0:
        raise ValueError(f"{names[0]} and {names[1]} share no validation episode: not the same episodes")
    table = markdown_table(
        [["arm", "episodes", "success [95% CI]", "collisions / episode", "gap error RMS [m]",
          "RN worst lap RMSE [%]"]]
        + [[name, str(row["episodes"]),
          f"{100 * row['success']:.1f}% [{100 * row['success_low']:.1f}, {100 * row['success_high']:.1f}]",
          f"{row['collisions_per_episode']:.3f}", f"{row['gap_error_rms_m']:.2f}",
          f"{row['rn_worst_lap_rmse_pct']:.2f}"] for name, row in zip(names, rows)])
    verdict = ("above 0: the first arm is better" if diff.low > 0 else
               "below 0: the second arm is better" if diff.high < 0 else "contains 0: a tie")
    return (f"# Round {round_index}: {names[0]} vs {names[1]}\n\n{table}\n\n"
            f"Paired success difference ({names[0]} - {names[1]}) on the {diff.pairs} episodes both ran "
            f"({diff.clusters} walks, bootstrapped over walks): {100 * diff.mean:+.1f} points, 95% interval "
            f"[{100 * diff.low:+.1f}, {100 * diff.high:+.1f}] -- {verdict}.\n\n"
            f"## By walk family\n\n{markdown_table(family_table(rows, names))}\n")


def main(argv: Sequence[str] | None = None) -> int:
    """Print (and optionally write) the comparison; 2 for unreadable input."""
    p = argparse.ArgumentParser(prog="python -m tools.compare_rounds", description=__doc__.split("\n")[0])
    p.add_argument("first", help="ftl dagger run folder of the first arm")
    p.add_argument("second", help="ftl dagger run folder of the second arm")
    p.add_argument("--round", type=int, default=0, help="round compared (0: the starting networks)")
    p.add_argument("--names", default="first,second", help="the arms' names, comma separated")
    p.add_argument("--out", default=None, help="write the page here too")
    args = p.parse_args(argv)
    names = [n.strip() for n in args.names.split(",")]
    try:
        if len(names) != 2 or not all(names):
            raise ValueError(f"--names: two names separated by a comma expected, got {args.names!r}")
        rows = [read_round(run, args.round) for run in (args.first, args.second)]
        page = comparison_page(rows, names, args.round)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(page, end="")
    if args.out:
        atomic_write_text(Path(args.out), page)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
