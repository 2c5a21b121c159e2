"""The ``ftl`` command line: thin, no logic of its own.

User mistakes (unknown ids, bad files, bad values) print one line to stderr
and exit with status 2; nothing already written is touched.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any, Sequence

from rich.console import Console
from rich.table import Table

from vehicle_model.errors import FtlError


def _jsonable(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _cmd_list(args: argparse.Namespace, console: Console) -> int:
    import followers
    from eval.scenarios import SCENARIOS

    if args.json:
        print(json.dumps({
            "followers": [{"id": s.id, "description": s.description} for s in followers.registered()],
            "scenarios": [{"id": s.id, "description": s.description, "success": s.success,
                           "duration_s": s.duration_s} for s in SCENARIOS.values()],
        }, indent=2))
        return 0
    table = Table(title="followers")
    table.add_column("id")
    table.add_column("description")
    for spec in followers.registered():
        table.add_row(spec.id, spec.description)
    console.print(table)
    table = Table(title="scenarios")
    for column in ("id", "duration [s]", "success", "description"):
        table.add_column(column)
    for scenario in SCENARIOS.values():
        table.add_row(scenario.id, f"{scenario.duration_s:g}", scenario.success, scenario.description)
    console.print(table)
    return 0


def _cmd_run(args: argparse.Namespace, console: Console) -> int:
    import followers
    from eval.metrics import compute_metrics
    from eval.plots import plot_episode
    from eval.runner import run_episode
    from eval.scenarios import get_scenario

    scenario = get_scenario(args.scenario)
    follower = followers.make(args.follower)
    if args.seed < 0:
        raise FtlError(f"--seed must be >= 0, got {args.seed}")
    trajectory = run_episode(follower, scenario, args.seed)
    metrics = {k: _jsonable(v) for k, v in compute_metrics(trajectory).items()}
    out = Path(args.out)
    stem = f"{follower.id}__{scenario.id}__seed{args.seed}"
    saved = trajectory.save(out / f"{stem}.npz")
    plot = plot_episode(trajectory, out / f"{stem}.png")
    (out / f"{stem}.metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
    if args.json:
        print(json.dumps(metrics))
        return 0
    table = Table(title=f"{follower.id} on {scenario.id}, seed {args.seed}")
    table.add_column("metric")
    table.add_column("value", justify="right")
    for name, value in metrics.items():
        table.add_row(name, "n/a" if value is None else (f"{value:.3f}" if isinstance(value, float) else str(value)))
    console.print(table)
    console.print(f"trajectory: {saved}\nplot:       {plot}")
    return 0


def _cmd_show(args: argparse.Namespace, console: Console) -> int:
    from eval.drive_log import read_drive_log
    from eval.show import contact_sheet, drive_gif

    log = read_drive_log(args.log)
    out = Path(args.out) if args.out else Path(args.log).parent
    stem = Path(args.log).name.split(".h5")[0]
    sheet = contact_sheet(log, out / f"{stem}.contact.png")
    gif = drive_gif(log, out / f"{stem}.gif")
    console.print(f"{len(log)} frames{'' if log.complete else ' (incomplete log)'}\ncontact sheet: {sheet}\n"
                  f"animation:     {gif}")
    return 0


def _cmd_record(args: argparse.Namespace, console: Console) -> int:
    from rich.progress import Progress

    from eval.record import PAPER_COUNTS, paper_protocol, record_protocol
    from vehicle_model.render import RenderSettings

    if args.workers < 1:
        raise FtlError(f"--workers must be >= 1, got {args.workers}")
    plans = paper_protocol(args.scale)
    settings = RenderSettings.preset(args.resolution)
    out = Path(args.out)
    console.print(f"{len(plans)} logs, {sum(p.frames for p in plans):,} frames at {settings.height_px}x"
                  f"{settings.width_px} into {out}")
    with Progress(console=console) as progress:
        task = progress.add_task("logs", total=len(plans))

        def done(name: str, skipped: bool) -> None:
            progress.advance(task)
            if skipped:
                progress.console.print(f"  {name}: already complete, skipped")

        manifest = record_protocol(out, plans, settings, args.workers, done)
    t = manifest["totals"]
    table = Table(title=f"recorded at scale {args.scale:g} (the paper's counts are at scale 1)")
    for column in ("set", "logs", "frames", "paper logs", "paper frames"):
        table.add_column(column, justify="right")
    table.add_row("regression train", str(t["regression_train_logs"]), f"{t['regression_train_frames']:,}",
                  str(PAPER_COUNTS["regression_train_logs"]), f"{PAPER_COUNTS['regression_train_frames']:,}")
    table.add_row("classifier train", str(t["classifier_train_logs"]), f"{t['classifier_train_frames']:,}",
                  str(PAPER_COUNTS["classifier_train_logs"]), f"{PAPER_COUNTS['classifier_train_frames']:,}")
    table.add_row("regression test", str(t["regression_test_logs"]), f"{t['regression_test_frames']:,}", "", "")
    table.add_row("classifier test", str(t["classifier_test_logs"]), f"{t['classifier_test_frames']:,}", "", "")
    console.print(table)
    console.print(f"manifest: {out / 'manifest.json'}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``ftl``."""
    parser = argparse.ArgumentParser(prog="ftl", description="follow-the-leader: compare follower strategies")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("list", help="list registered followers and built-in scenarios")
    p.add_argument("--json", action="store_true", help="print JSON instead of tables")
    p.set_defaults(handler=_cmd_list)
    p = sub.add_parser("run", help="run one follower through one scenario")
    p.add_argument("--follower", required=True, help="registered follower id, e.g. expert-v1")
    p.add_argument("--scenario", required=True, help="scenario id (e.g. lap-ccw-12) or a .yaml file")
    p.add_argument("--seed", type=int, default=0, help="episode seed (default 0)")
    p.add_argument("--json", action="store_true", help="print the metrics as one JSON object")
    p.add_argument("--out", default="runs", help="folder for the trajectory, plot and metrics (default runs/)")
    p.set_defaults(handler=_cmd_run)
    p = sub.add_parser("show", help="contact sheet PNG and animated GIF of a drive log")
    p.add_argument("log", help="drive log (.h5 or .h5.partial)")
    p.add_argument("--out", default=None, help="folder for the pictures (default: beside the log)")
    p.set_defaults(handler=_cmd_show)
    p = sub.add_parser("record", help="record drive logs of the paper's data protocol with expert-v1")
    p.add_argument("--protocol", choices=["paper"], required=True, help="the protocol (only 'paper')")
    p.add_argument("--out", required=True, help="output folder (re-running skips complete logs)")
    p.add_argument("--scale", type=float, default=1.0, help="multiplies every log's frame count (1: the paper's)")
    p.add_argument("--workers", type=int, default=1, help="worker processes (default 1)")
    p.add_argument("--resolution", default="small", help="renderer preset: small, medium, large, native")
    p.set_defaults(handler=_cmd_record)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``ftl`` console script."""
    args = build_parser().parse_args(argv)
    console = Console()
    try:
        return args.handler(args, console)
    except FtlError as err:
        print(f"ftl: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
