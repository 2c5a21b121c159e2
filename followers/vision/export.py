"""ONNX export of the stereo detectors (v1 and v2), checked against PyTorch with onnxruntime."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from followers.netfiles import OPSET, export_graph, load_network
from followers.vision.detector import INFO_FILE, ONNX_FILE
from followers.vision.people_detector import RUNTIMES
from vehicle_model.errors import DataFileError, ExportError
from vehicle_model.extras import optional_imports

with optional_imports(__name__):
    import torch


def export_detector(net_path: str | Path, out: str | Path, check_frames: np.ndarray | None = None,
                    tolerance: float = 1e-4) -> float:
    """Write ``detector.onnx`` and ``export.json`` into ``out``; the largest |onnxruntime - torch| over the outputs.

    Parameters
    ----------
    net_path
        A detector network file (``ftl train detector`` or ``ftl train detector-v2``).
    out
        Output folder.
    check_frames
        Frames ``(N, 6, H, W)`` uint8 run through both (default 16 random frames).
    tolerance
        Largest allowed absolute difference of any output.

    Raises
    ------
    ExportError
        If onnxruntime disagrees with PyTorch by more than ``tolerance``.
    DataFileError
        If the file holds no detector.
    """
    net: Any = load_network(net_path)[0]
    if net.KIND not in RUNTIMES:
        raise DataFileError(f"{net_path} holds {net.KIND!r}, not a detector ({', '.join(RUNTIMES)})")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    h, w = net.config.input_hw
    export_graph(net, (torch.zeros(1, 6, h, w, dtype=torch.uint8),), out / ONNX_FILE, ["frames"], ["outputs"],
                 {"frames": 0, "outputs": 0})
    info = {"network": net.KIND, "config": net.config.to_dict(), "opset": OPSET, "source": Path(net_path).name}
    (out / INFO_FILE).write_text(json.dumps(info, indent=2) + "\n")
    if check_frames is None:
        check_frames = np.random.default_rng(0).integers(0, 256, (16, 6, h, w), dtype=np.uint8)
    with torch.inference_mode():
        expected = net(torch.from_numpy(check_frames)).numpy()
    worst = float(np.abs(RUNTIMES[net.KIND](out).raw(check_frames) - expected).max())
    if worst > tolerance:
        raise ExportError(f"onnxruntime differs from PyTorch by {worst:.2e} > {tolerance}")
    info["max_abs_difference"] = worst
    (out / INFO_FILE).write_text(json.dumps(info, indent=2) + "\n")
    return worst
