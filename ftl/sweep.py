"""``ftl sweep``, ``ftl report`` and ``ftl demo``: grids of episodes and their report."""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import Any

from ftl.render import Output


def _run(spec: Any, folder: Path, workers: int, scheduler: str | None, out: Output) -> dict[str, int]:
    from eval.sweep.execution import run_sweep

    cells = spec.cells()
    grid = " x ".join(f"{len(v)} {k}" for k, v in spec.conditions.items()) or "no condition grid"
    out.note(f"{spec.name}: {len(spec.followers)} followers x {len(spec.scenarios)} scenarios x "
             f"{len(spec.seeds)} seeds x ({grid}) = {len(cells)} cells -> {folder}"
             + (f" on the Dask scheduler {scheduler}" if scheduler else f" ({workers} local workers)"))
    with out.progress("failed") as progress:
        task = progress.add_task("cells", total=None, failed="0 failed")

        def done(row: dict, counts: Any) -> None:
            progress.update(task, total=counts.total, completed=counts.done, failed=f"{counts.failed} failed")
            if row["status"] != "ok":
                progress.console.print(f"  failed: {row['label']} on {row['scenario']} seed {row['seed']}: "
                                       f"{row['error']}")

        counts = run_sweep(spec, folder, workers=workers, scheduler=scheduler, on_cell=done,
                           on_start=lambda c: progress.update(task, total=c.total))
    out.note(f"{counts.done} cells run ({counts.failed} failed), {counts.skipped} already finished; "
             f"results: {folder / 'results'}")
    return {"cells": counts.total, "run": counts.done, "failed": counts.failed, "skipped": counts.skipped}


def _report(folder: Path, report_dir: str | None, out: Output, allow_mixed: bool = False) -> dict:
    from eval.sweep.report import write_report

    with out.progress("name") as progress:
        task = progress.add_task("report", total=None, name="")
        return write_report(folder, report_dir, lambda done, total, name: progress.update(
            task, completed=done, total=total, name=name), allow_mixed=allow_mixed)


def _print_report(result: dict, out: Output, as_json: bool, counts: dict | None = None) -> None:
    if as_json:
        out.json({"report": str(result["report"]), "files": [str(f) for f in result["files"]],
                  "tables": result["tables"], **({"cells": counts} if counts else {})})
        return
    for title, rows in result["tables"].items():
        out.table(title, rows, right_from=2)
    out.line(f"report: {result['report']} ({len(result['files']) - 1} plots)")


def cmd_sweep(args: argparse.Namespace, out: Output) -> int:
    """Run every cell of a spec that is not finished yet."""
    from eval.sweep.spec import load_spec

    counts = _run(load_spec(args.spec), Path(args.out), args.workers, args.scheduler, out)
    if args.json:
        out.json({"results": str(Path(args.out) / "results"), "cells": counts})
    return 0


def cmd_report(args: argparse.Namespace, out: Output) -> int:
    """Write and print the report of a sweep folder."""
    _print_report(_report(Path(args.dir), args.report_dir, out, args.allow_mixed), out, args.json)
    return 0


def cmd_demo(args: argparse.Namespace, out: Output) -> int:
    """The packaged comparison sweep, then its report."""
    from eval.sweep.spec import demo_spec

    folder = Path(args.out)
    counts = _run(demo_spec(), folder, args.workers, None, out)
    _print_report(_report(folder, args.report_dir, out), out, args.json, counts)
    return 0


def add_parsers(sub: argparse._SubParsersAction) -> None:
    """Add ``sweep``, ``report`` and ``demo``."""
    workers = max(1, min(os.cpu_count() or 1, 2))
    p = sub.add_parser("sweep", help="run every cell of a sweep spec (followers x scenarios x seeds x conditions)")
    p.add_argument("spec", help="sweep spec YAML (see examples/)")
    p.add_argument("--out", required=True, help="output folder; re-running skips finished cells")
    p.add_argument("--workers", type=int, default=workers, help="local worker processes (default: up to 2)")
    p.add_argument("--scheduler", default=None, help="address of a Dask scheduler, e.g. tcp://10.0.0.5:8786")
    p.add_argument("--json", action="store_true", help="print the cell counts as JSON")
    p.set_defaults(handler=cmd_sweep)

    p = sub.add_parser("report", help="Markdown report, plots and a GIF of a sweep folder")
    p.add_argument("dir", help="the sweep's --out folder")
    p.add_argument("--report-dir", default=None, help="where to write (default DIR/report)")
    p.add_argument("--json", action="store_true", help="print the tables and files as JSON")
    p.add_argument("--allow-mixed", action="store_true",
                   help="merge a follower's rows made by different package versions, sources or settings")
    p.set_defaults(handler=cmd_report)

    p = sub.add_parser("demo", help="the newest version of every follower family on the paper's laps and four "
                                    "harder walks, then the report")
    p.add_argument("--out", default="runs/demo", help="sweep folder (default runs/demo)")
    p.add_argument("--workers", type=int, default=workers, help="local worker processes (default: up to 2)")
    p.add_argument("--report-dir", default=None, help="where to write the report (default OUT/report)")
    p.add_argument("--json", action="store_true", help="print the tables and files as JSON")
    p.set_defaults(handler=cmd_demo)
