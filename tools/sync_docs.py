"""Copy measured figures into the hand-written pages from where they are measured (``python -m tools.sync_docs``).

A page marks a generated block with two comments::

    <!-- generated from docs/demo/report.md: Ranking -->
    ...
    <!-- end generated -->

and the block becomes the first table or paragraph under the source's heading
that starts with that title.  ``--check`` writes nothing and exits 1 if a block
is out of date (the test suite runs the same comparison).
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
#: The pages whose generated blocks are kept in step: those whose figures are checked (docs/figures.yaml).
PAGES = tuple(yaml.safe_load((ROOT / "docs" / "figures.yaml").read_text())["pages"])
BLOCK = re.compile(r"(<!-- generated from (?P<source>[^:]+): (?P<heading>[^>]+?) -->\n)(?P<body>.*?)"
                   r"(<!-- end generated -->)", re.S)


def section_block(source: Path, heading: str) -> str:
    """The first block under the heading of ``source`` that starts with ``heading``: a table or a paragraph.

    A block is the run of non-blank lines after the heading (and any blank
    lines after it); a Markdown table is one block.
    """
    if not source.is_file():
        raise SystemExit(f"{source}: no such file (a generated block copies from it)")
    lines = source.read_text().splitlines()
    starts = [i for i, line in enumerate(lines)
              if line.startswith("#") and line.lstrip("#").strip().startswith(heading)]
    if not starts:
        raise SystemExit(f"{source}: no heading starting with {heading!r}")
    block, i = [], starts[0] + 1
    while i < len(lines) and not lines[i].strip():
        i += 1
    while i < len(lines) and lines[i].strip() and not lines[i].startswith("#"):
        block.append(lines[i])
        i += 1
    if not block:
        raise SystemExit(f"{source}: nothing under {heading!r}")
    return "\n".join(block) + "\n"


def synced(text: str) -> str:
    """``text`` with every generated block rebuilt from its source."""
    return BLOCK.sub(lambda m: m.group(1) + section_block(ROOT / m.group("source"), m.group("heading"))
                     + m.group(5), text)


def main(argv: list[str] | None = None) -> int:
    """Rebuild (or with ``--check``, compare) every page's generated blocks."""
    parser = argparse.ArgumentParser(prog="python -m tools.sync_docs", description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="compare only; exit 1 when a page is out of date")
    args = parser.parse_args(argv)
    stale = []
    for page in PAGES:
        path = ROOT / page
        text = path.read_text()
        new = synced(text)
        if new != text:
            stale.append(page)
            if not args.check:
                path.write_text(new)
    if stale:
        print(("out of date: " if args.check else "updated: ") + ", ".join(stale))
    return 1 if stale and args.check else 0


if __name__ == "__main__":
    sys.exit(main())
