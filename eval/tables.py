"""Tables as lists of string rows (header first), written as Markdown.

The report writes them into ``report.md`` and the CLI prints them the same
way whenever its output is not a terminal, so a pipe or a file gets every
cell whole.
"""

from __future__ import annotations

from typing import Sequence


def markdown_table(table: Sequence[Sequence[str]]) -> str:
    """A GitHub-flavoured Markdown table of string rows, the first row the header (``|`` escaped)."""
    lines = ["| " + " | ".join(table[0]) + " |", "|" + "---|" * len(table[0])]
    lines += ["| " + " | ".join(cell.replace("|", "\\|") for cell in row) + " |" for row in table[1:]]
    return "\n".join(lines)
