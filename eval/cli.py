"""The ``ftl`` command line: thin, no logic of its own.

User mistakes (unknown ids, bad files, bad values) print one line to stderr
and exit with status 2; nothing already written is touched.
"""

from __future__ import annotations

import argparse
import json
import math
import os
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
    follower = followers.make(args.follower, **({"backend": args.backend} if args.backend else {}))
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
    plans = [p for p in paper_protocol(args.scale)
             if args.split in ("all", p.split) and args.dataset in ("all", p.dataset)]
    if args.driver:
        import followers
        followers.spec(args.driver)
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

        manifest = record_protocol(out, plans, settings, args.workers, done, args.driver)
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


def _cmd_nets_summary(args: argparse.Namespace, console: Console) -> int:
    from followers.dnn.summary import summary_rows

    hw = _resolution(args.resolution) if args.resolution else None
    rows = [row for size in (["compact", "paper"] if args.size == "both" else [args.size])
            for row in summary_rows(size, hw)]
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    table = Table(title="trainable parameters and inference FLOPs (batch 1; RN: one 5-frame sequence), "
                        "groups 1 -> groups 4")
    for column in ("net", "size", "input", "params g1", "params g4", "change", "paper", "FLOPs g1", "FLOPs g4",
                   "change", "paper"):
        table.add_column(column, justify="right")
    for r in rows:
        table.add_row(r["network"], r["size"], f"{r['input_hw'][0]}x{r['input_hw'][1]}",
                      f"{r['params_standard']:,}", f"{r['params_grouped']:,}", f"{r['params_pct']:+.2f}%",
                      f"{r['paper_params_pct']:+.2f}%", f"{r['flops_standard'] / 1e6:,.1f}M",
                      f"{r['flops_grouped'] / 1e6:,.1f}M", f"{r['flops_pct']:+.2f}%", f"{r['paper_flops_pct']:+.2f}%")
    console.print(table)
    console.print("paper: RN 2.23M -> 1.79M parameters, 3.95B -> 3.66B FLOPs; MCN 520K -> 493K (printed as "
                  "5.20K -> 4.93K), 200M -> 186M FLOPs")
    return 0


def _resolution(text: str) -> tuple[int, int]:
    try:
        h, w = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise FtlError(f"--resolution must look like 96x160, got {text!r}") from None
    if h < 16 or w < 16:
        raise FtlError(f"--resolution must be at least 16x16, got {text!r}")
    return h, w


def _cmd_train(args: argparse.Namespace, console: Console) -> int:
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    from eval.train import TrainSettings, Trainer

    settings = TrainSettings(args.network, args.data, size=args.size, groups=args.groups, epochs=args.epochs,
                             batch_size=args.batch_size, learning_rate=args.learning_rate,
                             momentum=args.momentum, seed=args.seed, samples_per_epoch=args.samples_per_epoch,
                             loader_workers=args.loader_workers,
                             memory_limit_bytes=int(args.memory_gb * 2**30), init=args.init)
    if args.threads:
        import torch
        torch.set_num_threads(args.threads)
    trainer = Trainer(settings, args.out)
    trainer.start(args.resume)
    epochs = settings.resolved_epochs
    where = "in memory" if trainer.samples.in_memory else "streamed from disk"
    console.print(f"{args.network.upper()} ({args.size}, groups {args.groups}): {len(trainer.ends):,} samples "
                  f"({where}), batch {settings.resolved_batch_size}, epochs {trainer.epoch + 1}-{epochs}")
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
               TextColumn("{task.fields[info]}"))
    with Progress(*columns, console=console) as progress:
        run = progress.add_task("epochs", total=epochs, completed=trainer.epoch, info="")
        while trainer.epoch < epochs:
            batch = progress.add_task(f"epoch {trainer.epoch + 1}", total=trainer.batches_per_epoch(), info="")
            row = trainer.train_epoch(lambda k, loss: progress.update(batch, completed=k, info=f"loss {loss:.4f}"))
            progress.remove_task(batch)
            progress.update(run, completed=trainer.epoch, info=f"loss {row['loss']:.4f}")
    console.print(f"network: {trainer.network_path}\nloss per epoch: {trainer.csv_path}")
    return 0


def _cmd_evaluate(args: argparse.Namespace, console: Console) -> int:
    from eval.dnn_eval import evaluate_mcn, evaluate_rn, write_evaluation
    from followers.dnn.shipped import shipped
    from followers.dnn.weights_io import load_network

    if args.mcn is None and args.rn is None and not args.shipped:
        raise FtlError("nothing to evaluate: give --mcn FILE and/or --rn FILE, or --shipped")
    out = Path(args.out)
    for kind, path in (("mcn", args.mcn), ("rn", args.rn)):
        if path is None and not args.shipped:
            continue
        net, _ = load_network(path or shipped(kind), kind)
        result = evaluate_mcn(net, args.data) if kind == "mcn" else evaluate_rn(net, args.data)
        files = write_evaluation(result, out)
        if kind == "mcn":
            table = Table(title=f"MCN on {result['frames']} held-out frames: accuracy "
                                f"{100 * result['accuracy']:.2f}% (target >= 99%)")
            table.add_column("true \\ predicted")
            table.add_column("not in view", justify="right")
            table.add_column("in view", justify="right")
            for name, counts, prec in zip(("not in view", "in view"), result["confusion"],
                                          result["precision_normalised"]):
                table.add_row(name, *(f"{c} ({p:.3f})" for c, p in zip(counts, prec)))
        else:
            table = Table(title=f"RN RMSE on held-out laps, % of range (target <= 20%); worst lap "
                                f"{result['worst_lap_rmse_pct']:.1f}%")
            for column in ("lap", "frames", "steering", "throttle"):
                table.add_column(column, justify="right")
            for lap in result["laps"]:
                table.add_row(lap["file"], str(lap["frames"]), f"{lap['steering_rmse_pct']:.1f}%",
                              f"{lap['throttle_rmse_pct']:.1f}%")
            for name, panel in result["panels"].items():
                table.add_row(f"[b]{name}[/b]", "", f"{panel['steering_rmse_pct']:.1f}%",
                              f"{panel['throttle_rmse_pct']:.1f}%")
        console.print(table)
        console.print("written: " + ", ".join(str(p) for p in files))
    return 0


def _cmd_export(args: argparse.Namespace, console: Console) -> int:
    from followers.dnn.export import export_hierarchy
    from followers.dnn.shipped import shipped

    frames = None
    if args.check_log:
        from eval.drive_log import read_drive_log
        frames = read_drive_log(args.check_log).frames[:args.check_frames]
    worst = export_hierarchy(args.mcn or shipped("mcn"), args.rn or shipped("rn"), args.out, frames)
    console.print(f"ONNX graphs in {args.out}; largest |onnxruntime - torch|: "
                  + ", ".join(f"{k} {v:.2e}" for k, v in worst.items()))
    return 0


def _sweep(spec, out: Path, workers: int, scheduler: str | None, console: Console) -> None:
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    from eval.sweep import run_sweep

    cells = spec.cells()
    grid = " x ".join(f"{len(v)} {k}" for k, v in spec.conditions.items()) or "no condition grid"
    console.print(f"{spec.name}: {len(spec.followers)} followers x {len(spec.scenarios)} scenarios x "
                  f"{len(spec.seeds)} seeds x ({grid}) = {len(cells)} cells -> {out}"
                  + (f" on the Dask scheduler {scheduler}" if scheduler else f" ({workers} local workers)"))
    columns = (TextColumn("cells"), BarColumn(), MofNCompleteColumn(), TextColumn("{task.fields[failed]} failed"),
               TimeRemainingColumn())
    with Progress(*columns, console=console) as progress:
        task = progress.add_task("cells", total=None, failed=0)

        def done(row, counts) -> None:
            progress.update(task, total=counts.total, completed=counts.done, failed=counts.failed)
            if row["status"] != "ok":
                progress.console.print(f"  failed: {row['label']} on {row['scenario']} seed {row['seed']}: "
                                       f"{row['error']}")

        counts = run_sweep(spec, out, workers=workers, scheduler=scheduler, on_cell=done,
                           on_start=lambda c: progress.update(task, total=c.total))
    console.print(f"{counts.done} cells run ({counts.failed} failed), {counts.skipped} already finished; "
                  f"results: {out / 'results'}")


def _cmd_sweep(args: argparse.Namespace, console: Console) -> int:
    from eval.sweep_spec import load_spec

    _sweep(load_spec(args.spec), Path(args.out), args.workers, args.scheduler, console)
    return 0


def _print_report(result: dict, console: Console) -> None:
    for title, rows in result["tables"].items():
        table = Table(title=title)
        for column in rows[0]:
            table.add_column(column, overflow="fold")
        for row in rows[1:]:
            table.add_row(*row)
        console.print(table)
    console.print(f"report: {result['report']} ({len(result['files']) - 1} plots)")


def _cmd_report(args: argparse.Namespace, console: Console) -> int:
    from eval.report import write_report

    _print_report(write_report(args.dir, args.report_dir), console)
    return 0


def _cmd_demo(args: argparse.Namespace, console: Console) -> int:
    from importlib import resources

    from eval.report import write_report
    from eval.sweep_spec import load_spec

    with resources.as_file(resources.files("eval") / "specs" / "demo.yaml") as path:
        spec = load_spec(path)
    out = Path(args.out)
    _sweep(spec, out, args.workers, None, console)
    result = write_report(out, args.report_dir)
    _print_report(result, console)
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
    p.add_argument("--backend", choices=["torch", "onnx"], default=None,
                   help="inference backend of a DNN follower (dnn-hierarchy-v1)")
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
    p.add_argument("--split", choices=["all", "train", "test"], default="all",
                   help="record only this split's logs (default all)")
    p.add_argument("--dataset", choices=["all", "classifier", "regression"], default="all",
                   help="record only this data set's logs (default all)")
    p.add_argument("--driver", default=None,
                   help="a follower that drives while expert-v1 labels the states it visits (DAgger)")
    p.set_defaults(handler=_cmd_record)

    p = sub.add_parser("nets", help="the DNN follower's networks")
    nets = p.add_subparsers(dest="nets_command", required=True)
    q = nets.add_parser("summary", help="parameters and FLOPs, groups 1 vs 4, beside the paper's")
    q.add_argument("--size", choices=["compact", "paper", "both"], default="both")
    q.add_argument("--resolution", default=None, help="input HxW replacing the presets', e.g. 96x160")
    q.add_argument("--json", action="store_true", help="print JSON rows")
    q.set_defaults(handler=_cmd_nets_summary)

    p = sub.add_parser("train", help="train the MCN or the RN on recorded drive logs")
    p.add_argument("network", choices=["mcn", "rn"])
    p.add_argument("--data", required=True, action="append",
                   help="folder written by ftl record (logs + manifest.json); repeat to pool several")
    p.add_argument("--out", required=True, help="run folder: train.csv, checkpoint.pt, mcn.pt/rn.pt")
    p.add_argument("--init", default=None, help="network file to start from (fine-tuning)")
    p.add_argument("--size", choices=["compact", "paper"], default="compact")
    p.add_argument("--groups", type=int, default=4, help="grouped-convolution cardinality (4; 1 = standard)")
    p.add_argument("--epochs", type=int, default=None, help="default: the paper's (MCN 100, RN 500)")
    p.add_argument("--batch-size", type=int, default=None, help="default: the paper's (MCN 8, RN 1)")
    p.add_argument("--learning-rate", type=float, default=0.01, help="static SGD learning rate (0.01)")
    p.add_argument("--momentum", type=float, default=0.0, help="SGD momentum (0: plain SGD, the paper's)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--samples-per-epoch", type=int, default=None, help="shuffled subset per epoch (default all)")
    p.add_argument("--threads", type=int, default=None, help="torch threads (default torch's)")
    p.add_argument("--loader-workers", type=int, default=0, help="reader processes when streaming from disk")
    p.add_argument("--memory-gb", type=float, default=6.0, help="frames above this size are streamed (6)")
    p.add_argument("--resume", action="store_true", help="continue the run in --out from its last epoch")
    p.set_defaults(handler=_cmd_train)

    p = sub.add_parser("evaluate", help="MCN confusion matrix and RN RMSE on the held-out split")
    p.add_argument("--data", required=True, help="folder written by ftl record")
    p.add_argument("--mcn", default=None, help="MCN network file")
    p.add_argument("--rn", default=None, help="RN network file")
    p.add_argument("--shipped", action="store_true", help="evaluate the shipped compact networks")
    p.add_argument("--out", default="runs/evaluate", help="folder for JSON and plots (runs/evaluate)")
    p.set_defaults(handler=_cmd_evaluate)

    p = sub.add_parser("export", help="ONNX of the MCN and the RN's streaming form, checked with onnxruntime")
    p.add_argument("--mcn", default=None, help="MCN network file (default: shipped)")
    p.add_argument("--rn", default=None, help="RN network file (default: shipped)")
    p.add_argument("--out", required=True, help="output folder (for --backend onnx / onnx_dir)")
    p.add_argument("--check-log", default=None, help="drive log whose frames check the export (default random)")
    p.add_argument("--check-frames", type=int, default=32, help="frames of --check-log to check (32)")
    p.set_defaults(handler=_cmd_export)

    p = sub.add_parser("sweep", help="run every cell of a sweep spec (followers x scenarios x seeds x conditions)")
    p.add_argument("spec", help="sweep spec YAML (see examples/)")
    p.add_argument("--out", required=True, help="output folder; re-running skips finished cells")
    p.add_argument("--workers", type=int, default=max(1, min(os.cpu_count() or 1, 2)),
                   help="local worker processes (default: up to 2)")
    p.add_argument("--scheduler", default=None, help="address of a Dask scheduler, e.g. tcp://10.0.0.5:8786")
    p.set_defaults(handler=_cmd_sweep)

    p = sub.add_parser("report", help="Markdown report, plots and a GIF of a sweep folder")
    p.add_argument("dir", help="the sweep's --out folder")
    p.add_argument("--report-dir", default=None, help="where to write (default DIR/report)")
    p.set_defaults(handler=_cmd_report)

    p = sub.add_parser("demo", help="every registered follower on the paper's laps and four harder walks, "
                                    "then the report")
    p.add_argument("--out", default="runs/demo", help="sweep folder (default runs/demo)")
    p.add_argument("--workers", type=int, default=max(1, min(os.cpu_count() or 1, 2)),
                   help="local worker processes (default: up to 2)")
    p.add_argument("--report-dir", default=None, help="where to write the report (default OUT/report)")
    p.set_defaults(handler=_cmd_demo)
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
