"""The run-time stereo pedestrian detector on onnxruntime (no torch on this path).

:class:`CameraDetector` loads a folder written by ``ftl export --detector``
(``detector.onnx`` and ``export.json``) and turns one ``(6, H, W)`` uint8
frame into a :class:`~vehicle_model.sensors.Detection` with its predicted
standard deviations, or None when the pedestrian is judged not in view.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from followers.vision.config import OUTPUTS, DetectorConfig
from vehicle_model.errors import ConfigError, DataFileError, ObservationError
from vehicle_model.sensors import Detection

ONNX_FILE, INFO_FILE = "detector.onnx", "export.json"
#: The network kind an export folder of the detector names in its ``export.json``.
NETWORK = "detector"


@dataclass(frozen=True)
class DetectorOutput:
    """One frame's verdict: probability in view; range (m), bearing (rad) and their standard deviations."""

    p_in_view: float
    range_m: float
    bearing_rad: float
    range_sigma_m: float
    bearing_sigma_rad: float


def decode_outputs(raw: np.ndarray) -> list[DetectorOutput]:
    """The network's ``(B, 5)`` outputs as :class:`DetectorOutput` (range and its sigma out of log space)."""
    out = []
    for row in np.asarray(raw, dtype=np.float64):
        logit, log_range, bearing, log_sigma_r, log_sigma_b = (float(v) for v in row[:len(OUTPUTS)])
        range_m = math.exp(log_range)
        out.append(DetectorOutput(1.0 / (1.0 + math.exp(-logit)), range_m, bearing,
                                  range_m * math.exp(log_sigma_r), math.exp(log_sigma_b)))
    return out


class CameraDetector:
    """The detector's ONNX graph in one onnxruntime session (a subclass names another network kind).

    Parameters
    ----------
    folder
        An export folder of the detector.
    threads
        Intra-op threads of the session.

    Raises
    ------
    DataFileError
        If the folder lacks its files, or holds another network's export.
    """

    #: The network kind the export folder must name, and its sizes' class.
    NETWORK: str = NETWORK
    CONFIG: Any = DetectorConfig

    def __init__(self, folder: str | Path, threads: int = 1) -> None:
        import onnxruntime

        folder = Path(folder)
        if not (folder / INFO_FILE).is_file():
            raise DataFileError(f"{folder} lacks {INFO_FILE}: not a detector export (write one with "
                                "followers.vision.export.export_detector, or ftl export)")
        try:
            info = json.loads((folder / INFO_FILE).read_text())
        except (OSError, json.JSONDecodeError) as err:
            raise DataFileError(f"{folder / INFO_FILE}: unreadable ({err})") from None
        if not isinstance(info, dict) or info.get("network") != self.NETWORK:
            kind = info.get("network", "the DNN hierarchy") if isinstance(info, dict) else "?"
            raise DataFileError(f"{folder} holds an export of {kind}, not of the {self.NETWORK}")
        if not (folder / ONNX_FILE).is_file():
            raise DataFileError(f"{folder} lacks {ONNX_FILE}: an incomplete detector export")
        try:
            self.config = self.CONFIG.from_dict(info["config"])
        except (KeyError, TypeError, ConfigError) as err:
            raise DataFileError(f"{folder / INFO_FILE}: not a detector configuration ({err})") from None
        options = onnxruntime.SessionOptions()
        options.intra_op_num_threads = threads
        options.inter_op_num_threads = 1
        try:
            self._session = onnxruntime.InferenceSession(str(folder / ONNX_FILE), options,
                                                         providers=["CPUExecutionProvider"])
        except Exception as err:  # onnxruntime raises its own types for a corrupt graph
            raise DataFileError(f"{folder / ONNX_FILE}: not a readable ONNX graph ({type(err).__name__})") from None
        self.info = info
        #: SHA-1 of the ONNX graph: what the detector's outputs depend on (a cache key of what they make).
        self.digest = hashlib.sha1((folder / ONNX_FILE).read_bytes()).hexdigest()

    @property
    def input_hw(self) -> tuple[int, int]:
        """Frame size the detector takes, px."""
        return self.config.input_hw

    def raw(self, frames: np.ndarray) -> np.ndarray:
        """The network's outputs for frames ``(B, 6, H, W)`` uint8 (v1: ``(B, 5)``).

        Raises
        ------
        ObservationError
            For frames of another shape or type.
        """
        frames = np.asarray(frames)
        h, w = self.input_hw
        if frames.ndim != 4 or frames.shape[1:] != (6, h, w) or frames.dtype != np.uint8:
            raise ObservationError(f"the detector takes (B, 6, {h}, {w}) uint8 frames, got {frames.shape} "
                                   f"{frames.dtype}")
        return self._session.run(None, {"frames": frames})[0]

    def detect(self, frames: np.ndarray) -> list[DetectorOutput]:
        """One verdict per frame."""
        return decode_outputs(self.raw(frames))

    def detection(self, frame: np.ndarray, stamp_s: float, threshold: float,
                  max_relative_range_sigma: float = math.inf, max_bearing_sigma_rad: float = math.inf
                  ) -> Detection | None:
        """One frame as the trackers read it: a detection with its standard deviations, or None.

        None when the in-view probability is below ``threshold``, or the
        predicted spread is wider than ``max_relative_range_sigma`` (range
        sigma over range) or ``max_bearing_sigma_rad``.
        """
        return detection_of(self.detect(frame[None])[0], stamp_s, threshold, max_relative_range_sigma,
                            max_bearing_sigma_rad)


def detection_of(out: DetectorOutput, stamp_s: float, threshold: float, max_relative_range_sigma: float = math.inf,
                 max_bearing_sigma_rad: float = math.inf) -> Detection | None:
    """A verdict as the trackers read it (see :meth:`CameraDetector.detection`)."""
    if (out.p_in_view < threshold or out.range_sigma_m > max_relative_range_sigma * out.range_m
            or out.bearing_sigma_rad > max_bearing_sigma_rad):
        return None
    return Detection(out.range_m, out.bearing_rad, stamp_s, out.range_sigma_m, out.bearing_sigma_rad)


def shipped_detector_dir() -> Path:
    """The export folder of the shipped detector weights."""
    return Path(__file__).resolve().parent / "weights" / "detector-compact-v1"


DetectorT = TypeVar("DetectorT", bound=CameraDetector)


def load_detector(where: str, threads: int = 1, kind: type[DetectorT] = CameraDetector,  # type: ignore[assignment]
                  shipped: Path | None = None) -> DetectorT:
    """``"shipped"`` or an export folder, opened as ``kind`` (v1's :class:`CameraDetector` by default).

    ``shipped`` is the folder ``"shipped"`` names (default v1's).

    Raises
    ------
    ConfigError
        For a missing folder.
    """
    folder = (shipped or shipped_detector_dir()) if where == "shipped" else Path(where)
    if not folder.exists():
        raise ConfigError(f"detector {where!r}: {folder} does not exist")
    return kind(folder, threads)
