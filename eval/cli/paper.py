"""``ftl paper``: the paper's tables and figures, rebuilt (runs ``python -m paper_figs``).

``paper_figs`` sits above ``eval`` in the import graph, so the command runs
it as its own process instead of importing it.
"""

from __future__ import annotations

import argparse
import subprocess
import sys

from eval.cli.render import Output


def delegate(argv: list[str]) -> int:
    """Run ``python -m paper_figs ARGV``; its exit status is ours."""
    return subprocess.call([sys.executable, "-m", "paper_figs", *argv])


def cmd_paper(args: argparse.Namespace, out: Output) -> int:
    """``ftl paper`` with no options (``eval.cli.main`` hands any options straight to :func:`delegate`)."""
    return delegate(list(args.rest))


def add_parsers(sub: argparse._SubParsersAction) -> None:
    """Add ``paper``."""
    p = sub.add_parser("paper", help="rebuild the paper's tables and figures (python -m paper_figs; --help there)",
                       add_help=False)
    p.add_argument("rest", nargs=argparse.REMAINDER, help="arguments of python -m paper_figs")
    p.set_defaults(handler=cmd_paper)
