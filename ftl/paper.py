"""``ftl paper``: the paper's tables and figures, rebuilt (``paper_figs``; its options are its own)."""

from __future__ import annotations

import argparse

from ftl.render import Output


def delegate(argv: list[str]) -> int:
    """Build the paper's items with ``paper_figs``' own arguments ``argv``; its exit status is ours."""
    from paper_figs.build import main

    return main(argv)


def cmd_paper(args: argparse.Namespace, out: Output) -> int:
    """``ftl paper`` with no options (``ftl.main`` hands any options straight to :func:`delegate`)."""
    return delegate(list(args.rest))


def add_parsers(sub: argparse._SubParsersAction) -> None:
    """Add ``paper``."""
    p = sub.add_parser("paper", help="rebuild the paper's tables and figures (python -m paper_figs; --help there)",
                       add_help=False)
    p.add_argument("rest", nargs=argparse.REMAINDER, help="arguments of python -m paper_figs")
    p.set_defaults(handler=cmd_paper)
