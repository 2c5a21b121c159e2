"""Where the onboard loop's observations come from, behind one small interface.

* :class:`SimCameraSource`: the simulated car's camera stream (frames,
  detections, odometry, and ground truth for the log).
* :class:`ZedSource`: a ZED stereo camera as a UVC device through OpenCV;
  its side-by-side image is split and packed into the renderer's
  ``(6, H, W)`` layout by :func:`pack_side_by_side`.
* a recorded HDF5 drive log played back at its rate: :class:`onboard.eval_adapter.ReplaySource`
  (it reads the log with evaluation code).

``poll()`` returns the newest observation that arrived since the last call,
or None; a source never blocks the loop.
"""

from __future__ import annotations

import socket
import time
from pathlib import Path
from typing import Protocol

import numpy as np

from onboard.sensor_stream import SensorMessage, StreamReceiver
from vehicle_model.errors import LinkError
from vehicle_model.extras import optional_imports
from vehicle_model.sensors import Observation, Odometry


class ObservationSource(Protocol):
    """What the loop reads its observations from."""

    @property
    def finished(self) -> bool:
        """No more observations will come (a replay at its end, a closed stream)."""

    def poll(self) -> SensorMessage | None:
        """The newest observation since the last call, or None."""

    def close(self) -> None:
        """Release the device."""


class SimCameraSource:
    """The simulated car's camera stream on its Unix socket.

    Raises
    ------
    LinkError
        If the socket does not accept a connection within ``timeout_s``.
    """

    def __init__(self, path: str | Path, timeout_s: float = 5.0) -> None:
        deadline = time.monotonic() + timeout_s
        while True:
            sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            try:
                sock.connect(str(path))
                break
            except OSError as err:
                sock.close()
                if time.monotonic() > deadline:
                    raise LinkError(f"{path}: the simulated car's camera does not answer ({err})") from None
                time.sleep(0.02)
        self._receiver = StreamReceiver(sock)

    @property
    def finished(self) -> bool:
        """The car closed the stream."""
        return self._receiver.closed

    def poll(self) -> SensorMessage | None:
        """The newest camera tick, or None."""
        messages = self._receiver.poll()
        return messages[-1] if messages else None

    def close(self) -> None:
        """Disconnect."""
        self._receiver.sock.close()


def pack_side_by_side(image_bgr: np.ndarray, height_px: int, width_px: int) -> np.ndarray:
    """A ZED side-by-side BGR image as the renderer's ``(6, H, W)`` frame: left RGB, then right RGB.

    Each half is resized to ``width_px`` x ``height_px`` with area averaging
    (OpenCV's ``INTER_AREA``), converted from BGR to RGB and moved to
    channel-first order.

    Raises
    ------
    LinkError
        If the image is not an ``(h, 2w, 3)`` uint8 array.
    """
    with optional_imports(__name__):
        import cv2

    if image_bgr.ndim != 3 or image_bgr.shape[2] != 3 or image_bgr.shape[1] % 2 or image_bgr.dtype != np.uint8:
        raise LinkError(f"the camera gave a {image_bgr.shape} {image_bgr.dtype} image, not a side-by-side "
                        "(h, 2w, 3) uint8 one")
    half = image_bgr.shape[1] // 2
    eyes = []
    for eye in (image_bgr[:, :half], image_bgr[:, half:]):
        resized = cv2.resize(eye, (width_px, height_px), interpolation=cv2.INTER_AREA)
        eyes.append(np.transpose(resized[:, :, ::-1], (2, 0, 1)))
    return np.ascontiguousarray(np.concatenate(eyes, axis=0))


class ZedSource:
    """A ZED stereo camera over UVC (OpenCV ``VideoCapture``).

    The UVC mode gives images only: no detections (until a learned detector
    runs on the frames) and no odometry (zero speed and yaw rate here; the
    runtime replaces it with the board's wheel encoder's where the car's
    calibration declares one), so on the real car only camera followers have
    all they read.

    Parameters
    ----------
    device
        OpenCV device index or path.
    frame_size
        ``(height, width)`` of the packed frames, px (the follower's input).
    native_size
        ``(height, width)`` of one eye at the camera's mode (VGA: 376 x 672).
    """

    def __init__(self, device: int | str, frame_size: tuple[int, int],
                 native_size: tuple[int, int] = (376, 672)) -> None:
        with optional_imports(__name__):
            import cv2

        self._capture = cv2.VideoCapture(device)
        if not self._capture.isOpened():
            raise LinkError(f"camera {device!r}: cannot open it with OpenCV")
        self._capture.set(cv2.CAP_PROP_FRAME_WIDTH, 2 * native_size[1])
        self._capture.set(cv2.CAP_PROP_FRAME_HEIGHT, native_size[0])
        self.frame_size, self._start, self._k = frame_size, time.monotonic(), 0
        self._finished = False

    @property
    def finished(self) -> bool:
        """The camera stopped delivering."""
        return self._finished

    def poll(self) -> SensorMessage | None:
        """The next camera frame (``VideoCapture.read`` waits for it)."""
        ok, image = self._capture.read()
        if not ok:
            self._finished = True
            return None
        frame = pack_side_by_side(image, *self.frame_size)
        self._k += 1
        obs = Observation(time.monotonic() - self._start, Odometry(0.0, 0.0), None, frame)
        return SensorMessage(self._k, obs, (0, 0, 0, 0))

    def close(self) -> None:
        """Release the camera."""
        self._capture.release()
