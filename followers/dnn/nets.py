"""The MCN and RN in PyTorch (sizes in :mod:`followers.dnn.config`).

Frames enter as ``uint8`` ``(..., 6, H, W)`` (left RGB, right RGB) and are
scaled to [0, 1] inside the networks, so callers never normalise.  The RN
has a streaming form: :meth:`RegressionNet.frame_features` once per new
frame, then :meth:`RegressionNet.lstm_step` over the kept window; its
``forward`` over a whole sequence is the same computation.
"""

from __future__ import annotations

from pathlib import Path

from followers.dnn.config import McnConfig, RnConfig
from followers.netfiles import load_typed, scale_frames
from vehicle_model.extras import optional_imports

with optional_imports(__name__):
    import torch
    from torch import nn


class ClassifierNet(nn.Module):
    """MCN: is the pedestrian in view?  Returns logits ``(B, classes)`` (softmax in :meth:`probabilities`)."""

    KIND = "mcn"
    CONFIG = McnConfig

    def __init__(self, config: McnConfig | None = None) -> None:
        super().__init__()
        self.config = c = config or McnConfig()
        pad = c.kernel // 2
        self.features = nn.Sequential(
            nn.Conv2d(6, c.conv1_channels, c.kernel, stride=c.conv1_stride, padding=pad), nn.ReLU(),
            nn.MaxPool2d(2),
            nn.Conv2d(c.conv1_channels, c.grouped_channels, c.kernel, padding=pad), nn.ReLU(),
            nn.MaxPool2d(2),
            nn.Conv2d(c.grouped_channels, c.grouped_channels, 3, padding=1, groups=c.groups), nn.ReLU(),
            nn.MaxPool2d(c.pool_after_grouped),
        )
        h, w = c.feature_hw
        flat = c.grouped_channels * (h // c.pool_after_grouped) * (w // c.pool_after_grouped)
        self.head = nn.Sequential(nn.Flatten(), nn.Linear(flat, c.dense_units), nn.ReLU(),
                                  nn.Linear(c.dense_units, c.classes))

    def forward(self, frames: torch.Tensor) -> torch.Tensor:
        """Logits of ``frames`` ``(B, 6, H, W)`` uint8 (or float in DN)."""
        return self.head(self.features(scale_frames(frames)))

    def probabilities(self, frames: torch.Tensor) -> torch.Tensor:
        """Softmax over the classes, ``(B, classes)``."""
        return torch.softmax(self.forward(frames), dim=-1)


class RegressionNet(nn.Module):
    """RN: steering and throttle (normalised to [-1, 1]) from the last ``sequence_frames`` frames."""

    KIND = "rn"
    CONFIG = RnConfig

    def __init__(self, config: RnConfig | None = None) -> None:
        super().__init__()
        self.config = c = config or RnConfig()
        c1, c2, c3 = c.block_channels
        self.cnn = nn.Sequential(
            nn.Conv2d(6, c1, c.conv1_kernel, stride=c.conv1_stride, padding=c.conv1_kernel // 2), nn.ReLU(),
            nn.MaxPool2d(2),
            nn.Conv2d(c1, c2, 3, padding=1), nn.ReLU(), nn.MaxPool2d(2),
            nn.Conv2d(c2, c3, 3, padding=1), nn.ReLU(), nn.MaxPool2d(2),
            nn.Conv2d(c3, c3, 3, padding=1, groups=c.groups), nn.ReLU(),
            nn.AdaptiveAvgPool2d(c.pooled_hw), nn.Flatten(),
        )
        self.lstm = nn.LSTM(c.feature_size, c.lstm_hidden, batch_first=True)
        self.head = nn.Linear(c.lstm_hidden, 2)

    def frame_features(self, frames: torch.Tensor) -> torch.Tensor:
        """Per-frame features ``(B, feature_size)`` of frames ``(B, 6, H, W)``."""
        return self.cnn(scale_frames(frames))

    def lstm_step(self, features: torch.Tensor, h: torch.Tensor, c: torch.Tensor
                  ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """One LSTM step: ``(output (B, 2), h, c)`` from features ``(B, F)`` and state ``(1, B, hidden)``."""
        out, (h, c) = self.lstm(features.unsqueeze(1), (h, c))
        return self.head(out[:, 0]), h, c

    def zero_state(self, batch: int = 1) -> tuple[torch.Tensor, torch.Tensor]:
        """The LSTM state a sequence starts from."""
        z = torch.zeros(1, batch, self.config.lstm_hidden)
        return z, z.clone()

    def forward(self, sequences: torch.Tensor) -> torch.Tensor:
        """Outputs ``(B, 2)`` at the last frame of ``sequences`` ``(B, T, 6, H, W)``."""
        b, t = sequences.shape[:2]
        feats = self.frame_features(sequences.reshape(b * t, *sequences.shape[2:])).reshape(b, t, -1)
        out, _ = self.lstm(feats)
        return self.head(out[:, -1])


def load_mcn(path: str | Path) -> ClassifierNet:
    """Read an MCN network file (:func:`followers.netfiles.load_network`)."""
    return load_typed(path, ClassifierNet)


def load_rn(path: str | Path) -> RegressionNet:
    """Read an RN network file (:func:`followers.netfiles.load_network`)."""
    return load_typed(path, RegressionNet)
