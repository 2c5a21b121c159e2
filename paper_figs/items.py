"""The items in the paper's order (each has ``NAME``, ``TITLE`` and ``build(ctx) -> Result``)."""

from __future__ import annotations

from typing import Protocol

from paper_figs import architecture, closed_loop, grouped, hierarchy, offline, schedule, throughput
from paper_figs.common import Context, Result


class Item(Protocol):
    """What every item is: a name (``--only``), a title (the README's heading) and its build."""

    NAME: str
    TITLE: str

    def build(self, ctx: Context) -> Result:
        """Make the item's files and texts."""


ITEMS: list[Item] = [hierarchy, architecture.MCN_ITEM, architecture.RN_ITEM, grouped.FIGURE, grouped.TABLE, throughput,
         schedule, offline.CONFUSION, offline.RN_INFERENCE, closed_loop.RANDOM_WALK, closed_loop.COMPARISON]
NAMES = [item.NAME for item in ITEMS]
