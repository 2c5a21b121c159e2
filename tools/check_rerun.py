"""Does a re-run of a model card's commands land within the card's intervals? (``python -m tools.check_rerun``).

Reads two evaluation JSON files (or the folders holding them) written by
``ftl evaluate --detector`` for a detector v2: the card's, whose
``intervals`` give each headline figure's 95% interval over logs, and the
re-run's.  Prints one row per figure (the card's value and interval, the
re-run's value, whether it lies inside) and exits 1 when any figure lies
outside, 2 for a file that cannot be read.

    python -m tools.check_rerun docs/detector-v2/random-poses /tmp/rerun/docs/detector-v2/random-poses
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

from eval.tables import markdown_table
from vehicle_model.atomic import atomic_write_text

#: The file an evaluation folder holds.
EVALUATION_FILE = "people-eval.json"


def read_evaluation(path: str | Path) -> dict[str, Any]:
    """An evaluation's JSON (a folder means its :data:`EVALUATION_FILE`); ``ValueError`` naming the file."""
    path = Path(path)
    if path.is_dir():
        path = path / EVALUATION_FILE
    try:
        result = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path}: cannot read an evaluation ({exc})") from None
    if not isinstance(result, dict):
        raise ValueError(f"{path}: not an evaluation (a JSON object expected)")
    return result


def compare(card: dict[str, Any], rerun: dict[str, Any]) -> list[tuple[str, float, float, float, float, bool]]:
    """``(figure, card value, low, high, re-run value, inside)`` for each figure the card gives an interval of.

    A figure undefined in the card (NaN interval) is inside only when the re-run's is undefined too.
    """
    intervals = card.get("intervals")
    if not isinstance(intervals, dict) or not intervals:
        raise ValueError("the card's evaluation holds no intervals (evaluated before they were written: "
                         "re-run ftl evaluate on it)")
    rows = []
    for name, (low, high) in intervals.items():
        if name not in rerun:
            raise ValueError(f"the re-run's evaluation lacks the figure {name!r}")
        value = float(rerun[name])
        if math.isnan(low) or math.isnan(high):
            inside = math.isnan(value)
        else:
            inside = low <= value <= high
        rows.append((name, float(card[name]), float(low), float(high), value, inside))
    return rows


def main(argv: list[str] | None = None) -> int:
    """Print the comparison of ``argv``'s two evaluations; 0 when every figure lies inside, else 1 (2: bad input)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("card", help="the card's evaluation (people-eval.json or its folder)")
    parser.add_argument("rerun", help="the re-run's evaluation")
    parser.add_argument("--out", help="also write the table and the verdict as a Markdown page (heading Check)")
    args = parser.parse_args(argv)
    try:
        rows = compare(read_evaluation(args.card), read_evaluation(args.rerun))
    except ValueError as exc:
        print(f"check_rerun: {exc}", file=sys.stderr)
        return 2
    table = markdown_table([["figure", "card", "card's 95% interval", "re-run", "inside"]]
                           + [[name, f"{card:.4g}", f"[{low:.4g}, {high:.4g}]", f"{value:.4g}", "yes" if ok else "NO"]
                              for name, card, low, high, value, ok in rows])
    outside = [name for name, *_, ok in rows if not ok]
    verdict = (f"{len(rows) - len(outside)} of {len(rows)} figures inside the card's intervals"
               + (f"; outside: {', '.join(outside)}" if outside else ""))
    print(f"{table}\n{verdict}")
    if args.out:
        atomic_write_text(Path(args.out), f"# {args.rerun} against {args.card} (python -m tools.check_rerun)\n\n"
                                          f"## Check\n\n{table}\n\n{verdict}.\n")
    return 1 if outside else 0


if __name__ == "__main__":
    raise SystemExit(main())
