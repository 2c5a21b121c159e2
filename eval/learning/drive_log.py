"""HDF5 drive logs: one file per drive, frames in order, as the paper's car logged them.

Schema (``schema = "ftl-drive-log"``, ``schema_version = 2``):

=====================  ==============  =============================================
dataset                shape, dtype    meaning
=====================  ==============  =============================================
``frames``             (N, 6, H, W) u1 left RGB + right RGB; one frame per chunk, lzf
``steering``           (N,) f4         RC steering command [-100, 100]
``throttle``           (N,) f4         RC throttle command [0, 100]
``pedestrian_visible`` (N,) bool       pedestrian inside the camera's field of view
``t_s``                (N,) f8         time, s
``vehicle_pose``       (N, 3) f8       x, y (m), yaw (rad)
``vehicle_speed``      (N,) f8         m/s
``pedestrian_pose``    (N, 3) f8       x, y (m), heading (rad)
``pedestrian_present`` (N,) bool       the pedestrian is in the scene at all
``others_pose``        (N, M, 3) f8    each other person's x, y (m), heading (rad)
``others_present``     (N, M) bool     each other person is in the scene
``visible_fraction``   (N, 1 + M) f4   optional: the share of each person's body the camera
                                       sees (the leader first; ray-cast,
                                       :func:`vehicle_model.visibility.visible_fractions`)
``status``             (2,) i8         frames written, complete (0/1)
=====================  ==============  =============================================

"The pedestrian" is the leader; ``M`` other people (0 in a scene with the
leader alone).  Attributes: ``schema``, ``schema_version``, ``camera`` and
``renderer`` (JSON of the scaled :class:`StereoCamera` and the
:class:`RenderSettings`), ``scenario_id``, ``seed``, ``pedestrian_id``,
``follower_id``, ``control_rate_hz``, ``other_ids`` (JSON list of the
others' appearance ids).  Schema-1 logs (written before others existed)
still read, as scenes with no others.  ``visible_fraction`` is written by
the recorders that ray-cast every person (closed-loop drives, DAgger rounds
and the people protocol; not the detector protocol); readers that do not
need it ignore it, and a log without it reads with the series absent.

Writing is crash-safe: the file is written as ``NAME.h5.partial`` in HDF5's
single-writer/multiple-reader mode and flushed every ``flush_every`` frames,
so a killed writer leaves a partial file that reads up to its last flush and
says it is incomplete; only a finished log is renamed to ``NAME.h5``.
"""

from __future__ import annotations

import dataclasses
import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from vehicle_model.camera import StereoCamera
from vehicle_model.errors import DataFileError
from vehicle_model.extras import optional_imports
from vehicle_model.render import RenderSettings

with optional_imports(__name__):
    import h5py

SCHEMA = "ftl-drive-log"
SCHEMA_VERSION = 2
#: Schemas this version reads (1: no other people).
READS_SCHEMAS = (1, 2)
PARTIAL_SUFFIX = ".partial"
_SERIES: dict[str, tuple[tuple[int, ...], str]] = {
    "steering": ((), "f4"), "throttle": ((), "f4"), "pedestrian_visible": ((), "?"), "t_s": ((), "f8"),
    "vehicle_pose": ((3,), "f8"), "vehicle_speed": ((), "f8"), "pedestrian_pose": ((3,), "f8"),
    "pedestrian_present": ((), "?"),
}
_OTHER_SERIES: dict[str, tuple[tuple[int, ...], str]] = {"others_pose": ((3,), "f8"), "others_present": ((), "?")}
#: The optional per-person series.
VISIBLE_FRACTION = "visible_fraction"
META_KEYS = ("scenario_id", "seed", "pedestrian_id", "follower_id", "control_rate_hz")


class DriveLogError(DataFileError):
    """A drive log that cannot be read: missing, foreign, corrupted or incomplete."""


@dataclass(frozen=True)
class DriveLogMeta:
    """What a drive log says about itself."""

    scenario_id: str
    seed: int
    pedestrian_id: str
    follower_id: str
    control_rate_hz: float
    #: The other people's appearance ids (the leader is ``pedestrian_id``).
    other_ids: tuple[str, ...] = ()


class DriveLogWriter:
    """Appends frames and labels to a new drive log (use as a context manager).

    Parameters
    ----------
    path
        Final file name (``.h5``); the partial file sits beside it.
    camera
        The camera at the frames' resolution.
    settings
        The renderer's settings.
    meta
        Scenario, seed, pedestrian, follower, rate.
    flush_every
        Frames between flushes (the most a crash can lose).
    visibility
        Also write ``visible_fraction`` (every :meth:`append` then gives it).
    """

    def __init__(self, path: str | Path, camera: StereoCamera, settings: RenderSettings, meta: DriveLogMeta,
                 flush_every: int = 32, visibility: bool = False) -> None:
        self.path = Path(path)
        self.partial = self.path.with_name(self.path.name + PARTIAL_SUFFIX)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.flush_every = flush_every
        self._buffer: list[tuple] = []
        self.count = 0
        h, w = settings.height_px, settings.width_px
        self._file = h5py.File(self.partial, "w", libver="latest")
        f = self._file
        f.attrs["schema"], f.attrs["schema_version"] = SCHEMA, SCHEMA_VERSION
        f.attrs["camera"] = json.dumps(dataclasses.asdict(camera))
        f.attrs["renderer"] = json.dumps(dataclasses.asdict(settings))
        for key in META_KEYS:
            f.attrs[key] = getattr(meta, key)
        f.attrs["other_ids"] = json.dumps(list(meta.other_ids))
        self._others = len(meta.other_ids)
        f.create_dataset("frames", (0, 6, h, w), "u1", maxshape=(None, 6, h, w), chunks=(1, 6, h, w),
                         compression="lzf")
        for name, (shape, dtype) in _SERIES.items():
            f.create_dataset(name, (0, *shape), dtype, maxshape=(None, *shape), chunks=(1024, *shape))
        for name, (shape, dtype) in _OTHER_SERIES.items():  # chunks must be non-empty even with nobody else
            f.create_dataset(name, (0, self._others, *shape), dtype, maxshape=(None, None, *shape),
                             chunks=(1024, max(self._others, 1), *shape))
        self._visibility = visibility
        if visibility:
            f.create_dataset(VISIBLE_FRACTION, (0, 1 + self._others), "f4", maxshape=(None, 1 + self._others),
                             chunks=(1024, 1 + self._others))
        f.create_dataset("status", data=np.array([0, 0], dtype=np.int64))
        f.swmr_mode = True

    def append(self, frame: np.ndarray, steering: float, throttle: float, visible: bool, t_s: float,
               vehicle_pose: tuple[float, float, float], vehicle_speed: float,
               pedestrian_pose: tuple[float, float, float], pedestrian_present: bool,
               others: Sequence[tuple[float, float, float, bool]] = (),
               visible_fraction: Sequence[float] | None = None) -> None:
        """Add one frame and its labels.

        ``others`` holds ``(x, y, heading, present)`` of each other person;
        ``visible_fraction`` (a log opened with ``visibility``) the seen
        share of each person's body, the leader first.
        """
        if len(others) != self._others:
            raise ValueError(f"{self.path}: this log holds {self._others} other people, a row gave {len(others)}")
        row = [frame, steering, throttle, visible, t_s, vehicle_pose, vehicle_speed, pedestrian_pose,
               pedestrian_present, np.array([o[:3] for o in others], dtype=np.float64).reshape(self._others, 3),
               np.array([o[3] for o in others], dtype=bool)]
        if self._visibility:
            if visible_fraction is None or len(visible_fraction) != 1 + self._others:
                raise ValueError(f"{self.path}: this log holds the visible fraction of {1 + self._others} people, "
                                 f"a row gave {None if visible_fraction is None else len(visible_fraction)}")
            row.append(np.asarray(visible_fraction, dtype=np.float32))
        self._buffer.append(tuple(row))
        if len(self._buffer) >= self.flush_every:
            self.flush()

    def flush(self) -> None:
        """Write the buffered frames and make them durable for readers."""
        if not self._buffer:
            return
        f, n, k = self._file, self.count, len(self._buffer)
        columns = list(zip(*self._buffer))
        f["frames"].resize(n + k, axis=0)
        f["frames"][n:n + k] = np.stack(columns[0])
        names = [*_SERIES, *_OTHER_SERIES] + ([VISIBLE_FRACTION] if self._visibility else [])
        for name, values in zip(names, columns[1:]):
            f[name].resize(n + k, axis=0)
            f[name][n:n + k] = np.asarray(values)
        self.count = n + k
        f["status"][0] = self.count
        self._buffer.clear()
        f.flush()

    def close(self, complete: bool = True) -> Path:
        """Flush, mark the log complete and give it its final name."""
        self.flush()
        self._file["status"][1] = 1 if complete else 0
        self._file.flush()
        self._file.close()
        if complete:
            os.replace(self.partial, self.path)
            return self.path
        return self.partial

    def __enter__(self) -> "DriveLogWriter":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if self._file.id.valid:
            self.close(complete=exc_type is None)


@dataclass(frozen=True)
class DriveLog:
    """A drive log read back into memory (frames included).

    Attributes
    ----------
    path
        The file.
    complete
        False for a partial file (an interrupted drive).
    meta
        Scenario, seed, pedestrian, follower, rate.
    camera, settings
        The camera and renderer the frames came from.
    frames
        (N, 6, H, W) uint8.
    series
        Every per-frame array of the schema, by name.
    """

    path: Path
    complete: bool
    meta: DriveLogMeta
    camera: StereoCamera
    settings: RenderSettings
    frames: np.ndarray
    series: dict[str, np.ndarray]

    def __len__(self) -> int:
        return len(self.series["steering"])

    @property
    def steering(self) -> np.ndarray:
        """RC steering per frame."""
        return self.series["steering"]

    @property
    def throttle(self) -> np.ndarray:
        """RC throttle per frame."""
        return self.series["throttle"]

    @property
    def pedestrian_visible(self) -> np.ndarray:
        """Visibility label per frame."""
        return self.series["pedestrian_visible"]


def _open(path: Path) -> h5py.File:
    """Open read-only; a file its writer left open (killed mid-drive) is opened as an SWMR reader.

    A plain open first: SWMR readers retry failed metadata reads, which on a
    truncated file takes very long, while a plain open fails at once.
    """
    if not path.exists():
        raise DriveLogError(f"{path}: no such drive log")
    try:
        return h5py.File(path, "r")
    except OSError as err:
        if "already open for write" not in str(err):
            raise DriveLogError(f"{path}: not a readable HDF5 drive log ({err})") from None
    try:
        return h5py.File(path, "r", swmr=True, libver="latest")
    except OSError as err:
        raise DriveLogError(f"{path}: not a readable HDF5 drive log ({err})") from None


def read_drive_log(path: str | Path, *, frames: bool = True) -> DriveLog:
    """Read a drive log, complete or partial, validating its schema.

    Parameters
    ----------
    path
        The ``.h5`` (or ``.h5.partial``) file.
    frames
        Load the frames (False: labels only, frames empty).

    Raises
    ------
    DriveLogError
        Naming the file and what is wrong with it.
    """
    path = Path(path)
    with _open(path) as f:
        try:
            if f.attrs.get("schema") != SCHEMA:
                raise DriveLogError(f"{path}: not a follow-the-leader drive log (schema attribute "
                                    f"{f.attrs.get('schema')!r})")
            version = int(f.attrs.get("schema_version", -1))
            if version not in READS_SCHEMAS:
                raise DriveLogError(f"{path}: drive-log schema {version}, this version reads "
                                    f"{', '.join(map(str, READS_SCHEMAS))}")
            others = _OTHER_SERIES if version >= 2 else {}
            missing = [name for name in ("frames", "status", *_SERIES, *others) if name not in f]
            if missing:
                raise DriveLogError(f"{path}: drive log lacks the dataset {missing[0]!r}")
            count, complete = (int(x) for x in f["status"][()])
            lengths = {name: f[name].shape[0] for name in ("frames", *_SERIES, *others)}
            short = [name for name, n in lengths.items() if n < count]
            if short:
                raise DriveLogError(f"{path}: dataset {short[0]!r} holds {lengths[short[0]]} rows, the status "
                                    f"says {count} were written")
            meta = DriveLogMeta(str(f.attrs["scenario_id"]), int(f.attrs["seed"]), str(f.attrs["pedestrian_id"]),
                                str(f.attrs["follower_id"]), float(f.attrs["control_rate_hz"]),
                                tuple(json.loads(f.attrs["other_ids"])) if others else ())
            camera = StereoCamera(**json.loads(f.attrs["camera"]))
            renderer = json.loads(f.attrs["renderer"])
            renderer["haze_rgb"] = tuple(renderer["haze_rgb"])
            settings = RenderSettings(**renderer)
            optional = [VISIBLE_FRACTION] if version >= 2 and VISIBLE_FRACTION in f else []
            if optional and f[VISIBLE_FRACTION].shape[0] < count:
                raise DriveLogError(f"{path}: dataset {VISIBLE_FRACTION!r} holds {f[VISIBLE_FRACTION].shape[0]} "
                                    f"rows, the status says {count} were written")
            series = {name: f[name][:count] for name in (*_SERIES, *others, *optional)}
            if not others:  # a schema-1 log: the leader alone
                series["others_pose"] = np.zeros((count, 0, 3))
                series["others_present"] = np.zeros((count, 0), dtype=bool)
            images = f["frames"][:count] if frames else np.empty((0, *f["frames"].shape[1:]), np.uint8)
        except DriveLogError:
            raise
        except (KeyError, ValueError, TypeError, OSError, json.JSONDecodeError) as err:
            raise DriveLogError(f"{path}: corrupted drive log ({type(err).__name__}: {err})") from None
    return DriveLog(path, bool(complete), meta, camera, settings, images, series)


def log_info(path: str | Path) -> dict[str, Any]:
    """Frame count, completeness and metadata of a log without loading its frames."""
    log = read_drive_log(path, frames=False)
    return {"frames": len(log.steering), "complete": log.complete, "visible": int(log.pedestrian_visible.sum()),
            **dataclasses.asdict(log.meta)}
