"""Build the items, write ``README.md`` beside them, report what failed (``python -m paper_figs``, ``ftl paper``)."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any, Sequence

from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from paper_figs.common import Context, MissingInput, Result
from paper_figs.items import ITEMS, NAMES
from vehicle_model.atomic import atomic_write_text
from vehicle_model.errors import FtlError

QUICK_SCALE = 0.05


def quick_data(out: Path) -> Path:
    """A tiny paper-protocol folder for ``--quick`` (recorded once, reused)."""
    from eval.learning.protocols import paper_protocol
    from eval.learning.recorder import record_protocol
    from vehicle_model.render import RenderSettings

    folder = out / "_quick-data"
    if not (folder / "manifest.json").is_file():
        record_protocol(folder, paper_protocol(QUICK_SCALE, split="test"), RenderSettings(), workers=2)
    return folder


def build(ctx: Context, only: Sequence[str] | None = None,
          on_item: Any = None) -> tuple[dict[str, Result], dict[str, str]]:
    """Every item (or those named), each on its own: a failing item does not stop the others."""
    ctx.out.mkdir(parents=True, exist_ok=True)
    built, failed = {}, {}
    for item in ITEMS:
        if only and item.NAME not in only:
            continue
        started = time.perf_counter()
        try:
            built[item.NAME] = item.build(ctx)
        except (MissingInput, FtlError, ValueError) as err:
            failed[item.NAME] = str(err)
        if on_item is not None:
            on_item(item, item.NAME in built, time.perf_counter() - started, failed.get(item.NAME))
    return built, failed


def _stored(ctx: Context) -> Path:
    return ctx.out / "_items"


def remember(ctx: Context, built: dict[str, Result], failed: dict[str, str]) -> None:
    """Keep each item's text (``out/_items/NAME.json``), so a later ``--only`` build keeps the others in the README."""
    folder = _stored(ctx)
    folder.mkdir(parents=True, exist_ok=True)
    for name, r in built.items():
        atomic_write_text(folder / f"{name}.json", json.dumps(
            {"ours": r.ours, "paper": r.paper, "difference": r.difference, "quick": ctx.quick}))
    for name in failed:
        (folder / f"{name}.json").unlink(missing_ok=True)


def labelled(label: str, text: str) -> list[str]:
    """``**label** text`` as one paragraph; a table (or any block starting with ``|``) on its own lines below."""
    if text.lstrip().startswith("|"):
        return [f"**{label}**", "", text, ""]
    return [f"**{label}** {text}", ""]


def write_readme(ctx: Context, failed: dict[str, str]) -> Path:
    """``README.md``: every item in the paper's order, ours beside the paper's and where they differ."""
    lines = ["# The paper's tables and figures, rebuilt", "",
             "Made by `python -m paper_figs" + (" --quick" if ctx.quick else "") + "` (also `ftl paper`) from this "
             "project's code, shipped networks, drive logs and episodes; the paper's values are quoted from "
             "*Follow the Leader* (`../shared/paper/follow-the-leader.tex` in the workspace) and labelled so. "
             + ("Quick build: small data and short episodes, the figures are not the full ones." if ctx.quick else
                ""), ""]
    for item in ITEMS:
        stored = _stored(ctx) / f"{item.NAME}.json"
        if item.NAME in failed:
            lines += [f"## {item.TITLE}", "", f"Not built: {failed[item.NAME]}", ""]
        elif stored.is_file():
            r = json.loads(stored.read_text())
            lines += [f"## {item.TITLE}", "", "**Ours.**", "", r["ours"], "", *labelled("The paper.", r["paper"]),
                      *labelled("Where and why they differ.", r["difference"])]
        else:
            lines += [f"## {item.TITLE}", "", f"Not built yet: `python -m paper_figs --only {item.NAME}`.", ""]
    return atomic_write_text(ctx.out / "README.md", "\n".join(lines))


def parser() -> argparse.ArgumentParser:
    """The arguments of ``python -m paper_figs`` and ``ftl paper``."""
    p = argparse.ArgumentParser(prog="python -m paper_figs", description="the paper's tables and figures, rebuilt")
    add_arguments(p)
    return p


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Options shared by ``python -m paper_figs`` and ``ftl paper``."""
    p.add_argument("--out", default="docs/paper", help="output folder (default docs/paper)")
    p.add_argument("--quick", action="store_true", help="every item from small data in a few minutes")
    p.add_argument("--only", action="append", choices=NAMES, help="build only this item (repeatable)")
    p.add_argument("--data", default=None,
                   help="paper-protocol drive logs (default data/paper-1; --quick records a tiny set)")
    p.add_argument("--device", default="cpu", help="torch device of the throughput table (cpu, cuda)")
    p.add_argument("--json", action="store_true", help="print the items' numbers as JSON")


def run(args: argparse.Namespace) -> int:
    """Build, write the README, print a summary; 1 if any item failed."""
    out = Path(args.out)
    data = Path(args.data) if args.data else (None if args.quick else Path("data/paper-1"))
    needs_data = not args.only or any(n in args.only for n in ("mcn-confusion", "rn-inference"))
    if data is None and needs_data:
        data = quick_data(out)
    ctx = Context(out, args.quick, data, args.device)

    wanted = [item for item in ITEMS if not args.only or item.NAME in args.only]
    console = Console(stderr=True)
    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                  TextColumn("{task.fields[item]}"), console=console, disable=not console.is_terminal) as progress:
        names = [item.NAME for item in wanted] + [""]  # build() reports them in this order
        task = progress.add_task("paper items", total=len(wanted), item=names[0])

        def report(item: Any, ok: bool, seconds: float, error: str | None) -> None:
            progress.console.print(f"{'built ' if ok else 'FAILED'} {item.NAME:<22} {seconds:6.1f} s"
                                   + ("" if ok else f"  {error}"))
            progress.advance(task)
            progress.update(task, item=names[int(progress.tasks[0].completed)])
        built, failed = build(ctx, args.only, report)
    remember(ctx, built, failed)
    readme = write_readme(ctx, failed)
    if args.json:
        print(json.dumps({name: r.numbers for name, r in built.items()} | {"failed": failed}, default=str, indent=1))
    print(f"{len(built)} items built, {len(failed)} failed" + (f" ({', '.join(failed)})" if failed else "")
          + f"; {readme}", file=sys.stderr)
    return 1 if failed else 0


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m paper_figs``."""
    try:
        return run(parser().parse_args(argv))
    except FtlError as err:
        print(f"paper_figs: error: {err}", file=sys.stderr)
        return 2
