"""Measured figures cannot drift: the pages' generated blocks match their sources, and every other figure
with a unit or % is checked against the file it is measured in or is a listed design constant."""

from __future__ import annotations

import csv
import json
import math
import re
from pathlib import Path

import yaml

from tools.sync_docs import BLOCK, synced

ROOT = Path(__file__).resolve().parents[1]
LIST = yaml.safe_load((ROOT / "docs" / "figures.yaml").read_text())
UNIT = (r"(?:%|ms|µs|us|ns|s|min|h|Hz|kHz|m/s|m|mm|cm|rad|deg|MB|GB|GiB|MiB|kB|px|frames/s|images/s|fps|"
        r"frames|episodes|logs|x)")
FIGURE = re.compile(r"(?<![\w.\-/])[~≈]?\d[\d,]*(?:\.\d+)?(?:\s?(?:±|-|–|to)\s?\d[\d,]*(?:\.\d+)?)?\s?"
                    + UNIT + r"(?![\w/])")


def figures(text: str) -> list[str]:
    """Every figure with a unit or % in ``text`` outside generated blocks."""
    return FIGURE.findall(BLOCK.sub("", text))


def test_the_scanner_finds_figures_and_skips_generated_blocks():
    text = ("about 4 minutes, 0.38 ms a solve, 67% of episodes, 15 Hz, 1.2 m/s, 3x faster\n"
            "<!-- generated from docs/demo/report.md: Ranking -->\n| 1 | 100 ± 0% |\n<!-- end generated -->\n"
            "mpc-v2 and version 1 and 2026-12-16 are not figures")
    assert figures(text) == ["0.38 ms", "67%", "15 Hz", "1.2 m/s", "3x"]


def test_generated_blocks_match_their_sources():
    for page in LIST["pages"]:
        text = (ROOT / page).read_text()
        assert BLOCK.search(text) is None or synced(text) == text, f"{page}: run python -m tools.sync_docs"


def numbers_in(figure: str) -> list[str]:
    return re.findall(r"\d[\d,]*(?:\.\d+)?", figure)


def holds(text: str, figure: str) -> bool:
    """Whether ``text`` has every number of ``figure`` as a whole number (``0.648`` of ``0.648 m``)."""
    return all(re.search(r"(?<![\d.,])" + re.escape(n) + r"(?![\d])", text) for n in numbers_in(figure))


def test_every_figure_is_generated_checked_or_a_design_constant():
    unknown = []
    for page in LIST["pages"]:
        checked = LIST["checked"].get(page, {})
        for figure in figures((ROOT / page).read_text()):
            figure = " ".join(figure.split())
            if figure not in LIST["constants"] and figure not in checked:
                unknown.append(f"{page}: {figure}")
    assert unknown == [], "generate these, check them against their source or list them in docs/figures.yaml"


def values_of(source: str) -> list[float]:
    """Every number a data file holds: a JSON file's, a CSV file's cells, a network file's ``meta``."""
    path = ROOT / source
    if path.suffix == ".pt":
        import torch

        data = torch.load(path, weights_only=True)["meta"]
    elif path.suffix == ".json":
        data = json.loads(path.read_text())
    else:
        data = list(csv.reader(path.read_text().splitlines()))

    def walk(value) -> list[float]:
        if isinstance(value, dict):
            return [x for v in value.values() for x in walk(v)]
        if isinstance(value, list):
            return [x for v in value for x in walk(v)]
        if isinstance(value, bool) or value is None:
            return []
        try:
            return [float(value)]
        except ValueError:
            return []
    return [x for x in walk(data) if math.isfinite(x)]


def holds_value(values: list[float], figure: str) -> bool:
    """Whether every number of ``figure`` is one of ``values`` (or a fraction of them, in %) rounded as written."""
    def close(written: str) -> bool:
        number, digits = float(written.replace(",", "")), len(written.partition(".")[2])
        scales = (1.0, 100.0) if figure.endswith("%") else (1.0,)
        return any(abs(s * v - number) <= 0.5 * 10 ** -digits + 1e-9 for v in values for s in scales)
    return all(close(n) for n in numbers_in(figure))


DATA_FILES = (".json", ".csv", ".pt")


def test_every_checked_figure_is_still_in_its_source_and_its_page():
    stale = []
    for page, listed in LIST["checked"].items():
        text = " ".join((ROOT / page).read_text().split())
        for figure, source in listed.items():
            if figure not in text:
                stale.append(f"{page} no longer quotes {figure} (drop it from docs/figures.yaml)")
            elif source.endswith(DATA_FILES):
                if not holds_value(values_of(source), figure):
                    stale.append(f"{page}: {figure} is not a value of {source} any more")
            elif not holds((ROOT / source).read_text(), figure):
                stale.append(f"{page}: {figure} is not in {source} any more")
    assert stale == []


def test_a_figure_that_changed_in_its_source_is_caught():
    assert holds("| mpc-v1 | 120 | 81.7% | 0.648 |", "0.648 m")
    assert not holds("| mpc-v1 | 120 | 81.7% | 0.651 |", "0.648 m")
    assert not holds("10.648", "0.648 m") and holds("0.555 to 0.587", "0.555-0.587 m")


def test_a_figure_is_checked_against_a_data_file_as_rounded():
    assert holds_value([0.9997065], "99.97%") and holds_value([13632.0], "13,632 frames")
    assert holds_value([0.375, 0.875], "38-88%")
    assert not holds_value([0.9996], "99.97%") and not holds_value([13631.0], "13,632 frames")
    assert not holds_value([0.0997], "9.97 m")  # a fraction is a percentage only where the page says %
