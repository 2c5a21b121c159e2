"""How ``ftl`` prints: rich tables on a terminal, whole Markdown tables anywhere else, JSON on request.

On a terminal a table is a rich table (its cells escaped, so ``[m]`` in a
header stays a unit instead of vanishing as markup).  When stdout is a pipe
or a file, the same rows print as a Markdown table, every cell whole,
whatever the width.  Progress bars and notes go to stderr, so stdout carries
only the result (a table, or the JSON of ``--json``).
"""

from __future__ import annotations

import json
import sys
from typing import Any, Iterable, Sequence, TextIO

from rich.console import Console
from rich.markup import escape
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn
from rich.table import Table

from eval.tables import jsonable, markdown_table


class Output:
    """The CLI's one way to print.

    Parameters
    ----------
    stdout
        Where results go (default ``sys.stdout``); a terminal gets rich tables.
    stderr
        Where progress and notes go (default ``sys.stderr``).
    """

    def __init__(self, stdout: TextIO | None = None, stderr: TextIO | None = None) -> None:
        self.stdout = stdout or sys.stdout
        self.interactive = self.stdout.isatty()
        self.console = Console(file=self.stdout, highlight=False)
        self.notes = Console(file=stderr or sys.stderr, highlight=False)

    def table(self, title: str, rows: Sequence[Sequence[str]], right_from: int = 1) -> None:
        """Print string rows (header first) under a title; columns from ``right_from`` on align right."""
        if self.interactive:
            table = Table(title=escape(title))
            for i, column in enumerate(rows[0]):
                table.add_column(escape(column), justify="right" if i >= right_from else "left",
                                 overflow="fold")
            for row in rows[1:]:
                table.add_row(*(escape(cell) for cell in row))
            self.console.print(table)
        else:
            print(f"{title}\n\n{markdown_table(rows)}\n", file=self.stdout)

    def json(self, value: Any) -> None:
        """Print ``value`` as indented JSON (NaN as null)."""
        print(json.dumps(jsonable(value), indent=2), file=self.stdout)

    def line(self, text: str) -> None:
        """Print one line of the result (paths written, a summary)."""
        print(text, file=self.stdout)

    def note(self, text: str) -> None:
        """Print a note for the person at the terminal (stderr)."""
        self.notes.print(escape(text))

    def progress(self, *fields: str) -> Progress:
        """A progress bar on stderr (drawn on a terminal only): done/total, time left, then ``fields``."""
        columns: Iterable[Any] = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                                  TimeRemainingColumn(), *(TextColumn(f"{{task.fields[{f}]}}") for f in fields))
        return Progress(*columns, console=self.notes, disable=not self.notes.is_terminal)
