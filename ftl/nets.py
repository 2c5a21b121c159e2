"""``ftl nets summary``, ``ftl train``, ``ftl evaluate`` and ``ftl export``: the DNN follower's networks."""

from __future__ import annotations

import argparse

from followers.dnn.labels import THROTTLE_LABELS
from followers.dnn.shipped import RELEASES
from ftl.render import Output
from vehicle_model.errors import ConfigError, FtlError
from vehicle_model.extras import optional_imports


def _resolution(text: str) -> tuple[int, int]:
    try:
        h, w = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise FtlError(f"--resolution must look like 96x160, got {text!r}") from None
    if h < 16 or w < 16:
        raise FtlError(f"--resolution must be at least 16x16, got {text!r}")
    return h, w


def cmd_nets_summary(args: argparse.Namespace, out: Output) -> int:
    """Parameters and FLOPs of both networks, groups 1 vs 4, beside the paper's."""
    from followers.dnn.summary import PAPER_NOTE, summary_rows

    hw = _resolution(args.resolution) if args.resolution else None
    rows = [row for size in (["compact", "paper"] if args.size == "both" else [args.size])
            for row in summary_rows(size, hw)]
    if args.json:
        out.json(rows)
        return 0
    out.table("trainable parameters and inference FLOPs (batch 1; RN: one 5-frame sequence), groups 1 -> groups 4",
              [["net", "size", "input", "params g1", "params g4", "change", "paper", "FLOPs g1", "FLOPs g4",
                "change", "paper"]]
              + [[r["network"], r["size"], f"{r['input_hw'][0]}x{r['input_hw'][1]}", f"{r['params_standard']:,}",
                  f"{r['params_grouped']:,}", f"{r['params_pct']:+.2f}%", f"{r['paper_params_pct']:+.2f}%",
                  f"{r['flops_standard'] / 1e6:,.1f}M", f"{r['flops_grouped'] / 1e6:,.1f}M",
                  f"{r['flops_pct']:+.2f}%", f"{r['paper_flops_pct']:+.2f}%"] for r in rows], right_from=2)
    out.line(PAPER_NOTE)
    return 0


def cmd_train(args: argparse.Namespace, out: Output) -> int:
    """Train the MCN or the RN with a progress display; resumable."""
    from eval.learning.train import Trainer, TrainSettings

    settings = TrainSettings(args.network, args.data, size=args.size, groups=args.groups, epochs=args.epochs,
                             batch_size=args.batch_size, learning_rate=args.learning_rate,
                             momentum=args.momentum, seed=args.seed, samples_per_epoch=args.samples_per_epoch,
                             loader_workers=args.loader_workers,
                             memory_limit_bytes=int(args.memory_gb * 2**30), init=args.init,
                             throttle_label=args.throttle_label, optimizer=args.optimizer,
                             leader_gate=args.leader_gate)
    trainer = Trainer(settings, args.out, threads=args.threads)
    rows: list[dict] = []
    with out.progress("info") as progress:
        run = progress.add_task("epochs", total=settings.resolved_epochs, info="")
        batch = progress.add_task("batches", total=trainer.batches_per_epoch(), info="")

        def started(t: Trainer) -> None:
            where = "in memory" if t.samples.in_memory else "streamed from disk"
            progress.console.print(f"{args.network} ({args.size}, groups {args.groups}): "
                                   f"{len(t.ends):,} samples ({where}), batch {settings.resolved_batch_size}, "
                                   f"epochs {t.epoch + 1}-{settings.resolved_epochs}")
            progress.update(run, completed=t.epoch)

        def batch_done(epoch: int, k: int, loss: float) -> None:
            progress.update(batch, description=f"epoch {epoch}", completed=k, info=f"loss {loss:.4f}")

        def epoch_done(row: dict) -> None:
            rows.append(row)
            progress.update(run, completed=row["epoch"], info=f"loss {row['loss']:.4f}")

        network = trainer.fit(args.resume, on_start=started, on_batch=batch_done, on_epoch=epoch_done)
    if args.json:
        out.json({"network": str(network), "csv": str(trainer.csv_path), "epochs": rows})
        return 0
    out.line(f"network: {network}\nloss per epoch: {trainer.csv_path}")
    return 0


def _detector_for(where: str):
    """``(raw outputs function, config)`` of a detector network file (torch) or export folder (onnxruntime).

    Either version: a detector-v2 file or folder gives a
    :class:`~followers.vision.people_config.PeopleDetectorConfig`.
    """
    from pathlib import Path

    from followers.vision.people_detector import RUNTIMES, load_any_detector

    if where != "shipped" and Path(where).is_file():
        with optional_imports(__name__):
            import torch

        from followers.netfiles import load_network

        net, _ = load_network(where)
        if net.KIND not in RUNTIMES:
            raise ConfigError(f"{where} holds a {net.KIND} network, not a detector")

        def raw(frames):
            with torch.inference_mode():
                return net(torch.from_numpy(frames)).numpy()
        return raw, net.config
    detector = load_any_detector(where)
    return detector.raw, detector.config


def _evaluate_people(args: argparse.Namespace, out: Output, raw, config) -> int:
    """Detector v2's figures on a split of the people protocol."""
    from eval.learning.people_eval import evaluate_people_detector

    result, files = evaluate_people_detector(raw, config, args.data, args.out, args.threshold)
    if args.json:
        out.json(result | {"files": [str(f) for f in files]})
        return 0
    out.table(f"detector v2 on {result['frames']:,} frames ({result['people_shown']:,} people shown): recall "
              f"{100 * result['recall']:.2f}%, precision {100 * result['precision']:.2f}%, frames read exactly "
              f"{100 * result['exact_frames']:.2f}%, " + (
                  f"leader picked among look-alikes {100 * result['leader_picked']:.1f}% of "
                  f"{result['leader_pick_frames']:,} frames" if result["leader_pick_frames"]
                  else "no frame with the leader beside a look-alike"),
              [["range [m]", "people", "recall", "range err median", "bearing err median", "within 1σ r / b"]]
              + [[f"{b['range_m'][0]:g}-{b['range_m'][1]:g}", str(b["people"]), f"{100 * b['recall']:.1f}%",
                  f"{b['range_error_pct']:.1f}%", f"{b['bearing_error_rad']:.4f}",
                  f"{100 * b['within_1sigma_range']:.0f}% / {100 * b['within_1sigma_bearing']:.0f}%"]
                 for b in result["by_range"] if b["people"]], right_from=1)
    out.line("written: " + ", ".join(str(p) for p in files))
    return 0


def cmd_evaluate_detector(args: argparse.Namespace, out: Output) -> int:
    """The stereo detector's errors by range, detection rates and calibration on a split."""
    from eval.learning.detector_eval import evaluate_detector
    from followers.vision.people_config import PeopleDetectorConfig

    raw, config = _detector_for(args.detector)
    if isinstance(config, PeopleDetectorConfig):
        return _evaluate_people(args, out, raw, config)
    result, files = evaluate_detector(raw, config, args.data, args.out, args.threshold)
    if args.json:
        out.json(result | {"files": [str(f) for f in files]})
        return 0
    out.table(f"detector on {result['frames']} frames ({result['in_view_frames']} in view): accuracy "
              f"{100 * result['in_view_accuracy']:.2f}%, precision {100 * result['precision']:.2f}%, recall "
              f"{100 * result['recall']:.2f}%; within 1 sigma: range {100 * result['within_1sigma']['range']:.1f}%, "
              f"bearing {100 * result['within_1sigma']['bearing']:.1f}%",
              [["range [m]", "frames", "range err median", "p90", "(simulated)", "bearing err median", "p90",
                "(simulated)"]]
              + [[f"{b['range_m'][0]:g}-{b['range_m'][1]:g}", str(b["frames"]),
                  f"{b['range_error_pct']['median']:.1f}%", f"{b['range_error_pct']['p90']:.1f}%",
                  f"{b['simulated_detector']['range_error_pct']['median']:.1f}%",
                  f"{b['bearing_error_rad']['median']:.4f}", f"{b['bearing_error_rad']['p90']:.4f}",
                  f"{b['simulated_detector']['bearing_error_rad']['median']:.4f}"]
                 for b in result["bins"] if b["frames"]], right_from=1)
    out.line(f"median range error at 1-4 m {result['median_range_error_pct_1_4m']:.1f}% (target <= 8%), median "
             f"bearing error {result['median_bearing_error_rad']:.4f} rad (target <= 0.03)")
    out.line("written: " + ", ".join(str(p) for p in files))
    return 0


def cmd_evaluate(args: argparse.Namespace, out: Output) -> int:
    """MCN confusion matrix and RN RMSE on the held-out split, with their targets."""
    from eval.learning.offline_eval import evaluate_networks, summary_of

    if args.detector:
        return cmd_evaluate_detector(args, out)
    with out.progress("what") as progress:
        task = progress.add_task("evaluate", total=None, what="")
        done = evaluate_networks(args.data, args.out, args.mcn, args.rn, args.shipped, args.release,
                                 lambda n, total, what: progress.update(task, completed=n, total=total, what=what))
    if args.json:
        out.json([summary_of(result) | {"files": [str(f) for f in files]} for result, files in done])
        return 0
    for result, files in done:
        if result["network"] == "mcn":
            out.table(f"MCN on {result['frames']} held-out frames: accuracy {100 * result['accuracy']:.2f}% "
                      f"(target >= {100 * result['target_accuracy']:g}%); counts (precision-normalised)",
                      [["true \\ predicted", "not in view", "in view"]]
                      + [[name, *(f"{c} ({p:.3f})" for c, p in zip(counts, prec))] for name, counts, prec in
                         zip(("not in view", "in view"), result["confusion"], result["precision_normalised"])])
            walking = result["walking"]
            out.line(f"walking pedestrian (held-out laps, {walking['frames']} frames): accuracy "
                     f"{100 * walking['accuracy']:.2f}%, near the edge of the view ({walking['edge_frames']} "
                     f"frames) {100 * walking['edge_accuracy']:.2f}%")
        else:
            out.table(f"RN RMSE on held-out laps, % of range (target <= {result['target_rmse_pct']:g}%); worst lap "
                      f"{result['worst_lap_rmse_pct']:.1f}%", [["lap", "frames", "steering", "throttle"]]
                      + [[lap["file"], str(lap["frames"]), f"{lap['steering_rmse_pct']:.1f}%",
                          f"{lap['throttle_rmse_pct']:.1f}%"] for lap in result["laps"]]
                      + [[f"all {name}", "", f"{panel['steering_rmse_pct']:.1f}%",
                          f"{panel['throttle_rmse_pct']:.1f}%"] for name, panel in result["panels"].items()])
        out.line("written: " + ", ".join(str(p) for p in files))
    return 0


def cmd_export(args: argparse.Namespace, out: Output) -> int:
    """ONNX of both networks (or of the detector), checked against torch with onnxruntime."""
    from followers.dnn.export import export_hierarchy
    from followers.dnn.shipped import shipped

    frames = None
    if args.check_log:
        from eval.learning.drive_log import read_drive_log
        frames = read_drive_log(args.check_log).frames[:args.check_frames]
    if args.detector:
        from followers.vision.export import export_detector

        difference = export_detector(args.detector, args.out, frames)
        if args.json:
            out.json({"out": str(args.out), "max_abs_difference": difference})
        else:
            out.line(f"detector ONNX in {args.out}; largest |onnxruntime - torch| {difference:.2e}")
        return 0
    worst = export_hierarchy(args.mcn or shipped("mcn"), args.rn or shipped("rn"), args.out, frames)
    if args.json:
        out.json({"out": str(args.out), "max_abs_difference": worst})
        return 0
    out.line(f"ONNX graphs in {args.out}; largest |onnxruntime - torch|: "
             + ", ".join(f"{k} {v:.2e}" for k, v in worst.items()))
    return 0


def add_parsers(sub: argparse._SubParsersAction) -> None:
    """Add ``nets summary``, ``train``, ``evaluate`` and ``export``."""
    p = sub.add_parser("nets", help="the DNN follower's networks")
    nets = p.add_subparsers(dest="nets_command", required=True)
    q = nets.add_parser("summary", help="parameters and FLOPs, groups 1 vs 4, beside the paper's")
    q.add_argument("--size", choices=["compact", "paper", "both"], default="both")
    q.add_argument("--resolution", default=None, help="input HxW replacing the presets', e.g. 96x160")
    q.add_argument("--json", action="store_true", help="print JSON rows")
    q.set_defaults(handler=cmd_nets_summary)

    p = sub.add_parser("train", help="train the MCN, the RN or a stereo detector on recorded drive logs")
    p.add_argument("network", choices=["mcn", "rn", "detector", "detector-v2"],
                   help="detector-v2 trains on the people protocol's logs (ftl record --protocol people)")
    p.add_argument("--data", required=True, action="append",
                   help="folder written by ftl record (logs + manifest.json); repeat to pool several")
    p.add_argument("--out", required=True, help="run folder: train.csv, checkpoint.pt, mcn.pt/rn.pt")
    p.add_argument("--init", default=None, help="network file to start from (fine-tuning)")
    p.add_argument("--size", choices=["compact", "paper"], default="compact")
    p.add_argument("--groups", type=int, default=4, help="grouped-convolution cardinality (4; 1 = standard)")
    p.add_argument("--epochs", type=int, default=None, help="default: the paper's (MCN 100, RN 500)")
    p.add_argument("--batch-size", type=int, default=None, help="default: the paper's (MCN 8, RN 1)")
    p.add_argument("--learning-rate", type=float, default=None,
                   help="static learning rate (default 0.01 with SGD, 0.001 with Adam)")
    p.add_argument("--optimizer", choices=["sgd", "adam"], default=None,
                   help="default: SGD (the paper's) for the MCN and RN, Adam for the detectors")
    p.add_argument("--momentum", type=float, default=0.0, help="SGD momentum (0: plain SGD, the paper's)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--leader-gate", action="store_true",
                   help="RN: train on frames masked around the leader's track, as dnn-hierarchy-v3's RN sees them")
    p.add_argument("--throttle-label", choices=THROTTLE_LABELS, default="rc",
                   help="RN throttle target: rc (the recorded throttle, the paper's) or signed-brake "
                        "(brake frames labelled -25 RC)")
    p.add_argument("--samples-per-epoch", type=int, default=None, help="shuffled subset per epoch (default all)")
    p.add_argument("--threads", type=int, default=None, help="torch threads (default torch's)")
    p.add_argument("--loader-workers", type=int, default=0, help="reader processes when streaming from disk")
    p.add_argument("--memory-gb", type=float, default=6.0, help="frames above this size are streamed (6)")
    p.add_argument("--resume", action="store_true", help="continue the run in --out from its last epoch")
    p.add_argument("--json", action="store_true", help="print the epochs' rows as JSON")
    p.set_defaults(handler=cmd_train)

    p = sub.add_parser("evaluate", help="MCN confusion matrix and RN RMSE on the held-out split")
    p.add_argument("--data", required=True, help="folder written by ftl record")
    p.add_argument("--mcn", default=None, help="MCN network file")
    p.add_argument("--rn", default=None, help="RN network file")
    p.add_argument("--shipped", action="store_true", help="evaluate the shipped compact networks")
    p.add_argument("--release", choices=RELEASES, default="v1",
                   help="which shipped networks --shipped means: v1 (dnn-hierarchy-v1) or v2")
    p.add_argument("--detector", default=None,
                   help="evaluate the stereo detector instead: a network file, an export folder, or 'shipped'")
    p.add_argument("--threshold", type=float, default=0.5, help="the detector's in-view threshold (0.5)")
    p.add_argument("--out", default="runs/evaluate", help="folder for JSON and plots (runs/evaluate)")
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.set_defaults(handler=cmd_evaluate)

    p = sub.add_parser("export", help="ONNX of the MCN and the RN's streaming form, checked with onnxruntime")
    p.add_argument("--mcn", default=None, help="MCN network file (default: shipped)")
    p.add_argument("--rn", default=None, help="RN network file (default: shipped)")
    p.add_argument("--out", required=True, help="output folder (for --backend onnx / onnx_dir)")
    p.add_argument("--detector", default=None, help="export this detector network file instead of the hierarchy")
    p.add_argument("--check-log", default=None, help="drive log whose frames check the export (default random)")
    p.add_argument("--check-frames", type=int, default=32, help="frames of --check-log to check (32)")
    p.add_argument("--json", action="store_true", help="print the largest differences as JSON")
    p.set_defaults(handler=cmd_export)
