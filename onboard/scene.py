"""The live view's picture: the camera's frame and a 3D scene, as Foxglove's well-known schemas.

Two records (:class:`~onboard.records.CameraFrameRecord`,
:class:`~onboard.records.SceneRecord`) are the one exception to the
dataclass-derived JSON schemas of :mod:`onboard.records`: Foxglove draws an image only from
``foxglove.CompressedImage`` and a 3D scene only from ``foxglove.SceneUpdate``,
so they are logged and served in those (protobuf, foxglove-sdk's own
definitions) and read back into these dataclasses by :func:`decode`.  Both
still sit in the record registry (:data:`onboard.records.FOXGLOVE_RECORDS`)
with the schema version that added them.  In the MCAP log each message's
``sequence`` is its tick and its ``publish_time`` the run's time in ns.

The scene is drawn in the camera mount's frame (``camera``: x forward, y
left, m): the car's body behind the mount, every person (from the simulated
car's ground truth where there is one, else from the detector's detections:
then who the leader is is not known), and the follower's track of the leader
where it keeps one.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from onboard.records import CameraFrameRecord, Record, ScenePerson, SceneRecord
from vehicle_model.camera import StereoCamera
from vehicle_model.errors import DataFileError
from vehicle_model.extras import optional_imports
from vehicle_model.sensors import Observation

FRAME_ID = "camera"
#: The car's body as drawn: length, width, height (m) and its centre behind the camera mount (m).
CAR_SIZE_M = (0.8, 0.45, 0.3)
CAR_CENTRE_BEHIND_M = 0.45
PERSON_HEIGHT_M, PERSON_RADIUS_M = 1.7, 0.25
LEADER_RGBA = (0.1, 0.8, 0.2, 1.0)
OTHER_RGBA = (0.6, 0.6, 0.6, 1.0)
UNKNOWN_RGBA = (0.95, 0.6, 0.1, 1.0)
TRACK_RGBA = (0.2, 0.4, 1.0, 1.0)


def compress_left_eye(frame: np.ndarray, quality: int = 85) -> bytes:
    """The left eye of a ``(6, H, W)`` uint8 stereo frame as JPEG bytes."""
    with optional_imports(__name__):
        import cv2

    left = np.ascontiguousarray(np.transpose(frame[:3], (1, 2, 0))[:, :, ::-1])  # RGB CHW -> BGR HWC
    ok, data = cv2.imencode(".jpg", left, [int(cv2.IMWRITE_JPEG_QUALITY), quality])
    if not ok:
        raise ValueError("OpenCV could not encode the frame as JPEG")
    return bytes(data)


def frame_png(record: CameraFrameRecord) -> bytes:
    """A logged camera frame as PNG bytes (decoded from its JPEG or PNG).

    Raises
    ------
    DataFileError
        If the frame's bytes do not decode as an image.
    """
    with optional_imports(__name__):
        import cv2

    image = cv2.imdecode(np.frombuffer(record.data, np.uint8), cv2.IMREAD_COLOR)
    if image is None:
        raise DataFileError(f"{record.TOPIC}: tick {record.tick}'s frame does not decode as {record.format}")
    ok, data = cv2.imencode(".png", image)
    if not ok:
        raise DataFileError(f"{record.TOPIC}: tick {record.tick}'s frame does not encode as PNG")
    return bytes(data)


def people_of(obs: Observation, camera: StereoCamera | None = None) -> tuple[ScenePerson, ...]:
    """Every person of an observation in the mount frame: ground truth where there is some, else detections."""
    camera = camera or StereoCamera()
    if obs.truth is not None:
        v = obs.truth.vehicle
        people = [(obs.truth.pedestrian, "leader")] + [(p, "other") for p in obs.truth.others]
        placed = [(camera.relative(v.x, v.y, v.yaw, p.x, p.y), role) for p, role in people if p.present]
        return tuple(ScenePerson(float(forward), float(left), role) for (forward, left), role in placed)
    return tuple(ScenePerson(d.range_m * math.cos(d.bearing_rad), d.range_m * math.sin(d.bearing_rad), "detected")
                 for d in obs.detections)  # (an observation's detections hold its nearest one too)


def scene_of(tick: int, t_s: float, obs: Observation, track: tuple[tuple[float, float], ...] = ()) -> SceneRecord:
    """The scene record of one observation and the follower's track."""
    return SceneRecord(tick=tick, t_s=t_s, people=people_of(obs), track=track)


def _stamp(ns: int) -> Any:
    import foxglove.messages as fm

    return fm.Timestamp(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)


def _pose(x: float, y: float, z: float) -> Any:
    import foxglove.messages as fm

    return fm.Pose(position=fm.Vector3(x=x, y=y, z=z), orientation=fm.Quaternion(x=0.0, y=0.0, z=0.0, w=1.0))


def _color(rgba: tuple[float, float, float, float]) -> Any:
    import foxglove.messages as fm

    return fm.Color(r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3])


def to_foxglove(record: CameraFrameRecord | SceneRecord, wall_ns: int | None = None) -> Any:
    """The foxglove-sdk message of a record, stamped ``wall_ns`` (default: now)."""
    with optional_imports(__name__):
        import foxglove.messages as fm

    stamp = _stamp(time.time_ns() if wall_ns is None else wall_ns)
    if isinstance(record, CameraFrameRecord):
        return fm.CompressedImage(timestamp=stamp, frame_id=FRAME_ID, data=record.data, format=record.format)
    length, width, height = CAR_SIZE_M
    entities = [fm.SceneEntity(timestamp=stamp, frame_id=FRAME_ID, id="car", cubes=[fm.CubePrimitive(
        pose=_pose(-CAR_CENTRE_BEHIND_M, 0.0, height / 2), size=fm.Vector3(x=length, y=width, z=height),
        color=_color((0.2, 0.2, 0.25, 1.0)))])]
    rgba = {"leader": LEADER_RGBA, "other": OTHER_RGBA, "detected": UNKNOWN_RGBA}
    for i, person in enumerate(record.people):
        entities.append(fm.SceneEntity(
            timestamp=stamp, frame_id=FRAME_ID, id=f"person-{i}",
            metadata=[fm.KeyValuePair(key="role", value=person.role)],
            cylinders=[fm.CylinderPrimitive(pose=_pose(person.forward_m, person.left_m, PERSON_HEIGHT_M / 2),
                                            size=fm.Vector3(x=2 * PERSON_RADIUS_M, y=2 * PERSON_RADIUS_M,
                                                            z=PERSON_HEIGHT_M),
                                            bottom_scale=1.0, top_scale=1.0, color=_color(rgba[person.role]))]))
    if record.track:
        entities.append(fm.SceneEntity(timestamp=stamp, frame_id=FRAME_ID, id="track", lines=[fm.LinePrimitive(
            type=fm.LinePrimitiveLineType.LineStrip, pose=_pose(0.0, 0.0, 0.05), thickness=0.05,
            scale_invariant=False, points=[fm.Point3(x=x, y=y, z=0.0) for x, y in record.track],
            color=_color(TRACK_RGBA))]))
    # every tick replaces the whole scene: people who left it disappear
    return fm.SceneUpdate(deletions=[fm.SceneEntityDeletion(timestamp=stamp, type=fm.SceneEntityDeletionType.All)],
                          entities=entities)


def schema_of(record_type: type[Record]) -> Any:
    """The foxglove-sdk schema (name, encoding, data) of a record type's channel."""
    with optional_imports(__name__):
        import foxglove.messages as fm

    return (fm.CompressedImage if record_type is CameraFrameRecord else fm.SceneUpdate).get_schema()


def decode(record_type: type[Record], message: Any, tick: int, t_s: float) -> CameraFrameRecord | SceneRecord:
    """The record of a decoded protobuf message (mcap-protobuf-support's) of its channel.

    Raises
    ------
    DataFileError
        If the message is not one this module writes (the entity that is missing is named).
    """
    if record_type is CameraFrameRecord:
        return CameraFrameRecord(tick=tick, t_s=t_s, data=bytes(message.data), format=str(message.format))
    people: list[tuple[int, ScenePerson]] = []
    track: tuple[tuple[float, float], ...] = ()
    car = False
    for entity in message.entities:
        if entity.id == "car":
            car = True
        elif entity.id.startswith("person-"):
            role = next((kv.value for kv in entity.metadata if kv.key == "role"), "")
            (cylinder,) = entity.cylinders
            people.append((int(entity.id.split("-", 1)[1]),
                           ScenePerson(cylinder.pose.position.x, cylinder.pose.position.y, role)))
        elif entity.id == "track":
            (line,) = entity.lines
            track = tuple((p.x, p.y) for p in line.points)
    if not car:
        raise DataFileError(f"{SceneRecord.TOPIC}: a scene without the car entity")
    return SceneRecord(tick=tick, t_s=t_s, people=tuple(p for _, p in sorted(people)), track=track)
