"""The live view: foxglove-sdk's WebSocket server really started and spoken to as Foxglove does (foxglove.sdk.v1):
the channels it advertises, and a camera frame and a scene received and decoded with the advertised schemas."""

from __future__ import annotations

import base64
import json
import os
import socket
import struct

import numpy as np
import pytest

from onboard.live_view import FoxgloveView
from onboard.records import CameraFrameRecord, ModeRecord, ScenePerson, SceneRecord
from onboard.scene import compress_left_eye

HANDSHAKE = (b"GET / HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
             b"Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
             b"Sec-WebSocket-Protocol: foxglove.sdk.v1\r\n\r\n")


def read_exact(conn: socket.socket, n: int) -> bytes:
    data = b""
    while len(data) < n:
        chunk = conn.recv(n - len(data))
        assert chunk, "the server closed the connection"
        data += chunk
    return data


def read_frame(conn: socket.socket) -> tuple[int, bytes]:
    """One WebSocket frame from the server (unmasked): its opcode and payload."""
    head = read_exact(conn, 2)
    opcode, length = head[0] & 0x0F, head[1] & 0x7F
    if length == 126:
        length = struct.unpack(">H", read_exact(conn, 2))[0]
    elif length == 127:
        length = struct.unpack(">Q", read_exact(conn, 8))[0]
    return opcode, read_exact(conn, length)


def send_text(conn: socket.socket, text: str) -> None:
    """One masked text frame, as a client must send it."""
    payload, mask = text.encode(), os.urandom(4)
    head = bytes([0x81]) + (bytes([0x80 | len(payload)]) if len(payload) < 126 else
                            bytes([0x80 | 126]) + struct.pack(">H", len(payload)))
    conn.sendall(head + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(payload)))


def test_the_live_view_advertises_foxglove_schemas_and_serves_a_frame_and_a_scene_that_decode():
    from mcap.records import Schema
    from mcap_protobuf.decoder import DecoderFactory

    view = FoxgloveView(port=0)
    try:
        with socket.create_connection(("127.0.0.1", view.port), timeout=5.0) as conn:
            conn.sendall(HANDSHAKE)
            response = b""
            while b"\r\n\r\n" not in response:
                response += conn.recv(1)
            assert response.startswith(b"HTTP/1.1 101")
            channels = {}
            while not {"/camera/left", "/scene", "/mode"} <= set(channels):
                opcode, payload = read_frame(conn)
                if opcode == 1 and json.loads(payload).get("op") == "advertise":
                    channels.update({c["topic"]: c for c in json.loads(payload)["channels"]})
            assert channels["/camera/left"]["schemaName"] == "foxglove.CompressedImage"
            assert channels["/scene"]["schemaName"] == "foxglove.SceneUpdate"
            assert channels["/camera/left"]["encoding"] == "protobuf" and channels["/mode"]["encoding"] == "json"
            send_text(conn, json.dumps({"op": "subscribe", "subscriptions": [
                {"id": i, "channelId": channels[topic]["id"]} for i, topic in enumerate(("/camera/left", "/scene"))]}))
            frame = np.zeros((6, 64, 128), np.uint8)
            frame[0, 20:40, 30:90] = 255  # a red box in the left eye
            sent_people = (ScenePerson(3.0, 0.5, "leader"), ScenePerson(4.0, -1.0, "other"))
            received: dict[int, bytes] = {}
            for _ in range(50):  # the subscription takes effect on the server's time: log until both arrive
                view(ModeRecord(tick=0, t_s=0.0, mode="follow", follower="x", follower_mode="y"))
                view(CameraFrameRecord(tick=1, t_s=0.1, data=compress_left_eye(frame), format="jpeg"))
                view(SceneRecord(tick=1, t_s=0.1, people=sent_people, track=((2.5, 0.4), (2.8, 0.45))))
                conn.settimeout(0.2)
                try:
                    while len(received) < 2:
                        opcode, payload = read_frame(conn)
                        if opcode == 2 and payload[0] == 0x01:  # a message: op, subscription id, time, payload
                            received[struct.unpack("<I", payload[1:5])[0]] = payload[13:]
                except TimeoutError:
                    pass
                if len(received) == 2:
                    break
            assert set(received) == {0, 1}

            def decoder(topic):
                c = channels[topic]
                schema = Schema(id=1, name=c["schemaName"], encoding=c["schemaEncoding"],
                                data=base64.b64decode(c["schema"]))
                return DecoderFactory().decoder_for("protobuf", schema)

            image = decoder("/camera/left")(received[0])
            import cv2

            pixels = cv2.imdecode(np.frombuffer(image.data, np.uint8), cv2.IMREAD_COLOR)
            assert image.format == "jpeg" and pixels.shape == (64, 128, 3)
            assert pixels[30, 60, 2] > 200 and pixels[30, 60, 0] < 60 and pixels[5, 5].max() < 30  # red, BGR
            scene = decoder("/scene")(received[1])
            ids = {e.id for e in scene.entities}
            assert ids == {"car", "person-0", "person-1", "track"}
            person = next(e for e in scene.entities if e.id == "person-0")
            assert (person.cylinders[0].pose.position.x, person.cylinders[0].pose.position.y) == pytest.approx((3, .5))
    finally:
        view.close()


def test_the_shipped_foxglove_layout_names_only_topics_and_fields_the_runtime_writes():
    import dataclasses
    import re
    from pathlib import Path

    from onboard.records import FOXGLOVE_RECORDS, RECORDS

    layout = json.loads((Path(__file__).resolve().parents[2] / "docs" / "onboard" / "foxglove-layout.json").read_text())
    panels = layout["configById"]
    assert panels["Image!camera"]["imageMode"]["imageTopic"] in FOXGLOVE_RECORDS
    assert set(panels["3D!scene"]["topics"]) <= set(FOXGLOVE_RECORDS)
    paths = re.findall(r'"(?:value|topicPath)": "(/[^"]+)"', json.dumps(layout))
    assert len(paths) >= 8
    for path in paths:
        topic, _, field = path.partition(".")
        assert topic in RECORDS, path
        assert not field or field in {f.name for f in dataclasses.fields(RECORDS[topic])}, path

    def leaves(node):
        return [node] if isinstance(node, str) else leaves(node["first"]) + leaves(node["second"])
    assert sorted(leaves(layout["layout"])) == sorted(panels)
