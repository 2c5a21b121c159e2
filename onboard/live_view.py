"""The run served live to Foxglove (foxglove-sdk's WebSocket server), the same records as the MCAP log."""

from __future__ import annotations

import json

from onboard.records import RECORDS, Record
from vehicle_model.errors import LinkError
from vehicle_model.extras import optional_imports


class FoxgloveView:
    """A WebSocket server (loopback by default) with one JSON channel per run-log topic."""

    def __init__(self, host: str = "127.0.0.1", port: int = 8765) -> None:
        with optional_imports(__name__):
            import foxglove

        try:
            self.server = foxglove.start_server(name="follow-the-leader onboard", host=host, port=port)
        except Exception as err:  # the SDK raises its own error for a busy port
            raise LinkError(f"foxglove: cannot serve on {host}:{port} ({err})") from None
        self.channels = {topic: foxglove.Channel(topic, schema=foxglove.Schema(
            name=cls.TITLE, encoding="jsonschema", data=json.dumps(cls.json_schema()).encode()),
            message_encoding="json") for topic, cls in RECORDS.items()}
        self.port = self.server.port

    def __call__(self, record: Record) -> None:
        """Serve one record on its topic's channel."""
        self.channels[record.TOPIC].log(record.to_json())

    def close(self) -> None:
        """Stop serving."""
        self.server.stop()
