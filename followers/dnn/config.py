"""Layer sizes of the two networks, in two sizes of one architecture (no torch here).

The paper fixes the structure (DESIGN.md): the MCN has two conv/max-pool
blocks taking 6 -> 64 channels, a grouped convolution of cardinality 4 with
kernel 3 and no channel expansion, a pooling layer and two dense layers; the
RN has three conv blocks, a grouped convolution, an LSTM of 60 hidden units
over 5 frames and a dense layer with two outputs.  Neither uses batch norm.
It does not give filter counts, strides, dense widths or the input
resolution; these are the choices, each a field below:

``paper``
    Sizes chosen so that the parameter and FLOP counts of the standard (groups
    1) and grouped (groups 4) variants land close to the paper's table
    (``ftl nets summary`` prints both side by side).  The parameter savings
    pin the grouped layers' width exactly: 0.75 x 9 x C^2 parameters saved is
    27,648 for C = 64 (MCN; -5.31% of 520K, so the paper's "5.20K" is 520K) and
    442,368 for C = 256 (RN; the paper's 2.23M -> 1.79M).  The FLOP savings then
    fix how many positions the grouped layer sees, hence the input size and
    strides.  Meant for GPUs.
``compact`` (the default)
    The same layers with fewer channels and strided first convolutions at the
    recorder's default 64 x 128 frames, so a CPU trains it and a vehicle
    computer runs the whole hierarchy well inside the 15 Hz budget.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from vehicle_model.errors import ConfigError
from vehicle_model.validation import require_positive

SIZES = ("compact", "paper")
SEQUENCE_FRAMES = 5
LSTM_HIDDEN = 60


def _check_groups(obj: Any) -> None:
    if obj.groups < 1 or obj.grouped_channels % obj.groups:
        raise ConfigError(f"groups must be >= 1 and divide {obj.grouped_channels} channels, got {obj.groups}")


@dataclass(frozen=True)
class McnConfig:
    """The moving-pedestrian classifier network (MCN).

    Attributes
    ----------
    input_hw
        Input frame height and width, px (6 channels: left RGB, right RGB).
    conv1_channels
        Output channels of the first conv/max-pool block (the second ends at 64).
    conv1_stride
        Stride of the first convolution.
    kernel
        Kernel size of the two block convolutions.
    grouped_channels
        Channels in and out of the grouped convolution (64: the paper's).
    groups
        Cardinality of the grouped convolution: 4 (the paper) or 1 (standard).
    pool_after_grouped
        Max-pool window after the grouped convolution.
    dense_units
        Width of the first dense layer.
    classes
        Output classes (softmax; 2: pedestrian in view or not).
    """

    input_hw: tuple[int, int] = (64, 128)
    conv1_channels: int = 16
    conv1_stride: int = 2
    kernel: int = 3
    grouped_channels: int = 64
    groups: int = 4
    pool_after_grouped: int = 2
    dense_units: int = 32
    classes: int = 2

    def __post_init__(self) -> None:
        require_positive(self, "conv1_channels", "conv1_stride", "kernel", "grouped_channels",
                         "pool_after_grouped", "dense_units")
        if self.classes < 2:
            raise ConfigError(f"classes must be >= 2, got {self.classes}")
        _check_groups(self)

    @property
    def feature_hw(self) -> tuple[int, int]:
        """Size of the grouped convolution's input and output, px."""
        h, w = self.input_hw
        h, w = -(-h // self.conv1_stride), -(-w // self.conv1_stride)
        return h // 4, w // 4

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class RnConfig:
    """The regression network (RN): per-frame CNN features into an LSTM.

    Attributes
    ----------
    input_hw
        Input frame height and width, px.
    block_channels
        Output channels of the three conv/max-pool blocks; the last is the
        grouped convolution's width.
    conv1_stride, conv1_kernel
        Stride and kernel of the first convolution (the others: kernel 3, stride 1).
    groups
        Cardinality of the grouped convolution: 4 (the paper) or 1 (standard).
    pooled_hw
        Adaptive average pooling of the grouped convolution's output before
        it is flattened into the LSTM, px.
    sequence_frames
        Frames per sequence (5: the paper's).
    lstm_hidden
        LSTM hidden units (60: the paper's).
    """

    input_hw: tuple[int, int] = (64, 128)
    block_channels: tuple[int, int, int] = (16, 32, 64)
    conv1_stride: int = 2
    conv1_kernel: int = 3
    groups: int = 4
    pooled_hw: tuple[int, int] = (2, 4)
    sequence_frames: int = SEQUENCE_FRAMES
    lstm_hidden: int = LSTM_HIDDEN

    def __post_init__(self) -> None:
        require_positive(self, "conv1_stride", "conv1_kernel", "sequence_frames", "lstm_hidden")
        if len(self.block_channels) != 3 or min(self.block_channels) < 1:
            raise ConfigError(f"block_channels must be three positive widths, got {self.block_channels}")
        _check_groups(self)

    @property
    def grouped_channels(self) -> int:
        """Width of the grouped convolution."""
        return self.block_channels[-1]

    @property
    def feature_hw(self) -> tuple[int, int]:
        """Size of the grouped convolution's input and output, px."""
        h, w = self.input_hw
        h, w = -(-h // self.conv1_stride), -(-w // self.conv1_stride)
        return h // 8, w // 8

    @property
    def feature_size(self) -> int:
        """Length of one frame's feature vector (the LSTM's input)."""
        return self.grouped_channels * self.pooled_hw[0] * self.pooled_hw[1]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        return dataclasses.asdict(self)


PRESETS: dict[str, tuple[McnConfig, RnConfig]] = {
    "compact": (McnConfig(), RnConfig()),
    "paper": (McnConfig(input_hw=(96, 160), conv1_channels=112, conv1_stride=2, dense_units=107),
              RnConfig(input_hw=(96, 160), block_channels=(80, 224, 256), conv1_stride=2, conv1_kernel=5,
                       pooled_hw=(3, 5))),
}


def preset(size: str, *, groups: int = 4, input_hw: tuple[int, int] | None = None) -> tuple[McnConfig, RnConfig]:
    """The MCN and RN configurations of ``size`` (``compact`` or ``paper``).

    Parameters
    ----------
    size
        ``"compact"`` or ``"paper"``.
    groups
        Cardinality of both grouped convolutions (4: the paper's; 1: standard).
    input_hw
        Replaces both networks' input resolution, px.
    """
    if size not in PRESETS:
        raise ConfigError(f"unknown network size {size!r} (known: {', '.join(SIZES)})")
    mcn, rn = PRESETS[size]
    changes: dict[str, Any] = {"groups": groups}
    if input_hw is not None:
        changes["input_hw"] = tuple(int(v) for v in input_hw)
    return dataclasses.replace(mcn, **changes), dataclasses.replace(rn, **changes)
