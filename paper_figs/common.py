"""What every item gets (the build's context) and gives back (its result)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from vehicle_model.errors import FtlError


class MissingInput(FtlError):
    """An item lacks its drive logs or networks; the message says which command makes them."""


@dataclass(frozen=True)
class Context:
    """The build's settings.

    Attributes
    ----------
    out
        Output folder (``docs/paper`` by default).
    quick
        Small data and short episodes: every item in a few minutes.
    data
        A folder of the paper's recording protocol (``ftl record --protocol paper``), for the
        offline evaluations; ``--quick`` records a tiny one into ``out/_quick-data``.
    device
        torch device of the throughput table (``cpu``; ``cuda`` when a GPU is present).
    seeds
        Seeds of the closed-loop items.
    """

    out: Path
    quick: bool = False
    data: Path | None = None
    device: str = "cpu"
    seeds: tuple[int, ...] = (0, 1, 2)

    def require_data(self) -> Path:
        """The protocol folder, or a :class:`MissingInput` naming the command that records it."""
        if self.data is None or not (self.data / "manifest.json").is_file():
            raise MissingInput(f"no drive logs at {self.data}: record them with `ftl record --protocol paper "
                               f"--scale 1 --workers 2 --out {self.data or 'data/paper-1'}` (or run with --quick)")
        return self.data


@dataclass
class Result:
    """One built item.

    Attributes
    ----------
    files
        What it wrote (figures, tables).
    ours
        Our figure or table, Markdown.
    paper
        The paper's values, Markdown.
    difference
        One sentence: where and why ours differ.
    numbers
        The figures it printed, for the tests and ``--json``.
    """

    files: list[Path] = field(default_factory=list)
    ours: str = ""
    paper: str = ""
    difference: str = ""
    numbers: dict = field(default_factory=dict)


def md_table(rows: list[list[str]]) -> str:
    """A Markdown table, the first row as header."""
    from eval.tables import markdown_table

    return markdown_table(rows)
