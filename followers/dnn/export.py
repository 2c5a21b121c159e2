"""ONNX export of the MCN and of the RN's streaming form (per-frame features; one LSTM step with its state).

Uses PyTorch's TorchScript-based exporter (``dynamo=False``): it needs only
the ``onnx`` package, not ``onnxscript``.  :func:`export_hierarchy` checks
every exported graph against PyTorch on the frames it is given.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from followers.dnn.backends import ONNX_FILES, OnnxHierarchy, TorchHierarchy
from followers.dnn.nets import RegressionNet
from followers.netfiles import OPSET, export_graph
from vehicle_model.errors import ExportError
from vehicle_model.extras import optional_imports

with optional_imports(__name__):
    import torch
    from torch import nn


class _Features(nn.Module):
    def __init__(self, rn: RegressionNet) -> None:
        super().__init__()
        self.rn = rn

    def forward(self, frames: torch.Tensor) -> torch.Tensor:
        return self.rn.frame_features(frames)


class _LstmStep(nn.Module):
    def __init__(self, rn: RegressionNet) -> None:
        super().__init__()
        self.rn = rn

    def forward(self, features, h, c):
        return self.rn.lstm_step(features, h, c)


def export_hierarchy(mcn_path: str | Path, rn_path: str | Path, out: str | Path,
                     check_frames: np.ndarray | None = None, tolerance: float = 1e-4) -> dict:
    """Write the three ONNX graphs and ``export.json`` into ``out``; compare with PyTorch.

    Parameters
    ----------
    mcn_path, rn_path
        Network files.
    out
        Output folder.
    check_frames
        Frames ``(N, 6, H, W)`` uint8 streamed through both backends; by
        default 12 random frames.
    tolerance
        Largest allowed absolute difference of logits, features and outputs.

    Returns
    -------
    dict
        The largest differences found, per graph.

    Raises
    ------
    ExportError
        If onnxruntime disagrees with PyTorch by more than ``tolerance``.
    """
    ref = TorchHierarchy(mcn_path, rn_path)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    h, w = ref.input_hw
    frame = torch.zeros(1, 6, h, w, dtype=torch.uint8)
    export_graph(ref.mcn, (frame,), out / ONNX_FILES["mcn"], ["frames"], ["logits"], {"frames": 0, "logits": 0})
    export_graph(_Features(ref.rn), (frame,), out / ONNX_FILES["rn_features"], ["frames"], ["features"],
            {"frames": 0, "features": 0})
    state = ref.rn.zero_state()
    feats = torch.zeros(1, ref.rn.config.feature_size)
    export_graph(_LstmStep(ref.rn), (feats, *state), out / ONNX_FILES["rn_lstm_step"], ["features", "h", "c"],
            ["outputs", "h_out", "c_out"],
            {"features": 0, "h": 1, "c": 1, "outputs": 0, "h_out": 1, "c_out": 1})
    info = {"input_hw": [h, w], "sequence_frames": ref.sequence_frames, "lstm_hidden": ref.lstm_hidden,
            "mcn": ref.mcn.config.to_dict(), "rn": ref.rn.config.to_dict(), "opset": OPSET,
            "sources": {"mcn": Path(mcn_path).name, "rn": Path(rn_path).name}, "rn_leader_gate": ref.rn_leader_gate}
    (out / ONNX_FILES["info"]).write_text(json.dumps(info, indent=2) + "\n")

    if check_frames is None:
        check_frames = np.random.default_rng(0).integers(0, 256, (12, 6, h, w), dtype=np.uint8)
    onnx = OnnxHierarchy(out)
    worst = {"logits": 0.0, "features": 0.0, "outputs_rc": 0.0}
    for image in check_frames:
        batch = image[None]
        worst["logits"] = max(worst["logits"], float(np.abs(onnx._classify(batch) - ref._classify(batch)).max()))
        worst["features"] = max(worst["features"],
                                float(np.abs(onnx._features(batch) - ref._features(batch)).max()))
        a, b = onnx.infer(image), ref.infer(image)
        worst["outputs_rc"] = max(worst["outputs_rc"], abs(a[1] - b[1]) / 100.0, abs(a[2] - b[2]) / 50.0)
    bad = {k: v for k, v in worst.items() if v > tolerance}
    if bad:
        raise ExportError(f"onnxruntime differs from PyTorch by more than {tolerance}: {bad}")
    info["max_abs_difference"] = worst
    (out / ONNX_FILES["info"]).write_text(json.dumps(info, indent=2) + "\n")
    return worst
