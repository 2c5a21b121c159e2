"""The stereo pedestrian detector's sizes (no torch here).

A small fully convolutional trunk of four stride-2 convolutions over the
6-channel frame (left and right eye stacked, so the first layer can match
the two views and see disparity), a flatten that keeps *where* in the image
the pedestrian is (bearing), one dense layer and five outputs: the in-view
logit, log range and bearing, and the log standard deviation of each
(heteroscedastic heads trained with a Gaussian negative log-likelihood).
Range is regressed in log space, so its error and its predicted spread are
relative (the stereo range error grows with range).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from vehicle_model.errors import ConfigError

#: Output columns of the network.
OUTPUTS = ("in_view_logit", "log_range", "bearing", "log_sigma_log_range", "log_sigma_bearing")


@dataclass(frozen=True)
class DetectorConfig:
    """Layer sizes of the detector.

    Attributes
    ----------
    input_hw
        Frame height and width, px (the renderer's and the shipped DNN's 64 x 128 by default).
    channels
        Output channels of the four stride-2 convolutions (the first 5x5, the others 3x3).
    dense_units
        Width of the dense layer.
    min_log_sigma, max_log_sigma
        Clamp of the predicted log standard deviations (keeps the likelihood finite).
    """

    input_hw: tuple[int, int] = (64, 128)
    channels: tuple[int, int, int, int] = (16, 32, 48, 64)
    dense_units: int = 96
    min_log_sigma: float = -6.0
    max_log_sigma: float = 1.0

    def __post_init__(self) -> None:
        h, w = self.input_hw
        if h % 16 or w % 16 or h < 16 or w < 16:
            raise ConfigError(f"detector input {h}x{w}: height and width must be multiples of 16")
        if len(self.channels) != 4 or min(self.channels) < 1 or self.dense_units < 1:
            raise ConfigError(f"detector channels must be four positive counts, got {self.channels}")

    @property
    def feature_hw(self) -> tuple[int, int]:
        """Size of the last feature map (four halvings), px."""
        return self.input_hw[0] // 16, self.input_hw[1] // 16

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, fields: dict[str, Any]) -> "DetectorConfig":
        """The inverse of :meth:`to_dict`."""
        converted: dict[str, Any] = {k: tuple(v) if isinstance(v, list) else v for k, v in fields.items()}
        return cls(**converted)
