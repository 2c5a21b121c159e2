"""Fold a sweep folder's per-cell results into one file, to keep the folder in git.

    python -m tools.pack_results docs/leaderboard/runs/test-v1 docs/leaderboard/runs/tune-v1-val

A sweep writes one Parquet file per finished cell (thousands for a leaderboard);
:func:`eval.sweep.execution.pack_results` folds them into one, and the folder
stays a sweep that ``ftl benchmark --out`` resumes and ``--leaderboard-only``
rebuilds from.  The leaderboard's compute is committed that way as it goes
(``docs/leaderboard/runs/``; git ignores the per-cell files and trajectories),
so a machine that picks it up runs only what is missing.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from eval.sweep.execution import SPEC_FILE, pack_results


def main(argv: list[str] | None = None) -> int:
    """Pack each folder named; prints its row count."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folders", nargs="+", help="sweep output folders")
    args = parser.parse_args(argv)
    for folder in map(Path, args.folders):
        if not (folder / SPEC_FILE).is_file():
            print(f"error: {folder} is not a sweep folder (it has no {SPEC_FILE})", file=sys.stderr)
            return 2
        print(f"{folder}: {pack_results(folder)} rows")
    return 0


if __name__ == "__main__":
    sys.exit(main())
