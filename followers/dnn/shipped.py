"""Where the shipped networks live (no torch: the onnx backend uses this too)."""

from __future__ import annotations

from pathlib import Path

WEIGHTS_DIR = Path(__file__).with_name("weights")
ONNX_DIR = WEIGHTS_DIR / "onnx-compact"


def shipped(network: str, size: str = "compact") -> Path:
    """Path of a shipped network file, e.g. ``shipped("mcn")``."""
    return WEIGHTS_DIR / f"{network}-{size}.pt"
