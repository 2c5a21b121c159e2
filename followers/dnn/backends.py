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
from vehicle_model.extras import optional_imports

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
    rn_leader_gate
        Whether the RN was trained on frames masked by the leader gate (``ftl train rn --leader-gate``).
    lstm_hidden
        RN LSTM width.
    """

    input_hw: tuple[int, int]
    sequence_frames: int
    rn_leader_gate: bool = False
    lstm_hidden: int

    def reset(self) -> None:
        """Forget the kept frames (start of an episode)."""
        self._window = self.new_window()

    def new_window(self) -> collections.deque[np.ndarray]:
        """An empty window of per-frame RN features, for one episode of :meth:`infer_batch`."""
        return collections.deque(maxlen=self.sequence_frames)

    def infer(self, frame: np.ndarray) -> tuple[bool, float, float]:
        """``(in_view, steering_rc, throttle_rc)`` for one new frame ``(6, H, W)`` uint8.

        The throttle is the RN's, not clipped: a network trained with signed
        brake labels asks to brake below 0 RC.
        """
        in_view, steering, throttle = self.infer_batch(frame[None], [self._window])
        return bool(in_view[0]), float(steering[0]), float(throttle[0])

    def infer_batch(self, frames: np.ndarray, windows: list[collections.deque[np.ndarray]],
                    rn_frames: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """One new frame for each of several episodes, with one network call per stage.

        Parameters
        ----------
        frames
            ``(B, 6, H, W)`` uint8, frame ``b`` of the episode whose window is ``windows[b]``.
        windows
            The episodes' windows (:meth:`new_window`), updated in place.
        rn_frames
            What the RN sees instead of ``frames`` (same shape; ``dnn-hierarchy-v3``'s leader gate masks
            them); None: the same frames as the MCN.

        Returns
        -------
        tuple
            ``in_view`` (B,) bool, ``steering_rc`` (B,) and ``throttle_rc`` (B,).
        """
        if frames.ndim != 4 or frames.shape[1:] != (6, *self.input_hw):
            raise ConfigError(f"the networks take frames of shape (6, {self.input_hw[0]}, {self.input_hw[1]}), "
                              f"got {tuple(frames.shape[1:])}")
        if len(windows) != len(frames):
            raise ConfigError(f"{len(frames)} frames but {len(windows)} windows")
        batch = np.ascontiguousarray(frames, dtype=np.uint8)
        in_view = np.argmax(self._classify(batch), axis=1) != NOT_IN_VIEW
        if rn_frames is not None and np.shape(rn_frames) != batch.shape:
            raise ConfigError(f"rn_frames must have the frames' shape {batch.shape}, got {np.shape(rn_frames)}")
        features = self._features(batch if rn_frames is None else np.ascontiguousarray(rn_frames, dtype=np.uint8))
        for window, row in zip(windows, features):
            if not window:
                window.extend([row] * (self.sequence_frames - 1))
            window.append(row)
        stacked = np.stack([np.stack(w) for w in windows]).astype(np.float32)  # (B, T, F)
        h = np.zeros((1, len(frames), self.lstm_hidden), np.float32)
        c = np.zeros_like(h)
        for t in range(stacked.shape[1]):
            out, h, c = self._lstm_step(np.ascontiguousarray(stacked[:, t]), h, c)
        steering, throttle = denormalise(out)
        return in_view, steering, throttle

    @abc.abstractmethod
    def _classify(self, frames: np.ndarray) -> np.ndarray:
        """MCN logits ``(B, classes)``."""

    @abc.abstractmethod
    def _features(self, frames: np.ndarray) -> np.ndarray:
        """RN per-frame features ``(B, F)`` float32."""

    @abc.abstractmethod
    def _lstm_step(self, features: np.ndarray, h: np.ndarray, c: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """One LSTM step and the head: ``(outputs (B, 2), h, c)`` with states ``(1, B, hidden)``."""


class TorchHierarchy(StreamingHierarchy):
    """The hierarchy on PyTorch, from two network files (:mod:`followers.netfiles`)."""

    def __init__(self, mcn_path: str | Path, rn_path: str | Path) -> None:
        with optional_imports(__name__):
            import torch

        from followers.dnn.nets import load_mcn, load_rn
        from followers.netfiles import load_network

        self._torch = torch
        self.mcn, self.rn = load_mcn(mcn_path), load_rn(rn_path)
        self.rn_leader_gate = bool(load_network(rn_path, "rn")[1].get("leader_gate", False))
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
        self.rn_leader_gate = bool(info.get("rn_leader_gate", False))
        options = onnxruntime.SessionOptions()
        options.intra_op_num_threads = threads
        options.inter_op_num_threads = 1

        def session(key: str):
            return onnxruntime.InferenceSession(str(folder / ONNX_FILES[key]), options,
                                                providers=["CPUExecutionProvider"])

        self._mcn, self._feat, self._step = session("mcn"), session("rn_features"), session("rn_lstm_step")
        self.reset()

    def _run(self, session, feeds: dict[str, np.ndarray], batch_axis: dict[str, int]) -> list[np.ndarray]:
        """Run ``session``; graphs exported with a fixed batch of 1 (older ``ftl export``) go row by row."""
        n = next(iter(feeds.values())).shape[batch_axis[next(iter(feeds))]]
        fixed = session.get_inputs()[0].shape[batch_axis[session.get_inputs()[0].name]] == 1
        if n == 1 or not fixed:
            return session.run(None, feeds)
        rows = [session.run(None, {k: np.take(v, [i], axis=batch_axis[k]) for k, v in feeds.items()})
                for i in range(n)]
        axes = [0] * len(rows[0]) if len(rows[0]) == 1 else [0, 1, 1]
        return [np.concatenate([r[j] for r in rows], axis=axes[j]) for j in range(len(rows[0]))]

    def _classify(self, frames: np.ndarray) -> np.ndarray:
        return self._run(self._mcn, {"frames": frames}, {"frames": 0})[0]

    def _features(self, frames: np.ndarray) -> np.ndarray:
        return self._run(self._feat, {"frames": frames}, {"frames": 0})[0]

    def _lstm_step(self, features, h, c):
        out, h, c = self._run(self._step, {"features": features, "h": h, "c": c}, {"features": 0, "h": 1, "c": 1})
        return out, h, c
