"""``ftl record`` and ``ftl show``: drive logs."""

from __future__ import annotations

import argparse
from pathlib import Path

from eval.learning import DATASETS, PROTOCOLS, SPLITS
from ftl.render import Output


def cmd_show(args: argparse.Namespace, out: Output) -> int:
    """Contact sheet and GIF of a drive log."""
    from eval.learning.drive_log import read_drive_log
    from eval.learning.show import contact_sheet, drive_gif

    log = read_drive_log(args.log)
    folder = Path(args.out) if args.out else Path(args.log).parent
    stem = Path(args.log).name.split(".h5")[0]
    sheet = contact_sheet(log, folder / f"{stem}.contact.png")
    gif = drive_gif(log, folder / f"{stem}.gif")
    out.line(f"{len(log)} frames{'' if log.complete else ' (incomplete log)'}\ncontact sheet: {sheet}\n"
             f"animation:     {gif}")
    return 0


def cmd_record(args: argparse.Namespace, out: Output) -> int:
    """Record the logs of a protocol, with a progress bar; resumable."""
    from eval.learning.protocols import protocol_logs
    from eval.learning.recorder import counts_table, record_protocol
    from vehicle_model.render import RenderSettings

    plans = protocol_logs(args.protocol, args.scale, args.split, args.dataset)
    settings = RenderSettings.preset(args.resolution)
    folder = Path(args.out)
    out.note(f"{len(plans)} logs, {sum(p.frames for p in plans):,} frames at {settings.height_px}x"
             f"{settings.width_px} into {folder}")
    with out.progress() as progress:
        task = progress.add_task("logs", total=len(plans))

        def done(name: str, skipped: bool) -> None:
            progress.advance(task)
            if skipped:
                progress.console.print(f"  {name}: already complete, skipped")

        manifest = record_protocol(folder, plans, settings, args.workers, done, args.driver, args.protocol)
    if args.json:
        out.json({"manifest": str(folder / "manifest.json"), "totals": manifest["totals"],
                  "paper": manifest["paper"]})
        return 0
    out.table(f"recorded at scale {args.scale:g} (the paper's counts are at scale 1)", counts_table(manifest))
    out.line(f"manifest: {folder / 'manifest.json'}")
    return 0


def add_parsers(sub: argparse._SubParsersAction) -> None:
    """Add ``show`` and ``record``."""
    p = sub.add_parser("show", help="contact sheet PNG and animated GIF of a drive log")
    p.add_argument("log", help="drive log (.h5 or .h5.partial)")
    p.add_argument("--out", default=None, help="folder for the pictures (default: beside the log)")
    p.set_defaults(handler=cmd_show)
    p = sub.add_parser("record", help="record drive logs of a data protocol (the paper's, the extended one, "
                                      "the stereo detectors', or tune-v2's)")
    p.add_argument("--protocol", choices=PROTOCOLS, required=True,
                   help="paper: the paper's logs with expert-v1; extended: expert-v2 walks for a follower that "
                        "drives (stops, stop-and-go, short gaps, exits, exploration); detector: random car and "
                        "pedestrian poses over 0.5-9.5 m and the whole view, haze, the pedestrian absent; tune-v2: "
                        "expert-v3 through every walk of tune-v2/train (other people, clutter, every sensing "
                        "condition), the paper's classifier logs and test laps; people: detector v2's random views "
                        "of several people (look-alikes, generated people) among person-like poles, ray-cast "
                        "visibility")
    p.add_argument("--out", required=True, help="output folder (re-running skips complete logs)")
    p.add_argument("--scale", type=float, default=1.0, help="multiplies every log's frame count (1: the paper's)")
    p.add_argument("--workers", type=int, default=1, help="worker processes (default 1)")
    p.add_argument("--resolution", default="small", help="renderer preset: small, medium, large, native")
    p.add_argument("--split", choices=SPLITS, default="all", help="record only this split's logs (default all)")
    p.add_argument("--dataset", choices=DATASETS, default="all",
                   help="record only this data set's logs (default all)")
    p.add_argument("--driver", default=None,
                   help="a follower that drives while the protocol's expert labels the states it visits (DAgger)")
    p.add_argument("--json", action="store_true", help="print the manifest's counts as JSON")
    p.set_defaults(handler=cmd_record)
