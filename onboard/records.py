"""The onboard runtime's records: one frozen dataclass per MCAP channel and zenoh key.

Everything that crosses a file or a network boundary is one of these
(cereal's lesson: the message type is the schema).  From each class come
its MCAP topic and JSON Schema (``additionalProperties: false``, every field
required), its zenoh key (for those a laptop watches), the Foxglove channel
of the live view, and the reader of ``ftl import-onboard``
(:meth:`Record.from_json` refuses a message with a missing, unknown or
mistyped field).  A log's ``/meta`` record carries :data:`SCHEMA_VERSION`;
logs written before it existed (version 1: the same fields, no version) and
version-2 logs (``/link`` without the board's applied pulses, its sequence
number and the link's resync, reset and arm counts, which read as -1 or 0)
and version-3 logs (written before the board reported its encoder: ``/link``
reads ``odo_edges`` and ``odo_period_us`` as -1, ``/observation`` reads its
odometry as the ``source``'s and ``distance_m`` as NaN) are read, and a log
of any other version is refused, naming it.  Each record class lists the
fields a version added (``ADDED``) with the value older logs read as.
"""

from __future__ import annotations

import dataclasses
import types
import typing
from dataclasses import dataclass
from typing import Any, ClassVar, TypeVar

from vehicle_model.errors import DataFileError
from vehicle_model.pedestrian import PedestrianState
from vehicle_model.sensors import VehicleTruth

#: Version of the records' layout, written into every log's ``/meta`` record.
SCHEMA_VERSION = 4
#: Versions :func:`check_version` reads (1: logs written before the version was recorded).
READABLE_VERSIONS = (1, 2, 3, 4)
RecordT = TypeVar("RecordT", bound="Record")


@dataclass(frozen=True)
class Record:
    """What every record carries: the loop's tick and the run's time.

    Attributes
    ----------
    tick
        The control tick the record belongs to.
    t_s
        Seconds since the loop started.
    """

    TOPIC: ClassVar[str] = ""
    TITLE: ClassVar[str] = ""
    #: The zenoh key below ``ftl/<car>/`` a laptop watches (None: log only); ``{field}`` is filled in.
    ZENOH_KEY: ClassVar[str | None] = None
    #: Fields each schema version added, with the value a log of an older version reads them as.
    ADDED: ClassVar[dict[int, dict[str, Any]]] = {}
    #: An event (never dropped by a loaded log, :mod:`onboard.log_queue`) rather than a per-tick record.
    EVENT: ClassVar[bool] = False

    tick: int
    t_s: float

    def to_json(self) -> dict[str, Any]:
        """The record as a JSON-ready dict (nested dataclasses as objects)."""
        return dataclasses.asdict(self)

    def zenoh_key(self, car: str) -> str | None:
        """The full zenoh key of this record for car ``car``, or None if it is not published."""
        if self.ZENOH_KEY is None:
            return None
        return f"ftl/{car}/" + self.ZENOH_KEY.format(**self.to_json())

    @classmethod
    def json_schema(cls) -> dict[str, Any]:
        """The JSON Schema of this record's messages."""
        return {"title": cls.TITLE, **_object_schema(cls)}

    @classmethod
    def from_json(cls: type[RecordT], message: Any) -> RecordT:
        """The record a message holds.

        Raises
        ------
        DataFileError
            If a field is missing, unknown or of the wrong type (named, with the topic).
        """
        return _build(cls, message, cls.TOPIC)


def _json_type(hint: Any) -> dict[str, Any]:
    if hint is bool:
        return {"type": "boolean"}
    if hint is int:
        return {"type": "integer"}
    if hint is float:
        return {"type": "number"}
    if hint is str:
        return {"type": "string"}
    if dataclasses.is_dataclass(hint):
        return _object_schema(hint)
    args = typing.get_args(hint)
    if typing.get_origin(hint) in (typing.Union, types.UnionType) and type(None) in args:
        (inner,) = [a for a in args if a is not type(None)]
        return {"anyOf": [_json_type(inner), {"type": "null"}]}
    if typing.get_origin(hint) is tuple and len(args) == 2 and args[1] is Ellipsis:
        return {"type": "array", "items": _json_type(args[0])}
    raise TypeError(f"no JSON type for {hint!r}")


def _object_schema(cls: Any) -> dict[str, Any]:
    hints = typing.get_type_hints(cls)
    names = [f.name for f in dataclasses.fields(cls)]
    return {"type": "object", "properties": {n: _json_type(hints[n]) for n in names}, "required": names,
            "additionalProperties": False}


def _value(hint: Any, value: Any, where: str) -> Any:
    if dataclasses.is_dataclass(hint):
        return _build(hint, value, where)
    if typing.get_origin(hint) is tuple:
        if not isinstance(value, list):
            raise DataFileError(f"{where}: expected a list, got {value!r}")
        return tuple(_value(typing.get_args(hint)[0], v, f"{where}[{i}]") for i, v in enumerate(value))
    args = typing.get_args(hint)
    if typing.get_origin(hint) in (typing.Union, types.UnionType) and type(None) in args:
        if value is None:
            return None
        (hint,) = [a for a in args if a is not type(None)]
    ok = (isinstance(value, bool) if hint is bool else
          isinstance(value, int) and not isinstance(value, bool) if hint is int else
          isinstance(value, (int, float)) and not isinstance(value, bool) if hint is float else
          isinstance(value, str))
    if not ok:
        raise DataFileError(f"{where}: expected {hint.__name__}, got {value!r}")
    return float(value) if hint is float else value


def _build(cls: Any, message: Any, where: str) -> Any:
    if not isinstance(message, dict):
        raise DataFileError(f"{where}: expected an object, got {type(message).__name__}")
    hints = typing.get_type_hints(cls)
    names = {f.name for f in dataclasses.fields(cls)}
    unknown, missing = sorted(set(message) - names), sorted(names - set(message))
    if unknown or missing:
        raise DataFileError(f"{where}: " + "; ".join(
            part for part in (f"unknown field(s) {unknown}" if unknown else "",
                              f"missing field(s) {missing}" if missing else "") if part))
    return cls(**{n: _value(hints[n], message[n], f"{where}.{n}") for n in names})


@dataclass(frozen=True)
class ObservationRecord(Record):
    """A summary of the observation the tick gave the follower (frames are not logged).

    ``odometry`` says where its speed and yaw rate came from: ``encoder`` (the
    board's wheel encoder, :mod:`onboard.odometry`) or ``source`` (the camera
    source's: the simulated car's sensors, a replay, zero from a real camera);
    ``distance_m`` is the encoder's distance since the run started (NaN
    without one).
    """

    TOPIC: ClassVar[str] = "/observation"
    TITLE: ClassVar[str] = "observation summary"
    ADDED: ClassVar[dict[int, dict[str, Any]]] = {4: {"odometry": "source", "distance_m": float("nan")}}
    car_step: int
    sim_t_s: float
    speed_mps: float
    yaw_rate_radps: float
    detected: bool
    range_m: float
    bearing_rad: float
    frame: bool
    odometry: str
    distance_m: float


@dataclass(frozen=True)
class TruthRecord(Record):
    """Ground truth of the simulated car (a real car has none): the car, the leader and every other person."""

    TOPIC: ClassVar[str] = "/truth"
    TITLE: ClassVar[str] = "ground truth of the simulated car"
    ADDED: ClassVar[dict[int, dict[str, Any]]] = {4: {"others": []}}
    vehicle: VehicleTruth
    pedestrian: PedestrianState
    others: tuple[PedestrianState, ...] = ()


@dataclass(frozen=True)
class FollowerCommandRecord(Record):
    """The active follower's own command, before the mux; ``age_ticks`` since its observation."""

    TOPIC: ClassVar[str] = "/follower/command"
    TITLE: ClassVar[str] = "the active follower's command"
    follower: str
    steering: float
    throttle: float
    emergency_stop: bool
    mode: str
    compute_s: float
    age_ticks: int


@dataclass(frozen=True)
class CommandRecord(Record):
    """The command after the mux and the slew limiter, and the pulses (us) and flags sent to the board."""

    TOPIC: ClassVar[str] = "/command"
    TITLE: ClassVar[str] = "the command after the mux and the slew limiter"
    ZENOH_KEY: ClassVar[str | None] = "cmd"
    source: str
    steering: float
    throttle: float
    emergency_stop: bool
    steering_us: int
    throttle_us: int
    flags: int


@dataclass(frozen=True)
class ModeRecord(Record):
    """The runtime's mode, the active follower and its own mode (zenoh: the car's ``state``)."""

    TOPIC: ClassVar[str] = "/mode"
    TITLE: ClassVar[str] = "runtime mode and active follower"
    ZENOH_KEY: ClassVar[str | None] = "state"
    mode: str
    follower: str
    follower_mode: str


@dataclass(frozen=True)
class TimingRecord(Record):
    """Stage times of the tick, s."""

    TOPIC: ClassVar[str] = "/timing"
    TITLE: ClassVar[str] = "stage times of the tick, s"
    sense_s: float
    act_s: float
    mux_s: float
    send_s: float
    jitter_s: float
    frame_to_link_s: float


@dataclass(frozen=True)
class LinkRecord(Record):
    """The serial link's counters and what the board last reported it applies.

    ``seq_sent`` is the sequence number of this tick's command and ``board_seq``
    the last one the board applied (-1: no telemetry yet), with the pulses it
    puts out (us), so a log shows whether what the board applied is what was
    sent; ``resyncs``, ``board_resets`` and ``arm_failures`` count SYNCs after
    the first, READYs the board sent unasked and arm requests telemetry did not
    confirm; ``odo_edges`` and ``odo_period_us`` are the board's encoder count
    and last edge period (-1: no telemetry yet).
    """

    TOPIC: ClassVar[str] = "/link"
    TITLE: ClassVar[str] = "link statistics"
    ADDED: ClassVar[dict[int, dict[str, Any]]] = {
        3: {"board_seq": -1, "seq_sent": -1, "applied_steering_us": -1, "applied_throttle_us": -1, "resyncs": 0,
            "board_resets": 0, "arm_failures": 0},
        4: {"odo_edges": -1, "odo_period_us": -1}}
    frames_sent: int
    frames_received: int
    frames_rejected: int
    board_frames_ok: int
    board_frames_rejected: int
    board_ms_since_valid: int
    board_state: str
    board_seq: int
    seq_sent: int
    applied_steering_us: int
    applied_throttle_us: int
    resyncs: int
    board_resets: int
    arm_failures: int
    odo_edges: int
    odo_period_us: int


@dataclass(frozen=True)
class ShadowRecord(Record):
    """A shadow follower's command (logged, not sent)."""

    TOPIC: ClassVar[str] = "/shadow"
    TITLE: ClassVar[str] = "a shadow follower's command (logged, not sent)"
    ZENOH_KEY: ClassVar[str | None] = "follower/{follower}/shadow"
    follower: str
    steering: float
    throttle: float
    mode: str


@dataclass(frozen=True)
class SwapEvent(Record):
    """A swap: ``requested``, ``refused`` (with the reason) or ``handed-over``."""

    TOPIC: ClassVar[str] = "/events/swap"
    TITLE: ClassVar[str] = "a swap: requested, refused or handed over"
    EVENT: ClassVar[bool] = True
    ZENOH_KEY: ClassVar[str | None] = "events/swap"
    event: str
    to: str
    reason: str


@dataclass(frozen=True)
class WatchdogEvent(Record):
    """A watchdog trip: which follower, why, and what drives now."""

    TOPIC: ClassVar[str] = "/events/watchdog"
    TITLE: ClassVar[str] = "a watchdog trip"
    EVENT: ClassVar[bool] = True
    ZENOH_KEY: ClassVar[str | None] = "events/watchdog"
    follower: str
    cause: str
    fallback: str


@dataclass(frozen=True)
class SafetyEvent(Record):
    """The safety filter under the follower overruled it (``limit``: throttle cut, ``brake``), or is ``off``.

    ``reason``: ``ttc``, ``cannot-stop``, ``ghost`` (a person lost from view close ahead), ``stale`` or
    ``dead`` (the filter's own perception failed: it brakes), ``off`` (``--safety none``).
    """

    TOPIC: ClassVar[str] = "/events/safety"
    TITLE: ClassVar[str] = "the safety filter overruled the follower"
    EVENT: ClassVar[bool] = True
    ZENOH_KEY: ClassVar[str | None] = "events/safety"
    action: str
    reason: str
    cause: str
    ttc_s: float
    forward_m: float


@dataclass(frozen=True)
class EstopEvent(Record):
    """The e-stop latched (with its cause) or released."""

    TOPIC: ClassVar[str] = "/events/estop"
    TITLE: ClassVar[str] = "the e-stop latched or released"
    EVENT: ClassVar[bool] = True
    ZENOH_KEY: ClassVar[str | None] = "events/estop"
    event: str
    cause: str


@dataclass(frozen=True)
class MetaRecord(Record):
    """What ran: the car, the loop's rate, the seed, the first follower's gap (m), the scenario, the safety filter."""

    TOPIC: ClassVar[str] = "/meta"
    ADDED: ClassVar[dict[int, dict[str, Any]]] = {4: {"safety": "none"}}
    TITLE: ClassVar[str] = "what ran"
    EVENT: ClassVar[bool] = True
    car: str
    rate_hz: float
    seed: int
    target_gap_m: float
    scenario: str
    schema_version: int = SCHEMA_VERSION
    safety: str = "none"


@dataclass(frozen=True)
class ScenePerson:
    """A person in the scene, in the camera mount's frame (m); ``role``: ``leader``, ``other`` or ``detected``."""

    forward_m: float
    left_m: float
    role: str


@dataclass(frozen=True)
class CameraFrameRecord(Record):
    """The left eye of the tick's stereo frame, compressed (``jpeg`` or ``png``); foxglove.CompressedImage."""

    TOPIC: ClassVar[str] = "/camera/left"
    TITLE: ClassVar[str] = "foxglove.CompressedImage"
    data: bytes
    format: str


@dataclass(frozen=True)
class SceneRecord(Record):
    """The car, every person and the follower's leader track (``(forward, left)``, m; mount frame); SceneUpdate."""

    TOPIC: ClassVar[str] = "/scene"
    TITLE: ClassVar[str] = "foxglove.SceneUpdate"
    people: tuple[ScenePerson, ...]
    track: tuple[tuple[float, float], ...]


#: Every record type logged as JSON, by its MCAP topic.
RECORDS: dict[str, type[Record]] = {cls.TOPIC: cls for cls in (
    ObservationRecord, TruthRecord, FollowerCommandRecord, CommandRecord, ModeRecord, TimingRecord, LinkRecord,
    ShadowRecord, SwapEvent, WatchdogEvent, EstopEvent, SafetyEvent, MetaRecord)}
#: The records logged and served in Foxglove's well-known schemas (protobuf; :mod:`onboard.scene` converts them),
#: by topic, with the schema version that added them.
FOXGLOVE_RECORDS: dict[str, type[Record]] = {cls.TOPIC: cls for cls in (CameraFrameRecord, SceneRecord)}
FOXGLOVE_ADDED_IN = {CameraFrameRecord.TOPIC: 4, SceneRecord.TOPIC: 4}


def check_version(meta: dict[str, Any], where: str) -> int:
    """The layout version of a log whose ``/meta`` message is ``meta``.

    Raises
    ------
    DataFileError
        If the version is not one this reader knows.
    """
    version = meta.get("schema_version", 1) if isinstance(meta, dict) else None
    if version not in READABLE_VERSIONS:
        raise DataFileError(f"{where}: run log schema version {version!r}; this version of ftl reads "
                            f"{', '.join(map(str, READABLE_VERSIONS))}")
    return int(version)


def parse(topic: str, message: dict[str, Any], version: int, where: str) -> Record:
    """The record of one logged ``message`` on ``topic`` (older versions gain what they lack, as documented)."""
    if topic not in RECORDS:
        raise DataFileError(f"{where}: unknown topic {topic!r}")
    if version == 1 and topic == MetaRecord.TOPIC:
        message = {"scenario": "", **message, "schema_version": 1}
    record = RECORDS[topic]
    if isinstance(message, dict):
        for added_in, fields in record.ADDED.items():
            if version < added_in:
                message = {**fields, **message}
    return record.from_json(message)

