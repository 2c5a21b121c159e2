"""Where the shipped networks live (no torch: the onnx backend uses this too).

Releases: ``v1`` (``dnn-hierarchy-v1``: trained on the paper's protocol) and
``v2`` (``dnn-hierarchy-v2``: the extended protocol, signed brake labels
and DAgger; see ``weights/MODEL_CARD-v2.md``) and ``v3`` (``dnn-hierarchy-v3``:
``expert-v3`` on the procedural ``tune-v2/train`` walks, other people in the
data, selected by paired closed-loop tests on ``tune-v2/val``; see
``weights/MODEL_CARD-v3.md``).
"""

from __future__ import annotations

from pathlib import Path

from vehicle_model.errors import ConfigError

WEIGHTS_DIR = Path(__file__).with_name("weights")
RELEASES = ("v1", "v2", "v3")


def _suffix(release: str) -> str:
    if release not in RELEASES:
        raise ConfigError(f"unknown network release {release!r} (shipped: {', '.join(RELEASES)})")
    return "" if release == "v1" else f"-{release}"


def shipped(network: str, size: str = "compact", release: str = "v1") -> Path:
    """Path of a shipped network file, e.g. ``shipped("mcn")`` or ``shipped("rn", release="v2")``."""
    return WEIGHTS_DIR / f"{network}-{size}{_suffix(release)}.pt"


def shipped_onnx(release: str = "v1") -> Path:
    """Folder of a release's ONNX export (``ftl export``)."""
    return WEIGHTS_DIR / f"onnx-compact{_suffix(release)}"
