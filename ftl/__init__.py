"""The ``ftl`` command line: it parses and renders; the work is the library's.

One module per command group (``episode``: list, run; ``data``: record,
show; ``nets``: nets summary, train, evaluate, export; ``dagger``; ``sweep``: sweep,
report, demo; ``suite``: suite list, show, export; ``tune``; ``benchmark``;
``onboard``; ``teleop``; ``calibrate``; ``paper``) and one renderer (:mod:`ftl.render`); it sits above
every package it drives (``python -m ftl`` runs it).  User mistakes
(unknown ids, bad files, bad values) print one line to stderr and exit with
status 2; nothing already written is touched.  A reader that closes the pipe
early (``ftl run ... --json | head -c 100``) ends the command quietly.
"""

from __future__ import annotations

import argparse
import os
import sys
from importlib import metadata
from typing import Sequence

from ftl import benchmark, calibrate, dagger, data, episode, nets, onboard, paper, suite, sweep, teleop, tune
from ftl.render import Output
from vehicle_model.errors import FtlError


def version() -> str:
    """The installed distribution's version (``unknown`` when run from a checkout that is not installed)."""
    try:
        return metadata.version("follow-the-leader")
    except metadata.PackageNotFoundError:
        return "unknown (not installed)"


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``ftl``."""
    parser = argparse.ArgumentParser(prog="ftl", description="follow-the-leader: compare follower strategies")
    parser.add_argument("--version", action="version", version=f"%(prog)s {version()}")
    sub = parser.add_subparsers(dest="command", required=True)
    for group in (episode, data, nets, dagger, sweep, suite, tune, benchmark, onboard, teleop, calibrate, paper):
        group.add_parsers(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``ftl`` console script."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["paper"]:  # its options are paper_figs' own
        return paper.delegate(argv[1:])
    args = build_parser().parse_args(argv)
    try:
        return args.handler(args, Output())
    except FtlError as err:
        print(f"ftl: error: {err}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        # the reader left (e.g. `| head`): send what is still buffered nowhere, and end quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
