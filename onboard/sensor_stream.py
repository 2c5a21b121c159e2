"""The simulated car's camera stream: one message per camera frame over a Unix socket.

A message is a 4-byte big-endian length and a JSON header (time, odometry,
the nearest detection and every one, the applied pulses and, because the car
is simulated, the true state of the car and of every person), then a
4-byte length and the ``(6, H, W)`` frame's bytes (length 0: no frame).  The
true state is ground truth for the log only; followers see it only if they
declare the privileged truth, as in the simulator.
"""

from __future__ import annotations

import json
import socket
import struct
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from vehicle_model.pedestrian import PedestrianState
from vehicle_model.sensors import Detection, Observation, Odometry, Truth, VehicleTruth

_LENGTH = struct.Struct(">I")


@dataclass(frozen=True)
class SensorMessage:
    """One camera tick of the simulated car.

    Attributes
    ----------
    k
        The car's control step.
    observation
        Everything the car senses (frame included when it renders one).
    applied
        The board over the last step: steering and throttle pulse widths (us), its state and its time
        since the last valid command (ms).
    """

    k: int
    observation: Observation
    applied: tuple[int, int, int, int]


def encode(message: SensorMessage) -> bytes:
    """The bytes of one message."""
    obs = message.observation
    det = obs.detection
    header: dict[str, Any] = {
        "k": message.k, "t_s": obs.t_s, "odometry": [obs.odometry.speed_mps, obs.odometry.yaw_rate_radps],
        "detection": None if det is None else [det.range_m, det.bearing_rad, det.stamp_s],
        "detections": [asdict(d) for d in obs.detections],
        "designated_bearing_rad": obs.designated_bearing_rad,
        "applied": list(message.applied),
        "truth": None if obs.truth is None else {"vehicle": asdict(obs.truth.vehicle),
                                                 "pedestrian": asdict(obs.truth.pedestrian),
                                                 "others": [asdict(p) for p in obs.truth.others]},
        "frame_shape": None if obs.stereo_frame is None else list(obs.stereo_frame.shape),
    }
    head = json.dumps(header).encode()
    frame = b"" if obs.stereo_frame is None else np.ascontiguousarray(obs.stereo_frame, np.uint8).tobytes()
    return _LENGTH.pack(len(head)) + head + _LENGTH.pack(len(frame)) + frame


def decode(head: bytes, frame: bytes) -> SensorMessage:
    """A message from its header and frame bytes."""
    h = json.loads(head)
    det = None if h["detection"] is None else Detection(*h["detection"])
    detections = tuple(Detection(**{**d, "descriptor": None if d["descriptor"] is None else tuple(d["descriptor"])})
                       for d in h["detections"])
    truth = None if h["truth"] is None else Truth(VehicleTruth(**h["truth"]["vehicle"]),
                                                  PedestrianState(**h["truth"]["pedestrian"]),
                                                  tuple(PedestrianState(**p) for p in h["truth"]["others"]))
    image = None
    if h["frame_shape"] is not None:
        image = np.frombuffer(frame, np.uint8).reshape(h["frame_shape"])
    obs = Observation(h["t_s"], Odometry(*h["odometry"]), det, image, truth, detections,
                      h["designated_bearing_rad"])
    return SensorMessage(int(h["k"]), obs, tuple(h["applied"]))


class StreamReceiver:
    """The receiving end: collects bytes from a socket and hands out complete messages."""

    def __init__(self, sock: socket.socket) -> None:
        self.sock = sock
        self.sock.setblocking(False)
        self._buffer = bytearray()
        self.closed = False

    def poll(self) -> list[SensorMessage]:
        """Every message completed since the last poll (none if nothing new)."""
        while True:
            try:
                chunk = self.sock.recv(1 << 20)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:
                self.closed = True
                break
            if not chunk:
                self.closed = True
                break
            self._buffer += chunk
        messages = []
        buf = self._buffer
        while len(buf) >= 4:
            n_head = _LENGTH.unpack_from(buf)[0]
            if len(buf) < 8 + n_head:
                break
            n_frame = _LENGTH.unpack_from(buf, 4 + n_head)[0]
            end = 8 + n_head + n_frame
            if len(buf) < end:
                break
            messages.append(decode(bytes(buf[4:4 + n_head]), bytes(buf[8 + n_head:end])))
            del buf[:end]
        return messages
