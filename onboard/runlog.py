"""The onboard run's log: every tick into MCAP files with JSON-Schema channels, and back.

One channel per kind of record (:data:`onboard.records.RECORDS`: its topic,
its JSON Schema), each message a JSON object carrying its ``tick``; the
file's ``ftl`` metadata record and every ``/meta`` message carry the
records' schema version.  Chunks are closed every ``flush_s`` (1 s) and
the file is rotated every ``rotate_s`` (``RUN.mcap``, ``RUN.1.mcap``, ...),
so a crash loses at most about a second and a long drive is never one huge
file.  The camera's frames and the 3D scene are channels of Foxglove's
well-known schemas (protobuf, :mod:`onboard.scene`; the message's
``sequence`` is its tick, its ``publish_time`` the run's time in ns).
Foxglove opens the files as they are; :func:`read_run` reads a run's
segments back as typed records (a segment cut short by a crash up to its last
whole chunk), refusing a log of a schema version it does not know.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any, Iterator

from onboard.records import FOXGLOVE_RECORDS, RECORDS, SCHEMA_VERSION, MetaRecord, Record, check_version, parse
from onboard.scene import decode, schema_of, to_foxglove
from vehicle_model.errors import DataFileError
from vehicle_model.extras import optional_imports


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
            raise DataFileError(f"{self.path}: exists; choose another path (a run log is never overwritten)")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.flush_s, self.rotate_s = flush_s, rotate_s
        self.segment = -1
        self._open_next()

    def _open_next(self) -> None:
        with optional_imports(__name__):
            from mcap.writer import Writer

        self.segment += 1
        self._stream = open(segment_path(self.path, self.segment), "wb")
        self._writer = Writer(self._stream, chunk_size=64 * 1024)
        self._writer.start(profile="", library="follow-the-leader onboard")
        self._writer.add_metadata("ftl", {"schema_version": str(SCHEMA_VERSION)})
        self._channels = {}
        for topic, cls in RECORDS.items():
            schema = cls.json_schema()
            schema_id = self._writer.register_schema(cls.TITLE, "jsonschema", json.dumps(schema).encode())
            self._channels[topic] = self._writer.register_channel(topic, "json", schema_id)
        for topic, cls in FOXGLOVE_RECORDS.items():
            fox = schema_of(cls)
            schema_id = self._writer.register_schema(fox.name, fox.encoding, fox.data)
            self._channels[topic] = self._writer.register_channel(topic, "protobuf", schema_id)
        now = time.monotonic()
        self._opened, self._flushed = now, now

    def write(self, record: Record) -> None:
        """Log one record on its topic."""
        stamp = time.time_ns()
        if record.TOPIC in FOXGLOVE_RECORDS:
            data = to_foxglove(record, stamp).encode()  # type: ignore[arg-type]
            self._writer.add_message(self._channels[record.TOPIC], stamp, data, int(record.t_s * 1e9),
                                     sequence=record.tick & 0xFFFFFFFF)
            return
        data = json.dumps(record.to_json(), allow_nan=True).encode()
        self._writer.add_message(self._channels[record.TOPIC], stamp, data, stamp)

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


def _segment_messages(path: Path) -> Iterator[tuple[str, Any]]:
    """A segment's messages: JSON ones as dicts, the Foxglove ones as ``(tick, t_s, decoded protobuf)``."""
    with optional_imports(__name__):
        from mcap.exceptions import McapError
        from mcap.records import Channel, Message, Schema
        from mcap.stream_reader import StreamReader
        from mcap_protobuf.decoder import DecoderFactory

    topics: dict[int, str] = {}
    channel_schema: dict[int, int] = {}
    schemas: dict[int, Schema] = {}
    decoders: dict[int, Any] = {}
    factory = DecoderFactory()
    with open(path, "rb") as stream:
        try:
            # record by record, front to back: a crashed segment has no summary to seek with
            for record in StreamReader(stream, skip_magic=False).records:
                if isinstance(record, Schema):
                    schemas[record.id] = record
                elif isinstance(record, Channel):
                    topics[record.id], channel_schema[record.id] = record.topic, record.schema_id
                    if record.message_encoding == "protobuf":
                        decoders[record.id] = factory.decoder_for("protobuf", schemas[record.schema_id])
                elif isinstance(record, Message):
                    decoder = decoders.get(record.channel_id)
                    if decoder is None:
                        yield topics[record.channel_id], json.loads(record.data)
                    else:
                        yield topics[record.channel_id], (record.sequence, record.publish_time / 1e9,
                                                          decoder(record.data))
        except (McapError, EOFError, ValueError, KeyError, OSError):
            return  # a segment cut short by a crash: everything up to its last whole chunk


def read_messages(path: str | Path) -> dict[str, list[Any]]:
    """Every message of a run (all its segments) as logged, by topic, in the order written.

    JSON messages come as dicts; those of the Foxglove channels as ``(tick, t_s, message)`` with the
    protobuf message decoded.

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
    topics: dict[str, list[Any]] = {topic: [] for topic in (*RECORDS, *FOXGLOVE_RECORDS)}
    index = 0
    while segment_path(path, index).exists():
        for topic, message in _segment_messages(segment_path(path, index)):
            topics.setdefault(topic, []).append(message)
        index += 1
    return topics


def read_run(path: str | Path) -> dict[str, list[Record]]:
    """Every record of a run (all its segments), by topic, in the order written.

    Raises
    ------
    DataFileError
        If ``path`` does not exist, is not an MCAP file, is of an unknown schema version, or holds a
        message that is not a valid record of its topic (the topic and field are named).
    """
    messages = read_messages(path)
    meta = messages.get(MetaRecord.TOPIC) or [{}]
    version = check_version(meta[0], str(path))
    return {topic: [decode(FOXGLOVE_RECORDS[topic], m, tick, t_s) for tick, t_s, m in found]
            if topic in FOXGLOVE_RECORDS else [parse(topic, m, version, f"{path}: {topic}") for m in found]
            for topic, found in messages.items()}
