"""The detector evaluation's Markdown page, from outputs whose errors are known by construction."""

from __future__ import annotations

import math

import numpy as np

from eval.learning.detector_eval import markdown, score


def test_the_page_states_the_rates_and_errors_the_outputs_were_built_with():
    # four frames: three with a pedestrian at 2.5 m, straight ahead; the network sees two of them (10% too far,
    # 0.02 rad off) and calls the empty frame a detection too: accuracy 2/4, precision 2/3, recall 2/3
    targets = np.array([[1, math.log(2.5), 0.0], [1, math.log(2.5), 0.0], [1, math.log(2.5), 0.0], [0, 0, 0]])
    outputs = np.array([[5, math.log(2.75), 0.02, -1, -3], [5, math.log(2.75), 0.02, -1, -3],
                        [-5, 0, 0, 0, 0], [5, 0, 0, 0, 0]])
    page = markdown(score(outputs, targets))
    assert "4 frames (3 in view): in-view accuracy **50.00%**, precision 66.67%, recall 66.67%" in page
    assert "median range error at 1-4 m **10.0%**, median bearing error **0.0200 rad**" in page
    # sigma(log range) = e^-1 > log 1.1 and sigma(bearing) = e^-3 > 0.02: both errors within 1 sigma
    assert "within 1σ: range 100.0%, bearing 100.0%" in page
    rows = [line for line in page.splitlines() if line.startswith("| 2-3 ")]
    assert len(rows) == 1 and rows[0].startswith("| 2-3 | 2 | 10.0% / 10.0% |")
    assert "| 0.0200 / 0.0200 |" in rows[0] and rows[0].endswith("| 100% / 100% |")
