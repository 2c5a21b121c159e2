"""Output helpers: tables as lists of string rows (header first) written as Markdown, and JSON-ready values.

The report writes tables into ``report.md`` and the CLI prints them the same
way whenever its output is not a terminal, so a pipe or a file gets every
cell whole.  :func:`jsonable` is the one NaN -> null conversion of every JSON
the project writes or prints.
"""

from __future__ import annotations

import math
from typing import Any, Sequence


def jsonable(value: Any) -> Any:
    """``value`` with non-finite floats as None and tuples as lists, recursively (JSON has no NaN)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    return value


def markdown_table(table: Sequence[Sequence[str]]) -> str:
    """A GitHub-flavoured Markdown table of string rows, the first row the header (``|`` escaped)."""
    lines = ["| " + " | ".join(table[0]) + " |", "|" + "---|" * len(table[0])]
    lines += ["| " + " | ".join(cell.replace("|", "\\|") for cell in row) + " |" for row in table[1:]]
    return "\n".join(lines)
