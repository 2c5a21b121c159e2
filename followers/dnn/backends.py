"""Streaming inference of the hierarchy on PyTorch or on ONNX Runtime.

Per control step a backend takes one ``(6, H, W)`` uint8 frame and returns
the MCN's verdict and the RN's steering and throttle in RC units.  The RN's
convolutional features are computed once per new frame and kept for the
window of ``sequence_frames``; the LSTM then runs over the kept window from
a zero state, exactly as in training (a window of 5 frames, never longer).
Until ``sequence_frames`` frames have arrived the window is padded with the
first frame's features.

The ONNX backend needs only ``onnxruntime`` and numpy (a vehicle computer
without torch); ``ftl export`` writes its files.
"""

from __future__ import annotations

import abc
import collections
import json
from pathlib import Path

import numpy as np

from followers.dnn.labels import NOT_IN_VIEW, denormalise
from vehicle_model.errors import ConfigError

#: The inference backends of the DNN follower.
BACKENDS = ("torch", "onnx")

ONNX_FILES = {"mcn": "mcn.onnx", "rn_features": "rn-features.onnx", "rn_lstm_step": "rn-lstm-step.onnx",
              "info": "export.json"}


class StreamingHierarchy(abc.ABC):
    """Window bookkeeping shared by the backends.

    Attributes
    ----------
    input_hw
        Frame size both networks take, px.
    sequence_frames
        RN window length, frames.
    lstm_hidden
        RN LSTM width.
    """

    input_hw: tuple[int, int]
    sequence_frames: int
    lstm_hidden: int

    def reset(self) -> None:
        """Forget the kept frames (start of an episode)."""
        self._window: collections.deque[np.ndarray] = collections.deque(maxlen=self.sequence_frames)

    def infer(self, frame: np.ndarray) -> tuple[bool, float, float]:
        """``(in_view, steering_rc, throttle_rc)`` for one new frame ``(6, H, W)`` uint8."""
        if frame.shape != (6, *self.input_hw):
            raise ConfigError(f"the networks take frames of shape (6, {self.input_hw[0]}, {self.input_hw[1]}), "
                              f"got {tuple(frame.shape)}")
        batch = np.ascontiguousarray(frame, dtype=np.uint8)[None]
        in_view = int(np.argmax(self._classify(batch)[0])) != NOT_IN_VIEW
        features = self._features(batch)
        if not self._window:
            self._window.extend([features] * (self.sequence_frames - 1))
        self._window.append(features)
        h = np.zeros((1, 1, self.lstm_hidden), np.float32)
        c = np.zeros_like(h)
        for kept in self._window:
            out, h, c = self._lstm_step(kept, h, c)
        steering, throttle = denormalise(out[0])
        return in_view, float(steering), float(throttle)

    @abc.abstractmethod
    def _classify(self, frames: np.ndarray) -> np.ndarray:
        """MCN logits ``(1, classes)``."""

    @abc.abstractmethod
    def _features(self, frames: np.ndarray) -> np.ndarray:
        """RN per-frame features ``(1, F)`` float32."""

    @abc.abstractmethod
    def _lstm_step(self, features: np.ndarray, h: np.ndarray, c: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """One LSTM step and the head: ``(outputs (1, 2), h, c)``."""


class TorchHierarchy(StreamingHierarchy):
    """The hierarchy on PyTorch, from two network files (:mod:`followers.dnn.weights_io`)."""

    def __init__(self, mcn_path: str | Path, rn_path: str | Path) -> None:
        import torch

        from followers.dnn.weights_io import load_mcn, load_rn

        self._torch = torch
        self.mcn, self.rn = load_mcn(mcn_path), load_rn(rn_path)
        if self.mcn.config.input_hw != self.rn.config.input_hw:
            raise ConfigError(f"MCN ({mcn_path}) takes {self.mcn.config.input_hw} frames but the RN ({rn_path}) "
                              f"takes {self.rn.config.input_hw}")
        self.input_hw = self.rn.config.input_hw
        self.sequence_frames = self.rn.config.sequence_frames
        self.lstm_hidden = self.rn.config.lstm_hidden
        self.reset()

    def _classify(self, frames: np.ndarray) -> np.ndarray:
        with self._torch.inference_mode():
            return self.mcn(self._torch.from_numpy(frames)).numpy()

    def _features(self, frames: np.ndarray) -> np.ndarray:
        with self._torch.inference_mode():
            return self.rn.frame_features(self._torch.from_numpy(frames)).numpy()

    def _lstm_step(self, features, h, c):
        t = self._torch
        with t.inference_mode():
            out, h, c = self.rn.lstm_step(t.from_numpy(features), t.from_numpy(h), t.from_numpy(c))
        return out.numpy(), h.numpy(), c.numpy()


class OnnxHierarchy(StreamingHierarchy):
    """The hierarchy on ONNX Runtime, from a folder written by ``ftl export``.

    Parameters
    ----------
    folder
        Holds ``mcn.onnx``, ``rn-features.onnx``, ``rn-lstm-step.onnx`` and ``export.json``.
    threads
        Intra-op threads of each session.
    """

    def __init__(self, folder: str | Path, threads: int = 1) -> None:
        try:
            import onnxruntime
        except ImportError:
            raise ConfigError("the onnx backend needs onnxruntime: pip install onnxruntime") from None
        folder = Path(folder)
        missing = [name for name in ONNX_FILES.values() if not (folder / name).is_file()]
        if missing:
            raise ConfigError(f"{folder} lacks {', '.join(missing)} (write it with `ftl export`)")
        info = json.loads((folder / ONNX_FILES["info"]).read_text())
        self.input_hw = tuple(info["input_hw"])
        self.sequence_frames = int(info["sequence_frames"])
        self.lstm_hidden = int(info["lstm_hidden"])
        options = onnxruntime.SessionOptions()
        options.intra_op_num_threads = threads
        options.inter_op_num_threads = 1

        def session(key: str):
            return onnxruntime.InferenceSession(str(folder / ONNX_FILES[key]), options,
                                                providers=["CPUExecutionProvider"])

        self._mcn, self._feat, self._step = session("mcn"), session("rn_features"), session("rn_lstm_step")
        self.reset()

    def _classify(self, frames: np.ndarray) -> np.ndarray:
        return self._mcn.run(None, {"frames": frames})[0]

    def _features(self, frames: np.ndarray) -> np.ndarray:
        return self._feat.run(None, {"frames": frames})[0]

    def _lstm_step(self, features, h, c):
        out, h, c = self._step.run(None, {"features": features, "h": h, "c": c})
        return out, h, c
