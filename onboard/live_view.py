"""The run served live to Foxglove (foxglove-sdk's WebSocket server): the run log's records, the camera, the scene.

Every JSON record of the log is served on a channel of its topic with its
JSON Schema; the camera's frames and the 3D scene on channels of Foxglove's
well-known ``foxglove.CompressedImage`` and ``foxglove.SceneUpdate``
(:mod:`onboard.scene`), so Foxglove's Image and 3D panels draw them.
``docs/foxglove-layout.json`` is a layout of those panels for this stream and
for the MCAP logs.
"""

from __future__ import annotations

import json

from onboard.records import FOXGLOVE_RECORDS, RECORDS, CameraFrameRecord, Record, SceneRecord
from onboard.scene import to_foxglove
from vehicle_model.errors import LinkError
from vehicle_model.extras import optional_imports


class FoxgloveView:
    """A WebSocket server (loopback by default) with one channel per run-log topic."""

    #: The runtime compresses and hands on camera frames when a sink says it takes them.
    wants_images = True

    def __init__(self, host: str = "127.0.0.1", port: int = 8765) -> None:
        with optional_imports(__name__):
            import foxglove
            from foxglove.channels import CompressedImageChannel, SceneUpdateChannel

        try:
            self.server = foxglove.start_server(name="follow-the-leader onboard", host=host, port=port)
        except Exception as err:  # the SDK raises its own error for a busy port
            raise LinkError(f"foxglove: cannot serve on {host}:{port} ({err})") from None
        self.channels = {topic: foxglove.Channel(topic, schema=foxglove.Schema(
            name=cls.TITLE, encoding="jsonschema", data=json.dumps(cls.json_schema()).encode()),
            message_encoding="json") for topic, cls in RECORDS.items()}
        self.image_channel = CompressedImageChannel(CameraFrameRecord.TOPIC)
        self.scene_channel = SceneUpdateChannel(SceneRecord.TOPIC)
        self.port = self.server.port

    def __call__(self, record: Record) -> None:
        """Serve one record on its topic's channel."""
        if record.TOPIC in FOXGLOVE_RECORDS:
            channel = self.image_channel if isinstance(record, CameraFrameRecord) else self.scene_channel
            channel.log(to_foxglove(record))  # type: ignore[arg-type]
            return
        self.channels[record.TOPIC].log(record.to_json())

    def close(self) -> None:
        """Stop serving."""
        self.server.stop()
