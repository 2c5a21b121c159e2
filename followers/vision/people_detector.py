"""Detector v2 at run time on onnxruntime (no torch on this path): every person the frame shows.

:class:`PeopleCameraDetector` loads a folder written by ``ftl export
--detector`` from a detector-v2 network and turns a ``(6, H, W)`` uint8
frame into one :class:`PersonOutput` per image strip that holds a person:
:func:`decode_people` keeps the strips whose person probability reaches the
threshold and drops a strip whose neighbour is more sure of what looks like
the same person (a person between two strips lights both), and
:func:`people_detections` hands the trackers :class:`~vehicle_model.sensors.Detection`
rows with their standard deviations and the network's appearance descriptor.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from followers.vision.detector import INFO_FILE, CameraDetector, load_detector
from followers.vision.people_config import DESCRIPTOR_SIZE, PEOPLE_OUTPUTS, PeopleDetectorConfig
from vehicle_model.sensors import Detection

#: The network kind of detector v2's export folders.
NETWORK_V2 = "detector-v2"
#: Two neighbouring strips see the same person when their log ranges and bearings differ less than this.
SAME_PERSON_LOG_RANGE = 0.2
SAME_PERSON_BEARING_RAD = 0.12


@dataclass(frozen=True)
class PersonOutput:
    """One strip's person: probability; range (m), bearing (rad), their standard deviations; descriptor; strip."""

    p_person: float
    range_m: float
    bearing_rad: float
    range_sigma_m: float
    bearing_sigma_rad: float
    descriptor: tuple[float, ...]
    strip: int


def decode_people(raw: np.ndarray, threshold: float) -> list[PersonOutput]:
    """One frame's ``(K, 12)`` outputs as the people in it, left to right in the image.

    A strip counts when its probability is at least ``threshold`` and no
    neighbouring strip is more sure of a person at about the same range and
    bearing (:data:`SAME_PERSON_LOG_RANGE`, :data:`SAME_PERSON_BEARING_RAD`;
    on a tie the left strip stays).
    """
    raw = np.asarray(raw, dtype=np.float64)
    if raw.ndim != 2 or raw.shape[1] != len(PEOPLE_OUTPUTS):
        raise ValueError(f"detector-v2 outputs are (K, {len(PEOPLE_OUTPUTS)}) per frame, got {raw.shape}")
    p = 1.0 / (1.0 + np.exp(-raw[:, 0]))
    out = []
    for k in range(len(raw)):
        if p[k] < threshold:
            continue
        beaten = False
        for j in (k - 1, k + 1):
            if 0 <= j < len(raw) and (p[j] > p[k] or (p[j] == p[k] and j < k)) and p[j] >= threshold \
                    and abs(raw[j, 1] - raw[k, 1]) < SAME_PERSON_LOG_RANGE \
                    and abs(raw[j, 2] - raw[k, 2]) < SAME_PERSON_BEARING_RAD:
                beaten = True
        if beaten:
            continue
        range_m = math.exp(raw[k, 1])
        out.append(PersonOutput(float(p[k]), range_m, float(raw[k, 2]), range_m * math.exp(raw[k, 3]),
                                math.exp(raw[k, 4]), tuple(float(v) for v in raw[k, 5:5 + DESCRIPTOR_SIZE]), k))
    return out


def people_detections(people: list[PersonOutput], stamp_s: float, max_relative_range_sigma: float = math.inf,
                      max_bearing_sigma_rad: float = math.inf) -> list[Detection]:
    """The people as the trackers read them, nearest first; a person whose spread is too wide is dropped."""
    kept = [q for q in people if q.range_sigma_m <= max_relative_range_sigma * q.range_m
            and q.bearing_sigma_rad <= max_bearing_sigma_rad]
    return [Detection(q.range_m, q.bearing_rad, stamp_s, q.range_sigma_m, q.bearing_sigma_rad, q.descriptor)
            for q in sorted(kept, key=lambda q: q.range_m)]


class PeopleCameraDetector(CameraDetector):
    """Detector v2's ONNX graph in one onnxruntime session.

    Parameters
    ----------
    folder
        An export folder of detector v2.
    threads
        Intra-op threads of the session.
    """

    NETWORK = NETWORK_V2
    CONFIG = PeopleDetectorConfig

    def detect_people(self, frames: np.ndarray, threshold: float) -> list[list[PersonOutput]]:
        """The people of each frame (:func:`decode_people`)."""
        return [decode_people(raw, threshold) for raw in self.raw(frames)]


def shipped_people_detector_dir() -> Path:
    """The export folder of the shipped detector-v2 weights."""
    return Path(__file__).resolve().parent / "weights" / "detector-compact-v2"


def load_people_detector(where: str, threads: int = 1) -> PeopleCameraDetector:
    """``"shipped"`` or an export folder of detector v2 (:func:`followers.vision.detector.load_detector`)."""
    return load_detector(where, threads, PeopleCameraDetector, shipped_people_detector_dir())


#: The run-time class of each detector kind an export folder's ``export.json`` may name.
RUNTIMES: dict[str, type[CameraDetector]] = {"detector": CameraDetector, NETWORK_V2: PeopleCameraDetector}


def load_any_detector(where: str, threads: int = 1) -> CameraDetector:
    """``"shipped"`` (v1) or an export folder of either detector, opened as the kind its ``export.json`` names.

    A folder whose ``export.json`` is missing or unreadable opens as v1, whose
    loader names what is wrong with it.
    """
    info = Path(where) / INFO_FILE
    kind = "detector"
    if where != "shipped" and info.is_file():
        try:
            named = json.loads(info.read_text()).get("network")
        except (OSError, json.JSONDecodeError, AttributeError):
            named = None
        kind = named if named in RUNTIMES else kind
    return load_detector(where, threads, RUNTIMES[kind])
