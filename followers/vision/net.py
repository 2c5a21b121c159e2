"""The stereo pedestrian detector in PyTorch (training and export; the car runs its ONNX form).

Frames enter as ``uint8`` ``(B, 6, H, W)`` and are scaled to [0, 1] inside.
The outputs are the columns of :data:`followers.vision.config.OUTPUTS`.
"""

from __future__ import annotations

import math
from pathlib import Path

from followers.netfiles import load_typed, scale_frames
from followers.vision.config import OUTPUTS, DetectorConfig
from vehicle_model.extras import optional_imports

with optional_imports(__name__):
    import torch
    from torch import nn

#: Weight of the in-view cross-entropy against the two likelihood terms.
IN_VIEW_WEIGHT = 1.0


class DetectorNet(nn.Module):
    """The detector: in view, where (log range, bearing), and how sure (log standard deviations)."""

    KIND = "detector"
    CONFIG = DetectorConfig

    def __init__(self, config: DetectorConfig | None = None) -> None:
        super().__init__()
        self.config = c = config or DetectorConfig()
        c1, c2, c3, c4 = c.channels
        self.features = nn.Sequential(
            nn.Conv2d(6, c1, 5, stride=2, padding=2), nn.ReLU(),
            nn.Conv2d(c1, c2, 3, stride=2, padding=1), nn.ReLU(),
            nn.Conv2d(c2, c3, 3, stride=2, padding=1), nn.ReLU(),
            nn.Conv2d(c3, c4, 3, stride=2, padding=1), nn.ReLU(),
        )
        h, w = c.feature_hw
        self.head = nn.Sequential(nn.Flatten(), nn.Linear(c4 * h * w, c.dense_units), nn.ReLU(),
                                  nn.Linear(c.dense_units, len(OUTPUTS)))

    def forward(self, frames: torch.Tensor) -> torch.Tensor:
        """``(B, 5)``: in-view logit, log range, bearing and the two log standard deviations (clamped)."""
        out = self.head(self.features(scale_frames(frames)))
        c = self.config
        sigmas = out[:, 3:].clamp(c.min_log_sigma, c.max_log_sigma)
        return torch.cat([out[:, :3], sigmas], dim=1)


def detector_loss(outputs: torch.Tensor, targets: torch.Tensor) -> torch.Tensor:
    """Batch mean of the in-view cross-entropy plus, on in-view frames, the Gaussian NLL of log range and bearing.

    ``targets`` is ``(B, 3)``: in view (0/1), log range, bearing (NaN where not in view).
    The likelihood of ``y`` under ``N(mu, sigma)`` is ``0.5 ((y - mu) / sigma)^2 + log sigma``
    (+ a constant): the predicted sigma is pulled to the size of the errors the network makes.
    """
    in_view = targets[:, 0]
    loss = IN_VIEW_WEIGHT * nn.functional.binary_cross_entropy_with_logits(outputs[:, 0], in_view)
    seen = in_view > 0.5
    if bool(seen.any()):
        mu, y, log_sigma = outputs[seen][:, 1:3], targets[seen][:, 1:3], outputs[seen][:, 3:5]
        nll = 0.5 * ((y - mu) * torch.exp(-log_sigma)) ** 2 + log_sigma + 0.5 * math.log(2 * math.pi)
        loss = loss + nll.sum(dim=1).sum() / len(targets)
    return loss


def load_detector_net(path: str | Path) -> DetectorNet:
    """Read a detector network file (:func:`followers.netfiles.load_network`)."""
    return load_typed(path, DetectorNet)
