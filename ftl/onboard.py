"""``ftl onboard``, ``ftl swap``, ``ftl estop``, ``ftl status``, ``ftl import-onboard``."""

from __future__ import annotations

import argparse
import json
import signal
from pathlib import Path
from typing import Any, cast

from ftl.render import Output
from vehicle_model.errors import ConfigError, FtlError


def _swap_at(text: str) -> tuple[float, str]:
    time_s, sep, follower = text.partition(":")
    try:
        if not sep or not follower:
            raise ValueError
        return float(time_s), follower
    except ValueError:
        raise argparse.ArgumentTypeError(f"--swap-at wants SECONDS:FOLLOWER (e.g. 10:mpc-v1), got {text!r}") from None


def _frame_size(text: str) -> tuple[int, int]:
    try:
        height, width = (int(v) for v in text.lower().split("x"))
        if height <= 0 or width <= 0:
            raise ValueError
        return height, width
    except ValueError:
        raise argparse.ArgumentTypeError(f"--frame-size wants HxW in px (e.g. 64x128), got {text!r}") from None


def _host_port(text: str) -> tuple[str, int]:
    host, _, port = text.rpartition(":")
    try:
        return host or "127.0.0.1", int(port)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--foxglove wants HOST:PORT, got {text!r}") from None


def _check_followers(args: argparse.Namespace) -> None:
    from followers.registry import spec

    for follower in [args.follower, *(f for _, f in args.swap_at)]:
        spec(follower)


def cmd_onboard(args: argparse.Namespace, out: Output) -> int:
    """Run a follower on a car (the simulated one, or a real one on a serial port) at its control rate."""
    from onboard.calibration import load_calibration
    from onboard.eval_adapter import summary
    from onboard.link import SerialLink
    from onboard.runlog import RunLog
    from onboard.runtime import Onboard, OnboardSettings

    _check_followers(args)
    calibration = load_calibration(args.calibration)
    settings = OnboardSettings(car=args.car, shadow_ticks=args.shadow_ticks, seed=args.seed,
                               log_images=not args.no_images, safety=args.safety)
    if args.safety == "none":
        out.note("--safety none: NO time-to-collision brake under the follower (measuring without it); the log "
                 "says so (/meta safety none, an /events/safety 'off' record)")
    if args.log_min_free_mb < 0:
        raise ConfigError(f"--log-min-free-mb must be >= 0, got {args.log_min_free_mb}")
    if args.duration is not None and args.duration <= 0:
        raise ConfigError(f"--duration must be positive, got {args.duration}")
    log = None
    if args.log is not None and Path(args.log).exists():
        raise ConfigError(f"{args.log}: exists; choose another --log (a run log is never overwritten)")
    if args.auto_arm and args.vehicle != "sim":
        raise ConfigError("--auto-arm is for --vehicle sim only: on a car the operator arms it (ftl estop --release)")
    auto_arm = args.vehicle == "sim" and not args.no_auto_arm
    if args.vehicle == "serial" and args.no_control:
        out.note("--no-control: nobody can arm this car over zenoh, so it will never drive (mode disarmed)")
    stopping = {"now": False}

    def stop(signum: int, frame: Any) -> None:
        stopping["now"] = True

    # SIGTERM and SIGINT end the loop and nothing else: the summary, the log and the car are finished first
    previous = signal.signal(signal.SIGTERM, stop), signal.signal(signal.SIGINT, stop)
    closers: list[Any] = []
    try:
        if args.vehicle == "sim":
            from onboard.simcar import SimCar
            from onboard.sources import SimCameraSource

            car = SimCar(args.scenario, args.seed, frame_size=args.frame_size, calibration=args.calibration)
            closers.append(car)
            link = SerialLink(car.serial_port, calibration, auto_arm=auto_arm)
            closers.append(link)
            source: Any = SimCameraSource(car.socket_path)
            meta = {"scenario": args.scenario}
        else:
            if args.port is None:
                raise ConfigError("--vehicle serial needs --port (e.g. /dev/ttyACM0)")
            from onboard.eval_adapter import ReplaySource
            from onboard.sources import SimCameraSource, ZedSource

            link = SerialLink(args.port, calibration)
            closers.append(link)
            kind, _, where = (args.camera or "").partition(":")
            if kind == "replay":
                source = ReplaySource(where)
                args.frame_size = source.log.frames.shape[2:]
            elif kind == "sim":
                source = SimCameraSource(where)
            elif kind == "zed":
                source = ZedSource(int(where) if where.isdigit() else where, args.frame_size)
            else:
                raise ConfigError(f"--camera wants zed:DEVICE, replay:LOG.h5 or sim:SOCKET, got {args.camera!r}")
            meta = {"scenario": ""}
        closers.append(source)
        if args.log is not None:
            from onboard.log_queue import QueuedLog

            log = QueuedLog(RunLog(args.log), min_free_bytes=int(args.log_min_free_mb * 2**20))
        safe = None
        if args.safe_follower:
            from followers.registry import make

            safe = make(args.safe_follower)
            safe.reset(args.seed)
        onboard = Onboard(source, link, args.follower, calibration=calibration, settings=settings, log=log,
                          safe_follower=safe, meta=meta, frame_size=tuple(args.frame_size),
                          keep_records=args.vehicle == "sim")
        if not args.no_control:
            from onboard.control import CarControl

            closers.append(CarControl(onboard, args.control))
        if args.foxglove is not None:
            from onboard.live_view import FoxgloveView

            view = FoxgloveView(*args.foxglove)
            onboard.add_sink(view)
            closers.append(view)
            out.note(f"foxglove: ws://{args.foxglove[0]}:{view.port}")
        if args.vehicle == "serial":
            out.note("the car starts disarmed: it drives once the operator arms it (ftl estop --release)")
        onboard.run(args.duration, args.swap_at, should_stop=lambda: stopping["now"])
        result = summary(onboard)
    finally:
        if log is not None:
            log.close()
        for item in reversed(closers):
            try:
                item.close()
            except Exception:  # noqa: BLE001 - closing what is left must not hide the run's own error
                pass
        signal.signal(signal.SIGTERM, previous[0])
        signal.signal(signal.SIGINT, previous[1])
    if args.json:
        out.json(result)
    else:
        out.table("onboard run", [["", "value"]] + [[k, json.dumps(v) if isinstance(v, (dict, list)) else str(v)]
                                                    for k, v in result.items()])
    return 0


def _client(args: argparse.Namespace) -> Any:
    from onboard.control import ControlClient

    return ControlClient(args.car, args.connect)


def _answer(reply: dict[str, Any], out: Output) -> int:
    out.json(reply)
    if not reply.get("ok"):
        raise FtlError(reply.get("error", "the car refused"))
    return 0


def cmd_swap(args: argparse.Namespace, out: Output) -> int:
    """Ask a running car to swap followers."""
    client = _client(args)
    try:
        return _answer(client.call("swap", {"to": args.to}), out)
    finally:
        client.close()


def cmd_estop(args: argparse.Namespace, out: Output) -> int:
    """Stop a running car (or release its e-stop)."""
    client = _client(args)
    try:
        return _answer(client.call("estop", {"action": "release" if args.release else "stop",
                                             "cause": "operator (ftl estop)"}), out)
    finally:
        client.close()


def cmd_status(args: argparse.Namespace, out: Output) -> int:
    """Print what a running car is doing."""
    client = _client(args)
    try:
        return _answer(client.call("status"), out)
    finally:
        client.close()


def cmd_import(args: argparse.Namespace, out: Output) -> int:
    """Turn an onboard run's MCAP log into a trajectory and print its metrics (without ground truth: NaN, named)."""
    from eval.episode.metrics import compute_metrics
    from onboard.eval_adapter import metrics_without_truth, trajectory_from_run
    from onboard.records import TruthRecord
    from onboard.runlog import read_run

    topics = read_run(args.run)
    if args.frames:
        from onboard.records import CameraFrameRecord
        from onboard.scene import frame_png
        from vehicle_model.atomic import atomic_write_bytes

        frames = cast(list[CameraFrameRecord], topics.get(CameraFrameRecord.TOPIC, []))
        for frame in frames:
            atomic_write_bytes(Path(args.frames) / f"{frame.tick:06d}.png", frame_png(frame))
        out.note(f"{len(frames)} camera frames written to {args.frames}/TICK.png")
    if not topics.get(TruthRecord.TOPIC):  # a real car's run: what needs the truth is NaN, and said so
        metrics, missing = metrics_without_truth(topics)
        if args.json:
            out.json({"trajectory": None, "no_ground_truth": missing, **metrics})
        else:
            rows = [[k, str(v)] for k, v in metrics.items()]
            out.table(f"{args.run} (no ground truth)", [["metric", "value"], *rows])
            out.line(f"no ground truth in this log (a real car's run): {', '.join(missing)} are NaN; no trajectory "
                     "written")
        return 0
    trajectory = trajectory_from_run(topics)
    target = Path(args.out) if args.out else Path(args.run).with_suffix(".npz")
    trajectory.save(target)
    metrics = compute_metrics(trajectory)
    if args.json:
        out.json({"trajectory": str(target), **metrics})
    else:
        out.table(f"{trajectory.follower_id} on {trajectory.scenario_id}", [["metric", "value"]] +
                  [[k, str(v)] for k, v in metrics.items()])
        out.line(f"trajectory: {target}")
    return 0


def add_parsers(sub: argparse._SubParsersAction) -> None:
    """Add the onboard commands."""
    from onboard.control import DEFAULT_ENDPOINT

    p = sub.add_parser("onboard", help="run a follower on a car at its control rate (live swaps, e-stop, log)")
    p.add_argument("--vehicle", choices=("sim", "serial"), default="sim",
                   help="sim: the simulated car behind a pty; serial: a board on --port")
    p.add_argument("--port", help="the board's serial port (--vehicle serial), e.g. /dev/ttyACM0")
    p.add_argument("--camera", help="--vehicle serial: zed:DEVICE (UVC), replay:LOG.h5, or sim:SOCKET "
                   "(a simulated car's camera)")
    p.add_argument("--scenario", default="random-walk", help="the simulated car's scenario")
    p.add_argument("--frame-size", type=_frame_size, default=(64, 128), metavar="HxW",
                   help="camera frames packed at this size, px (default 64x128, the shipped networks' input)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--follower", required=True, help="the follower to start with")
    p.add_argument("--swap-at", type=_swap_at, action="append", default=[], metavar="SECONDS:FOLLOWER",
                   help="swap followers at this time into the run (repeatable)")
    p.add_argument("--safe-follower", help="what drives after a watchdog trip (default: stop and hold)")
    p.add_argument("--shadow-ticks", type=int, default=15, help="ticks a new follower runs in shadow (default 15)")
    p.add_argument("--duration", type=float, help="seconds to run (default: until SIGINT/SIGTERM)")
    p.add_argument("--log", help="MCAP run log (new file; rotated as RUN.1.mcap, ...)")
    p.add_argument("--no-images", action="store_true", help="log and serve no camera frames")
    p.add_argument("--safety", choices=("ttc", "none"), default="ttc",
                   help="the safety filter under the follower: ttc, the time-to-collision brake on detector v2 "
                   "(default), or none (to measure without it; said loudly)")
    p.add_argument("--log-min-free-mb", type=float, default=512.0,
                   help="below this much free disk, camera frames are not logged (default 512 MB)")
    p.add_argument("--calibration", help="the car's calibration YAML (default: the built-in one)")
    p.add_argument("--car", default="sim", help="the car's name in zenoh key expressions (default sim)")
    p.add_argument("--control", default=DEFAULT_ENDPOINT, help=f"zenoh endpoint to listen on ({DEFAULT_ENDPOINT})")
    p.add_argument("--no-control", action="store_true", help="no zenoh session")
    arm = p.add_mutually_exclusive_group()
    arm.add_argument("--auto-arm", action="store_true",
                     help="--vehicle sim: arm the board at start and after every failsafe (the default there)")
    arm.add_argument("--no-auto-arm", action="store_true",
                     help="--vehicle sim: start disarmed and wait for the operator, as a real car does")
    p.add_argument("--foxglove", type=_host_port, nargs="?", const=("127.0.0.1", 8765), metavar="HOST:PORT",
                   help="serve the run live to Foxglove (default 127.0.0.1:8765)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(handler=cmd_onboard)
    for name, handler, text in (("swap", cmd_swap, "swap the follower of a running car"),
                                ("estop", cmd_estop, "e-stop a running car (--release to re-arm)"),
                                ("status", cmd_status, "what a running car is doing")):
        p = sub.add_parser(name, help=text)
        p.add_argument("--car", default="sim")
        p.add_argument("--connect", default=DEFAULT_ENDPOINT, help=f"the car's zenoh endpoint ({DEFAULT_ENDPOINT})")
        if name == "swap":
            p.add_argument("--to", required=True, help="registered follower id")
        if name == "estop":
            p.add_argument("--release", action="store_true", help="release the e-stop and re-arm the board")
        p.set_defaults(handler=handler)
    p = sub.add_parser("import-onboard", help="an onboard run's MCAP log as a trajectory, with its metrics")
    p.add_argument("run", help="RUN.mcap (its rotated segments are read too)")
    p.add_argument("--out", help="trajectory file (default RUN.npz)")
    p.add_argument("--frames", metavar="DIR", help="also write every logged camera frame as DIR/TICK.png")
    p.add_argument("--json", action="store_true")
    p.set_defaults(handler=cmd_import)
