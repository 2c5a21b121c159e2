"""What a recorded data folder holds, by walk family (``python -m tools.record_summary DATA``).

For the closed-loop recordings of ``ftl record`` (``--protocol tune-v2``
above all): per family of walk (the log name without its split, data set and
walk number), the logs, frames, the share driven with exploration noise and,
where the logs carry every person's ray-cast seen share (``visible_fraction``),
the share of frames in which someone besides the leader is seen and in which
the leader is not (hidden or out of the view).  Prints a Markdown table, and
with ``--out`` writes it with the folder's totals as a page (headings
``Totals`` and ``By family``) that the data statements quote through
``python -m tools.sync_docs``.

    python -m tools.record_summary data/tune-v2 --out docs/tune-v2-data/record-summary.md
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

from eval.learning.drive_log import VISIBLE_FRACTION, read_drive_log
from eval.tables import markdown_table
from vehicle_model.atomic import atomic_write_text
from vehicle_model.errors import ConfigError, FtlError
from vehicle_model.visibility import VISIBLE_FRACTION as SEEN_SHARE

#: A log name's split and data-set prefix, and its trailing walk number and sensing suffixes.
_PREFIX = re.compile(r"^(train|test)-(both|classifier|regression)(-v\d+)?-")
_SUFFIX = re.compile(r"(-\d+)?(-[AB])?(-haze)?$")


def family_of(file: str) -> str:
    """The family of a log file: ``train-both-crossing-3009.h5`` -> ``crossing``."""
    stem = _PREFIX.sub("", Path(file).stem)
    return _SUFFIX.sub("", stem) or stem


def summarise(data: str | Path) -> list[dict]:
    """One row per family (sorted by name) and a last row ``all``: logs, frames, explored, seen shares."""
    data = Path(data)
    try:
        logs = json.loads((data / "manifest.json").read_text())["logs"]
    except (OSError, json.JSONDecodeError, KeyError, TypeError) as exc:
        raise ConfigError(f"{data / 'manifest.json'}: not a recording's manifest ({exc})") from None
    groups: dict[str, dict[str, float]] = defaultdict(lambda: defaultdict(float))
    for entry in logs:
        row = groups[family_of(entry["file"])]
        row["logs"] += 1
        row["frames"] += entry["frames"]
        row["explored_frames"] += entry["frames"] if entry.get("explore") else 0
        log = read_drive_log(data / entry["file"], frames=False)
        if VISIBLE_FRACTION in log.series:
            seen = np.asarray(log.series[VISIBLE_FRACTION]) >= SEEN_SHARE
            row["people_frames"] += len(seen)
            row["others_seen"] += float(seen[:, 1:].any(axis=1).sum())
            row["leader_unseen"] += float((~seen[:, 0]).sum())
    total: dict[str, float] = defaultdict(float)
    for row in groups.values():
        for key, value in row.items():
            total[key] += value
    return [{"family": name, **groups[name]} for name in sorted(groups)] + [{"family": "all", **total}]


def _share(row: dict, key: str, of: str) -> str:
    return f"{100 * row.get(key, 0) / row[of]:.0f}%" if row.get(of) else "n/a"


def family_table(rows: list[dict]) -> str:
    """:func:`summarise`'s rows as a Markdown table."""
    return markdown_table([["family", "logs", "frames", "explored", "someone else seen", "leader not seen"]]
                          + [[r["family"], f"{int(r['logs'])}", f"{int(r['frames']):,}",
                              _share(r, "explored_frames", "frames"), _share(r, "others_seen", "people_frames"),
                              _share(r, "leader_unseen", "people_frames")] for r in rows])


def totals_line(data: str | Path) -> str:
    """The manifest's training and test frames of each data set, in one sentence."""
    totals = json.loads((Path(data) / "manifest.json").read_text()).get("totals", {})
    parts = [f"{totals[f'{d}_{s}_frames']:,} {d} {s} frames in {totals[f'{d}_{s}_logs']} logs"
             for s in ("train", "test") for d in ("classifier", "regression", "detector", "people")
             if totals.get(f"{d}_{s}_frames")]
    return "; ".join(parts) + " (a log marked for both networks counts in each)."


def main(argv: list[str] | None = None) -> int:
    """Print ``argv``'s data folder by family (and write it with ``--out``); 2 for a folder that is not a recording."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("data", help="a folder written by ftl record (logs + manifest.json)")
    parser.add_argument("--out", help="also write the totals and the table as a Markdown page here")
    args = parser.parse_args(argv)
    try:
        rows = summarise(args.data)
    except (FtlError, OSError) as exc:
        print(f"record_summary: {exc}", file=sys.stderr)
        return 2
    table = family_table(rows)
    print(table)
    if args.out:
        out = Path(args.out)
        out.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(out, f"# {args.data} (python -m tools.record_summary)\n\n## Totals\n\n"
                               f"{int(rows[-1]['logs'])} logs, {int(rows[-1]['frames']):,} frames: "
                               f"{totals_line(args.data)}\n\n## By family\n\n{table}\n")
        print(f"written: {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
