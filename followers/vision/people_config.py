"""Detector v2's sizes and output layout (no torch here): one output per image column strip.

Detector v2 (``detector-v2``) sees several people.  Its trunk is v1's four
convolutions, the last one strided only in height, so the frame becomes a
``(C, 4, K)`` map of :attr:`PeopleDetectorConfig.columns` strips across the
image; a height flatten, a coordinate channel (where the strip lies across
the image: convolutions are blind to it and the bearing is absolute) and
three 1-D convolutions across the strips (context from neighbours) give
each strip :data:`PEOPLE_OUTPUTS`: the logit
that a person's detection point projects into the strip, their log range
and bearing, the log standard deviation of each, and their appearance
descriptor (shirt and trousers RGB in 0-1 and half the height in m, the
simulated detector's :attr:`~vehicle_model.pedestrian.Appearance.descriptor`),
regressed from the pixels.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from vehicle_model.errors import ConfigError

#: Length of the appearance descriptor.
DESCRIPTOR_SIZE = 7
#: Output columns per strip.
PEOPLE_OUTPUTS = ("person_logit", "log_range", "bearing", "log_sigma_log_range", "log_sigma_bearing",
                  *(f"descriptor_{i}" for i in range(DESCRIPTOR_SIZE)))


@dataclass(frozen=True)
class PeopleDetectorConfig:
    """Layer sizes of detector v2.

    Attributes
    ----------
    input_hw
        Frame height and width, px (multiples of 16 in height, of ``columns`` in width).
    channels
        Output channels of the four convolutions (5x5 then 3x3; strides 2, 2, 2 and 2-in-height).
    columns
        Image strips, each ``width / columns`` px wide: the most people told apart side by side.
    hidden
        Channels of the 1-D convolutions across the strips.
    min_log_sigma, max_log_sigma
        Clamp of the predicted log standard deviations.
    """

    input_hw: tuple[int, int] = (64, 128)
    channels: tuple[int, int, int, int] = (16, 32, 48, 64)
    columns: int = 16
    hidden: int = 96
    min_log_sigma: float = -6.0
    max_log_sigma: float = 1.0

    def __post_init__(self) -> None:
        h, w = self.input_hw
        if h % 16 or h < 16 or w < 8 or w % 8 or (w // 8) != self.columns:
            raise ConfigError(f"detector-v2 input {h}x{w} with {self.columns} columns: the height must be a "
                              "multiple of 16 and the width 8 px per column")
        if len(self.channels) != 4 or min(self.channels) < 1 or self.hidden < 1:
            raise ConfigError(f"detector-v2 channels must be four positive counts, got {self.channels}")

    @property
    def strip_px(self) -> int:
        """Width of one strip, px."""
        return self.input_hw[1] // self.columns

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, fields: dict[str, Any]) -> "PeopleDetectorConfig":
        """The inverse of :meth:`to_dict`."""
        converted: dict[str, Any] = {k: tuple(v) if isinstance(v, list) else v for k, v in fields.items()}
        return cls(**converted)
