"""Car <-> laptop over eclipse-zenoh (the transport of ROS 2's rmw_zenoh).

Key expressions, for a car named ``<car>``:

* ``ftl/<car>/alive``: the car's liveliness token (a client checks it first);
* ``ftl/<car>/state``, ``ftl/<car>/cmd``, ``ftl/<car>/follower/<id>/shadow``,
  ``ftl/<car>/events/swap``, ``ftl/<car>/events/watchdog``: published each
  tick or event (JSON);
* ``ftl/<car>/ctl/swap``, ``ftl/<car>/ctl/estop``, ``ftl/<car>/ctl/status``,
  ``ftl/<car>/ctl/operator`` (a teleop client's ``claim`` or ``leave``):
  queryables answering JSON ``{"ok": ..., ...}``; the loop serves them at its
  next tick boundary;
* ``ftl/<car>/heartbeat`` (the operator's deadman, from the first one on;
  ``{"client": ...}``) and ``ftl/<car>/teleop`` (``{"steering": ...,
  "throttle": ..., "client": ...}``); while a client holds the claim, only
  its messages count.

Zenoh's own session lease (10 s) is far too slow for a deadman, so the
heartbeat is the application's: lost for ``deadman_s`` -> e-stop.
Multicast scouting is off; peers meet on the endpoint given (loopback by
default).
"""

from __future__ import annotations

import json
import math
import threading
import time
from typing import Any

from onboard.records import Record
from vehicle_model.actuators import Command
from vehicle_model.errors import ConfigError, LinkError
from vehicle_model.extras import optional_imports

DEFAULT_ENDPOINT = "tcp/127.0.0.1:7447"
QUERY_TIMEOUT_S = 3.0


def zenoh_config(listen: str | None = None, connect: str | None = None) -> Any:
    """A peer configuration with multicast scouting off, listening on or connecting to one endpoint."""
    with optional_imports(__name__):
        import zenoh

    config = zenoh.Config()
    config.insert_json5("mode", '"peer"')
    config.insert_json5("scouting/multicast/enabled", "false")
    for key, endpoint in (("listen/endpoints", listen), ("connect/endpoints", connect)):
        if endpoint:
            try:
                config.insert_json5(key, json.dumps([endpoint]))
            except Exception:  # zenoh raises its own ZError for a malformed endpoint
                raise ConfigError(f"zenoh endpoint {endpoint!r} is not of the form <protocol>/<address>, "
                                  f"e.g. {DEFAULT_ENDPOINT}") from None
    return config


def _open(config: Any, endpoint: str) -> Any:
    with optional_imports(__name__):
        import zenoh

    try:
        return zenoh.open(config)
    except Exception as err:  # zenoh raises its own ZError
        raise LinkError(f"zenoh: cannot open a session on {endpoint} ({err})") from None


class CarControl:
    """The car's side: serves the runtime's control queries and publishes its records."""

    def __init__(self, onboard: Any, endpoint: str = DEFAULT_ENDPOINT) -> None:
        self.onboard, self.car = onboard, onboard.settings.car
        self.session = _open(zenoh_config(listen=endpoint), endpoint)
        prefix = f"ftl/{self.car}"
        self.token = self.session.liveliness().declare_token(f"{prefix}/alive")
        self._declared = [self.session.declare_queryable(f"{prefix}/ctl/{kind}", self._serving(kind))
                          for kind in ("swap", "estop", "status", "operator")]
        self._declared.append(self.session.declare_subscriber(f"{prefix}/heartbeat", self._on_heartbeat))
        self._declared.append(self.session.declare_subscriber(f"{prefix}/teleop", self._on_teleop))
        self._publishers: dict[str, Any] = {}
        onboard.add_sink(self.publish)

    def _serving(self, kind: str) -> Any:
        def serve(query: Any) -> None:
            try:
                body = json.loads(query.payload.to_bytes()) if query.payload is not None else {}
            except ValueError:
                body = None
            if not isinstance(body, dict):
                reply: dict[str, Any] = {"ok": False, "error": "the request is not a JSON object"}
            else:
                done, answer = threading.Event(), {}

                def answered(result: dict[str, Any]) -> None:
                    answer.update(result)
                    done.set()

                self.onboard.submit_request(kind, body, answered)
                reply = answer if done.wait(QUERY_TIMEOUT_S - 0.5) else {
                    "ok": False, "error": "the car's loop did not answer in time"}
            query.reply(query.key_expr, json.dumps(reply))
        return serve

    @staticmethod
    def _client_of(body: Any) -> str | None:
        client = body.get("client") if isinstance(body, dict) else None
        return client if isinstance(client, str) else None

    def _on_heartbeat(self, sample: Any) -> None:
        try:
            body = json.loads(sample.payload.to_bytes())
        except ValueError:
            body = None  # a bare heartbeat (b"1") names no client
        self.onboard.heartbeat(self._client_of(body))

    def _on_teleop(self, sample: Any) -> None:
        try:
            body = json.loads(sample.payload.to_bytes())
            command = Command(float(body["steering"]), float(body["throttle"]))
        except (ValueError, KeyError, TypeError):
            return  # a malformed teleop message is ignored (the mux then times teleop out)
        if math.isfinite(command.steering) and math.isfinite(command.throttle):
            self.onboard.teleop(command, self._client_of(body))

    def publish(self, record: Record) -> None:
        """Publish one of the runtime's records, if it is one a laptop watches (its ``ZENOH_KEY``)."""
        key = record.zenoh_key(self.car)
        if key is None:
            return
        publisher = self._publishers.get(key)
        if publisher is None:
            publisher = self._publishers[key] = self.session.declare_publisher(key)
        publisher.put(json.dumps(record.to_json()))

    def close(self) -> None:
        """Withdraw the liveliness token and close the session."""
        self.token.undeclare()
        self.session.close()


class ControlClient:
    """The laptop's side of one car (``ftl swap``, ``ftl estop``, ``ftl status``).

    Raises
    ------
    LinkError
        If the car's liveliness token is not seen within ``timeout_s``.
    """

    def __init__(self, car: str = "sim", endpoint: str = DEFAULT_ENDPOINT, timeout_s: float = 2.0) -> None:
        self.car, self.endpoint = car, endpoint
        self.session = _open(zenoh_config(connect=endpoint), endpoint)
        deadline = time.monotonic() + timeout_s
        while not self.alive():
            if time.monotonic() > deadline:
                self.session.close()
                raise LinkError(f"car {car!r} is not reachable at {endpoint} (no liveliness token ftl/{car}/alive)")
            time.sleep(0.05)
        self._heartbeat: Any = None

    def alive(self) -> bool:
        """The car's liveliness token is seen."""
        return any(reply.ok is not None for reply in
                   self.session.liveliness().get(f"ftl/{self.car}/alive", timeout=0.5))

    def call(self, kind: str, body: dict[str, Any] | None = None) -> dict[str, Any]:
        """Ask the car's ``ctl/<kind>`` queryable; its JSON answer.

        Raises
        ------
        LinkError
            If the car does not answer.
        """
        for reply in self.session.get(f"ftl/{self.car}/ctl/{kind}", payload=json.dumps(body or {}),
                                      timeout=QUERY_TIMEOUT_S):
            if reply.ok is not None:
                return json.loads(reply.ok.payload.to_bytes())
        raise LinkError(f"car {self.car!r} did not answer ctl/{kind} within {QUERY_TIMEOUT_S:g} s")

    def heartbeat(self, client: str | None = None) -> None:
        """Send one operator heartbeat (of teleop client ``client``, or naming none)."""
        if self._heartbeat is None:
            self._heartbeat = self.session.declare_publisher(f"ftl/{self.car}/heartbeat")
        self._heartbeat.put(b"1" if client is None else json.dumps({"client": client}))

    def teleop(self, steering: float, throttle: float, client: str | None = None) -> None:
        """Send one teleop command (RC units; of teleop client ``client``, or naming none)."""
        body: dict[str, Any] = {"steering": steering, "throttle": throttle}
        if client is not None:
            body["client"] = client
        self.session.put(f"ftl/{self.car}/teleop", json.dumps(body))

    def close(self) -> None:
        """Close the session."""
        self.session.close()
