"""``ftl calibrate``: find a car's servo and ESC pulses with its wheels up and write its calibration file."""

from __future__ import annotations

import argparse
from pathlib import Path

from ftl.render import Output
from vehicle_model.errors import ConfigError


def cmd_calibrate(args: argparse.Namespace, out: Output) -> int:
    """Step the board's pulses interactively in its calibration mode; save the calibration when every step is done."""
    from onboard.calibration import Calibration, load_calibration, save_calibration
    from onboard.calibration_bench import CalibrationBench
    from onboard.calibration_wizard import run_wizard
    from onboard.link import SerialLink

    target = Path(args.out or args.calibration or "")
    if not (args.out or args.calibration):
        raise ConfigError("ftl calibrate: give --out FILE (or --calibration FILE to update it in place)")
    if target.exists() and target.is_dir():
        raise ConfigError(f"{target}: is a folder, not a calibration file")
    old = load_calibration(args.calibration) if args.calibration else Calibration()
    # the board's own safe pulses are what they are: take its neutrals and brake, not the old file's
    link = SerialLink(args.port, old, check_board=False)
    try:
        bench = CalibrationBench(link)
        try:
            new = run_wizard(bench, old, input, out.line)
        finally:
            bench.close()
    finally:
        link.close()
    save_calibration(target, new, header=f"Calibration of one car, written by ftl calibrate on {args.port}.\n"
                                         "Every key is a field of onboard.calibration.Calibration.")
    out.line(f"calibration written: {target}")
    return 0


def add_parsers(sub: argparse._SubParsersAction) -> None:
    """Add ``ftl calibrate``."""
    p = sub.add_parser("calibrate", help="find the car's servo and ESC pulses with its wheels up (interactive)")
    p.add_argument("--port", required=True, help="the board's serial port, e.g. /dev/ttyACM0")
    p.add_argument("--calibration", help="the car's current calibration YAML (start values; updated in place "
                   "without --out)")
    p.add_argument("--out", help="the calibration YAML to write (atomically, once every step is done)")
    p.set_defaults(handler=cmd_calibrate)
