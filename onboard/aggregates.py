"""Statistics of a run that may last a day, in memory that does not grow with it.

The runtime measures every tick (stage times, loop jitter, the command's
step); keeping every value grew the process by about 3 MB a minute.  Each
series here is a DDSketch (Masson et al., VLDB 2019; Datadog's ``ddsketch``):
quantiles within 1% of the true value, in a few kB whatever the count, plus
the count, the largest value and the last one.
"""

from __future__ import annotations

import math

from vehicle_model.extras import optional_imports

with optional_imports(__name__):
    from ddsketch import DDSketch

#: Relative accuracy of every quantile.
RELATIVE_ACCURACY = 0.01


class Series:
    """Streaming quantiles, count, maximum and last value of one measured series (any unit, >= 0)."""

    def __init__(self) -> None:
        self._sketch = DDSketch(relative_accuracy=RELATIVE_ACCURACY)
        self.count = 0
        self.max = math.nan
        self.last = math.nan

    def add(self, value: float) -> None:
        """Record one value."""
        self._sketch.add(value)
        self.count += 1
        self.max = value if self.count == 1 else max(self.max, value)
        self.last = value

    def quantile(self, q: float) -> float:
        """The ``q``-quantile (``q`` in [0, 1]) within 1%; NaN before the first value."""
        if self.count == 0:
            return math.nan
        value = self._sketch.get_quantile_value(q)
        return math.nan if value is None else float(value)

    def percentile_ms(self, q: float) -> float:
        """The ``q``-th percentile of a series of durations in s, as ms (NaN before the first value)."""
        return self.quantile(q / 100.0) * 1e3
