"""Detector v2 in PyTorch (training and export; the followers run its ONNX form).

Frames enter as ``uint8`` ``(B, 6, H, W)``; the output is ``(B, K, 12)``:
per image strip the columns of :data:`followers.vision.people_config.PEOPLE_OUTPUTS`.
"""

from __future__ import annotations

import math
from pathlib import Path

from followers.netfiles import load_typed, scale_frames
from followers.vision.people_config import PEOPLE_OUTPUTS, PeopleDetectorConfig
from followers.vision.people_labels import NEGATIVE, POSITIVE
from vehicle_model.extras import optional_imports

with optional_imports(__name__):
    import torch
    from torch import nn

#: Weight of the descriptor's squared error (its components are 0-1) against the other terms.
DESCRIPTOR_WEIGHT = 20.0


class PeopleDetectorNet(nn.Module):
    """Detector v2: per image strip, is a person there, where (log range, bearing), how sure, and who."""

    KIND = "detector-v2"
    CONFIG = PeopleDetectorConfig
    where: torch.Tensor  # the coordinate channel, a buffer (1, 1, K)

    def __init__(self, config: PeopleDetectorConfig | None = None) -> None:
        super().__init__()
        self.config = c = config or PeopleDetectorConfig()
        c1, c2, c3, c4 = c.channels
        self.features = nn.Sequential(
            nn.Conv2d(6, c1, 5, stride=2, padding=2), nn.ReLU(),
            nn.Conv2d(c1, c2, 3, stride=2, padding=1), nn.ReLU(),
            nn.Conv2d(c2, c3, 3, stride=2, padding=1), nn.ReLU(),
            nn.Conv2d(c3, c4, 3, stride=(2, 1), padding=1), nn.ReLU(),
        )
        rows = c.input_hw[0] // 16
        # where each strip lies across the image, -1 (left) to 1 (right): convolutions alone cannot know it,
        # and the bearing is absolute (a coordinate channel, as in CoordConv, Liu et al. 2018)
        self.register_buffer("where", torch.linspace(-1.0, 1.0, c.columns).reshape(1, 1, c.columns))
        self.strips = nn.Sequential(
            nn.Conv1d(c4 * rows + 1, c.hidden, 3, padding=1), nn.ReLU(),
            nn.Conv1d(c.hidden, c.hidden, 3, padding=1), nn.ReLU(),
            nn.Conv1d(c.hidden, len(PEOPLE_OUTPUTS), 1),
        )

    def forward(self, frames: torch.Tensor) -> torch.Tensor:
        """``(B, K, 12)``: person logit, log range, bearing, two log sigmas (clamped), descriptor."""
        maps = self.features(scale_frames(frames))
        b, ch, rows, cols = maps.shape
        where = self.where.expand(b, 1, cols)
        out = self.strips(torch.cat([maps.reshape(b, ch * rows, cols), where], dim=1)).transpose(1, 2)
        c = self.config
        sigmas = out[..., 3:5].clamp(c.min_log_sigma, c.max_log_sigma)
        return torch.cat([out[..., :3], sigmas, out[..., 5:]], dim=2)


def people_detector_loss(outputs: torch.Tensor, targets: torch.Tensor) -> torch.Tensor:
    """Batch mean of the strips' person cross-entropy plus, on positive strips, the Gaussian NLL and descriptor error.

    ``targets`` is ``(B, K, 10)`` (:func:`followers.vision.people_labels.strip_targets`):
    state (1 person, 0 none, -1 ignored), log range, bearing, descriptor.
    The cross-entropy is summed over the strips that are not ignored; the
    likelihood of log range and bearing is that of v1's detector
    (``0.5 ((y - mu) / sigma)^2 + log sigma``), the descriptor's term its
    squared error times :data:`DESCRIPTOR_WEIGHT`; every term is divided by
    the batch size, so a frame with more people weighs more.
    """
    state = targets[..., 0]
    counted = (state == POSITIVE) | (state == NEGATIVE)
    logits = outputs[..., 0][counted]
    loss = nn.functional.binary_cross_entropy_with_logits(logits, (state[counted] == POSITIVE).float(),
                                                          reduction="sum")
    seen = state == POSITIVE
    if bool(seen.any()):
        mu, y, log_sigma = outputs[seen][:, 1:3], targets[seen][:, 1:3], outputs[seen][:, 3:5]
        nll = 0.5 * ((y - mu) * torch.exp(-log_sigma)) ** 2 + log_sigma + 0.5 * math.log(2 * math.pi)
        descriptor = ((outputs[seen][:, 5:] - targets[seen][:, 3:]) ** 2).sum(dim=1)
        loss = loss + nll.sum() + DESCRIPTOR_WEIGHT * descriptor.sum()
    return loss / len(targets)


def load_people_detector_net(path: str | Path) -> PeopleDetectorNet:
    """Read a detector-v2 network file (:func:`followers.netfiles.load_network`)."""
    return load_typed(path, PeopleDetectorNet)
