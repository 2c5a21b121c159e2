"""Matplotlib through its object API only: figures that never touch pyplot's global state.

Nothing here selects a backend, so importing the project in a notebook
leaves the user's backend alone; figures are drawn on their own canvas and
written as PNG.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure


def subplots(nrows: int = 1, ncols: int = 1, **kwargs: Any) -> tuple[Figure, Any]:
    """A new figure and its axes, like ``pyplot.subplots`` but outside pyplot.

    Parameters
    ----------
    nrows, ncols
        Grid of axes.
    **kwargs
        ``figsize`` and ``dpi`` go to :class:`~matplotlib.figure.Figure`; the rest
        (``squeeze``, ``sharex``, ``gridspec_kw``, ...) to ``Figure.subplots``.
    """
    figure_keys = {k: kwargs.pop(k) for k in ("figsize", "dpi") if k in kwargs}
    fig = Figure(**figure_keys)
    return fig, fig.subplots(nrows, ncols, **kwargs)


def save_figure(fig: Figure, path: str | Path, dpi: int = 110) -> Path:
    """Write a figure as PNG, creating the folder; returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    return path


def shade(ax: Axes, t: np.ndarray, mask: np.ndarray, colour: str, label: str) -> None:
    """Shade the time spans where ``mask`` holds, labelling the first span only.

    Parameters
    ----------
    ax
        Axes with time on x.
    t
        Times, s, shape (n,).
    mask
        Boolean, shape (n,).
    colour, label
        Of the shaded spans.
    """
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(np.int8), [0]])))
    for i, (a, b) in enumerate(zip(edges[::2], edges[1::2])):
        ax.axvspan(t[a], t[min(b, len(t) - 1)], color=colour, alpha=0.2, lw=0,
                   label=label if i == 0 else None)


#: Line styles cycled once the ten default colours are used up.
LINE_STYLES = ("-", "--", "-.", ":")


def line_style(index: int) -> dict[str, str]:
    """Colour and line style of the ``index``-th curve: distinct for the first 40 (10 colours x 4 styles)."""
    return {"color": f"C{index % 10}", "linestyle": LINE_STYLES[(index // 10) % len(LINE_STYLES)]}
