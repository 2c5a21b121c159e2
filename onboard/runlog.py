"""The onboard run's log: every tick into MCAP files with JSON-Schema channels, and back.

One channel per kind of record (:data:`CHANNELS`), each message a JSON
object carrying its ``tick``.  Chunks are closed every ``flush_s`` (1 s) and
the file is rotated every ``rotate_s`` (``RUN.mcap``, ``RUN.1.mcap``, ...),
so a crash loses at most about a second and a long drive is never one huge
file.  Foxglove opens the files as they are; :func:`read_run` reads a run's
segments back (a segment cut short by a crash up to its last whole chunk).
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any, Iterator

from vehicle_model.errors import DataFileError
from vehicle_model.extras import optional_imports

_NUMBER = {"type": "number"}
_STRING = {"type": "string"}
_INTEGER = {"type": "integer"}


def _schema(title: str, **properties: Any) -> dict[str, Any]:
    return {"title": title, "type": "object", "properties": {"tick": _INTEGER, "t_s": _NUMBER, **properties}}


#: Topic -> JSON Schema of its messages.
CHANNELS: dict[str, dict[str, Any]] = {
    "/observation": _schema("observation summary", car_step=_INTEGER, sim_t_s=_NUMBER, speed_mps=_NUMBER,
                            yaw_rate_radps=_NUMBER, detected={"type": "boolean"}, range_m=_NUMBER,
                            bearing_rad=_NUMBER, frame={"type": "boolean"}),
    "/truth": _schema("ground truth of the simulated car", vehicle={"type": "object"}, pedestrian={"type": "object"}),
    "/follower/command": _schema("the active follower's command", follower=_STRING, steering=_NUMBER,
                                 throttle=_NUMBER, emergency_stop={"type": "boolean"}, mode=_STRING,
                                 compute_s=_NUMBER, age_ticks=_INTEGER),
    "/command": _schema("the command after the mux and the slew limiter", source=_STRING, steering=_NUMBER,
                        throttle=_NUMBER, emergency_stop={"type": "boolean"}, steering_us=_INTEGER,
                        throttle_us=_INTEGER, flags=_INTEGER),
    "/mode": _schema("runtime mode and active follower", mode=_STRING, follower=_STRING, follower_mode=_STRING),
    "/timing": _schema("stage times of the tick, s", sense_s=_NUMBER, act_s=_NUMBER, mux_s=_NUMBER,
                       send_s=_NUMBER, jitter_s=_NUMBER, frame_to_link_s=_NUMBER),
    "/link": _schema("link statistics", frames_sent=_INTEGER, frames_received=_INTEGER,
                     frames_rejected=_INTEGER, board_frames_ok=_INTEGER, board_frames_rejected=_INTEGER,
                     board_ms_since_valid=_INTEGER, board_state=_STRING),
    "/shadow": _schema("a shadow follower's command (logged, not sent)", follower=_STRING, steering=_NUMBER,
                       throttle=_NUMBER, mode=_STRING),
    "/events/swap": _schema("a swap: requested, refused or handed over", event=_STRING, to=_STRING,
                            reason=_STRING),
    "/events/watchdog": _schema("a watchdog trip", follower=_STRING, cause=_STRING, fallback=_STRING),
    "/meta": _schema("what ran", scenario=_STRING, seed=_INTEGER, car=_STRING, rate_hz=_NUMBER),
}


def segment_path(path: Path, index: int) -> Path:
    """The ``index``-th file of a run logged to ``path`` (0: ``path`` itself)."""
    return path if index == 0 else path.with_name(f"{path.stem}.{index}{path.suffix}")


class RunLog:
    """Writes a run's MCAP segments.

    Parameters
    ----------
    path
        The run's first file; it must not exist (an earlier run is never overwritten).
    flush_s, rotate_s
        Seconds between closed chunks, and between segments.
    """

    def __init__(self, path: str | Path, flush_s: float = 1.0, rotate_s: float = 60.0) -> None:
        self.path = Path(path)
        if self.path.exists():
            raise DataFileError(f"{self.path}: exists; choose another --log (a run log is never overwritten)")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.flush_s, self.rotate_s = flush_s, rotate_s
        self.segment = -1
        self.listeners: list[Any] = []
        self._open_next()

    def _open_next(self) -> None:
        with optional_imports(__name__):
            from mcap.writer import Writer

        self.segment += 1
        self._stream = open(segment_path(self.path, self.segment), "wb")
        self._writer = Writer(self._stream, chunk_size=64 * 1024)
        self._writer.start(profile="", library="follow-the-leader onboard")
        self._channels = {}
        for topic, schema in CHANNELS.items():
            schema_id = self._writer.register_schema(schema["title"], "jsonschema", json.dumps(schema).encode())
            self._channels[topic] = self._writer.register_channel(topic, "json", schema_id)
        now = time.monotonic()
        self._opened, self._flushed = now, now

    def write(self, topic: str, message: dict[str, Any]) -> None:
        """Log one message on ``topic``."""
        stamp = time.time_ns()
        data = json.dumps(message, allow_nan=True).encode()
        self._writer.add_message(self._channels[topic], stamp, data, stamp)
        for listener in self.listeners:
            listener(topic, message)

    def end_tick(self) -> None:
        """Close the chunk every ``flush_s`` and the segment every ``rotate_s``."""
        now = time.monotonic()
        if now - self._opened >= self.rotate_s:
            self._close_segment()
            self._open_next()
        elif now - self._flushed >= self.flush_s:
            self._writer.flush()
            self._flushed = now

    def _close_segment(self) -> None:
        self._writer.finish()
        self._stream.close()

    def close(self) -> None:
        """Finish the current segment."""
        self._close_segment()


def _segment_messages(path: Path) -> Iterator[tuple[str, dict[str, Any]]]:
    with optional_imports(__name__):
        from mcap.exceptions import McapError
        from mcap.records import Channel, Message
        from mcap.stream_reader import StreamReader

    topics: dict[int, str] = {}
    with open(path, "rb") as stream:
        try:
            # record by record, front to back: a crashed segment has no summary to seek with
            for record in StreamReader(stream, skip_magic=False).records:
                if isinstance(record, Channel):
                    topics[record.id] = record.topic
                elif isinstance(record, Message):
                    yield topics[record.channel_id], json.loads(record.data)
        except (McapError, EOFError, ValueError, KeyError, OSError):
            return  # a segment cut short by a crash: everything up to its last whole chunk


def read_run(path: str | Path) -> dict[str, list[dict[str, Any]]]:
    """Every message of a run (all its segments), by topic, in the order written.

    Raises
    ------
    DataFileError
        If ``path`` does not exist or is not an MCAP file.
    """
    path = Path(path)
    if not path.exists():
        raise DataFileError(f"{path}: no such run log")
    with open(path, "rb") as stream:
        if stream.read(8) != b"\x89MCAP0\r\n":
            raise DataFileError(f"{path}: not an MCAP file")
    topics: dict[str, list[dict[str, Any]]] = {topic: [] for topic in CHANNELS}
    index = 0
    while segment_path(path, index).exists():
        for topic, message in _segment_messages(segment_path(path, index)):
            topics.setdefault(topic, []).append(message)
        index += 1
    return topics
