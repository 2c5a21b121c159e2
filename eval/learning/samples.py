"""Training and test samples from the drive logs of ``ftl record``: frames for the MCN, 5-frame windows for the RN.

The manifest (``manifest.json``) says which log belongs to which data set
and split.  When the frames fit in ``memory_limit_bytes`` they are read once
into one uint8 tensor and batches are gathered by indexing it; otherwise
every sample is a contiguous slice read from its HDF5 file, opened lazily in
whichever process (DataLoader worker) reads it.  An RN sample is the window
of ``sequence_frames`` frames ending at frame ``i`` of one log, labelled with
the command recorded at ``i``; a window never crosses a log boundary.
"""

from __future__ import annotations

import io
import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from eval.learning import BOTH
from eval.learning.drive_log import read_drive_log
from eval.learning.people_data import log_strip_targets
from followers.dnn.labels import normalise, throttle_targets
from followers.dnn.leader_gate import apply_bands
from followers.vision.labels import detector_targets
from followers.vision.people_config import PeopleDetectorConfig
from vehicle_model.errors import ConfigError, DataFileError
from vehicle_model.extras import optional_imports

with optional_imports(__name__):
    import h5py
    import torch


DEFAULT_MEMORY_LIMIT_BYTES = 6 * 2**30
#: The pseudo data set of the stereo detector: every log of a split.
DETECTOR = "detector"


def manifest_logs(folder: str | Path, dataset: str, split: str) -> list[dict]:
    """The manifest entries of ``dataset`` (``classifier``/``regression``) and ``split`` (``train``/``test``).

    Logs marked ``both`` (the extended protocol's walks) serve either data set;
    the ``detector`` data set is every log of the split (its labels come from the poses).
    """
    path = Path(folder) / "manifest.json"
    if not path.is_file():
        raise DataFileError(f"{path} not found: record the logs into {folder} first")
    try:
        logs = json.loads(path.read_text())["logs"]
    except (json.JSONDecodeError, KeyError, TypeError) as err:
        raise DataFileError(f"{path}: not a drive-log manifest ({err})") from None
    chosen = [log for log in logs if (dataset == DETECTOR or log.get("dataset") in (dataset, BOTH))
              and log.get("split") == split]
    if not chosen:
        raise ConfigError(f"{path} lists no {dataset} logs in the {split} split")
    return chosen


@dataclass
class LogSamples:
    """Labels of every frame of several logs, and the way to their frames.

    Attributes
    ----------
    paths
        The log files, in order.
    entries
        Their manifest entries.
    offsets
        ``(n_logs + 1,)`` start of each log in the concatenated frame index.
    targets
        ``(N, 2)`` float32 steering and throttle normalised to [-1, 1].
    visible
        ``(N,)`` int64 MCN class (1: pedestrian in view).
    detection
        ``(N, 3)`` float32 detector targets: in view, log range, bearing
        (:func:`followers.vision.labels.detector_targets`).
    people
        ``(N, K, 10)`` float32 detector-v2 targets of every image strip
        (:func:`followers.vision.people_labels.strip_targets`), or None
        when not asked for.
    bands
        ``(N, 4)`` the leader gate's kept columns of every frame
        (:func:`followers.dnn.leader_gate.log_bands`), already applied to
        the frames (in memory, or as they are streamed), or None.
    fill_dn
        The masked pixels' value, DN.
    frame_shape
        ``(6, H, W)``.
    frames
        ``(N, 6, H, W)`` uint8 tensor when held in memory, else None (streamed).
    """

    paths: list[Path]
    entries: list[dict]
    offsets: np.ndarray
    targets: np.ndarray
    visible: np.ndarray
    detection: np.ndarray
    frame_shape: tuple[int, int, int]
    frames: torch.Tensor | None
    people: np.ndarray | None = None
    bands: np.ndarray | None = None
    fill_dn: int = 0

    def __len__(self) -> int:
        return int(self.offsets[-1])

    @property
    def in_memory(self) -> bool:
        """Frames held in memory (not streamed)."""
        return self.frames is not None

    def window_ends(self, sequence_frames: int) -> np.ndarray:
        """Global indices of every frame that ends a full in-log window of ``sequence_frames``."""
        ends = [np.arange(a + sequence_frames - 1, b) for a, b in zip(self.offsets[:-1], self.offsets[1:])]
        return np.concatenate(ends) if ends else np.zeros(0, np.int64)

    def log_of(self, index: int) -> tuple[int, int]:
        """``(log number, frame within it)`` of a global index."""
        log = int(np.searchsorted(self.offsets, index, side="right") - 1)
        return log, int(index - self.offsets[log])


def load_samples(folder: str | Path | Sequence[str | Path], dataset: str, split: str, input_hw: tuple[int, int],
                 *, memory_limit_bytes: int = DEFAULT_MEMORY_LIMIT_BYTES, throttle_label: str = "rc",
                 strips: PeopleDetectorConfig | None = None, leader_gate: Any = None) -> LogSamples:
    """Labels of a split, and its frames in memory if they fit.

    ``folder`` may be several record folders (e.g. the expert's logs and a
    DAgger round's); their logs are concatenated.  ``throttle_label`` says
    how the recorded throttle becomes the RN's target
    (:func:`followers.dnn.labels.throttle_targets`).  ``strips`` (detector
    v2's sizes) also computes every person's strip targets, from logs that
    carry the people's ray-cast ``visible_fraction``.  ``leader_gate``
    (:class:`followers.dnn.leader_gate.LeaderGateSettings`) masks every
    frame as ``dnn-hierarchy-v3``'s gate masks the RN's input at run time;
    each log's bands are computed once and kept beside it
    (:func:`gate_bands`).

    Raises
    ------
    ConfigError
        Naming the log whose frames do not have the networks' input size, or
        a missing or unreadable log.
    """
    folders = [Path(folder)] if isinstance(folder, (str, Path)) else [Path(f) for f in folder]
    entries, paths = [], []
    for here in folders:
        chosen = manifest_logs(here, dataset, split)
        entries += chosen
        paths += [here / entry["file"] for entry in chosen]
    targets, visible, detection, people, bands, lengths = [], [], [], [], [], []
    shape: tuple[int, int, int] = (6, *input_hw)
    gate_detector = None if leader_gate is None else _gate_detector(leader_gate)  # one for every log
    for path in paths:
        log = read_drive_log(path, frames=False)
        frame_shape = log.frames.shape[1:]  # (6, H, W) even when the frames are not loaded
        if frame_shape[1:] != tuple(input_hw):
            raise ConfigError(f"{path}: frames are {frame_shape[1]}x{frame_shape[2]} but the network takes "
                              f"{input_hw[0]}x{input_hw[1]} (record at a matching resolution)")
        shape = (int(frame_shape[0]), int(frame_shape[1]), int(frame_shape[2]))
        targets.append(normalise(log.steering, throttle_targets(log.throttle, throttle_label)).astype(np.float32))
        visible.append(log.pedestrian_visible.astype(np.int64))
        detection.append(detector_targets(log.camera, log.series["vehicle_pose"], log.series["pedestrian_pose"],
                                          log.pedestrian_visible))
        if strips is not None:
            people.append(log_strip_targets(log, strips))
        if leader_gate is not None:
            bands.append(gate_bands(path, leader_gate, gate_detector))
        lengths.append(len(log))
    offsets = np.concatenate([[0], np.cumsum(lengths)]).astype(np.int64)
    total_bytes = int(offsets[-1]) * int(np.prod(shape))
    frames = None
    if total_bytes <= memory_limit_bytes:
        frames = torch.empty((int(offsets[-1]), *shape), dtype=torch.uint8)
        for path, start, stop in zip(paths, offsets[:-1], offsets[1:]):
            with h5py.File(path, "r") as f:
                f["frames"].read_direct(frames[start:stop].numpy(), np.s_[:stop - start])
    all_bands = np.concatenate(bands) if leader_gate is not None else None
    if frames is not None and all_bands is not None:
        for start in range(0, len(frames), 1024):
            view = frames[start:start + 1024].numpy()
            view[...] = apply_bands(view, all_bands[start:start + 1024], leader_gate.fill_dn)
    return LogSamples(paths, entries, offsets, np.concatenate(targets), np.concatenate(visible),
                      np.concatenate(detection), shape, frames,
                      np.concatenate(people) if strips is not None else None, all_bands,
                      leader_gate.fill_dn if leader_gate is not None else 0)


def _gate_detector(settings: Any) -> Any:
    """The gate's detector v2, opened once for all of a split's logs."""
    from followers.vision.people_detector import load_people_detector

    return load_people_detector(settings.detector, settings.detector_threads)


def gate_bands(path: str | Path, settings: Any, detector: Any = None) -> np.ndarray:
    """The leader gate's bands of a log, computed once and kept beside it (``NAME.h5.gate-<key>.npy``).

    The key hashes the gate's settings and its detector's ONNX graph, so other settings or another
    detector compute their own; the file is written atomically.  ``detector``: the gate's detector
    already open (None: open ``settings.detector``).
    """
    import dataclasses
    import hashlib

    from followers.dnn.leader_gate import log_bands
    from vehicle_model.atomic import atomic_write_bytes

    if detector is None:
        detector = _gate_detector(settings)
    text = json.dumps(dataclasses.asdict(settings), sort_keys=True, default=str) + detector.digest
    key = hashlib.sha1(text.encode()).hexdigest()[:12]
    cache = Path(f"{path}.gate-{key}.npy")
    if cache.is_file():
        return np.load(cache)
    bands = log_bands(read_drive_log(path), settings, detector)
    buffer = io.BytesIO()
    np.save(buffer, bands)
    atomic_write_bytes(cache, buffer.getvalue())
    return bands


class StreamedWindows(torch.utils.data.Dataset):
    """Samples read from HDF5 on demand: each is one contiguous slice of one log.

    Item ``k`` is the window of ``length`` frames ending at ``ends[k]``
    (``length`` 1: a single frame for the MCN).  Files are opened on first
    use in the reading process and kept open there.
    """

    def __init__(self, samples: LogSamples, ends: np.ndarray, length: int) -> None:
        self.samples, self.ends, self.length = samples, ends, length
        self._files: dict[int, h5py.File] = {}
        self._pid = os.getpid()

    def __len__(self) -> int:
        return len(self.ends)

    def __getitem__(self, k: int) -> torch.Tensor:
        if os.getpid() != self._pid:  # a forked worker must not share the parent's handles
            self._files, self._pid = {}, os.getpid()
        log, i = self.samples.log_of(int(self.ends[k]))
        if log not in self._files:
            self._files[log] = h5py.File(self.samples.paths[log], "r")
        block = self._files[log]["frames"][i - self.length + 1:i + 1]
        if self.samples.bands is not None:
            g = int(self.ends[k])
            block = apply_bands(block, self.samples.bands[g - self.length + 1:g + 1], self.samples.fill_dn)
        return torch.from_numpy(block if self.length > 1 else block[0])


def gather(samples: LogSamples, ends: np.ndarray, length: int) -> torch.Tensor:
    """Frames (``length`` 1: ``(B, 6, H, W)``) or windows (``(B, length, 6, H, W)``) ending at ``ends``, in memory."""
    if samples.frames is None:
        raise ConfigError("gather() needs the frames in memory; use StreamedWindows")
    index = torch.as_tensor(np.asarray(ends), dtype=torch.long)
    if length == 1:
        return samples.frames[index]
    steps = torch.arange(-length + 1, 1)
    return samples.frames[index[:, None] + steps[None, :]]
