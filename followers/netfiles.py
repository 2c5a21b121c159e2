"""What every network of the project shares: frame scaling, network files and ONNX export.

Both the DNN hierarchy (:mod:`followers.dnn`) and the stereo detector
(:mod:`followers.vision`) import this module and nothing of each other.

A network file holds ``{"format": "ftl-dnn", "version": 1, "network":
"mcn"|"rn"|"detector", "config": {...}, "state_dict": {...}, "meta": {...}}``
and is read with ``torch.load(weights_only=True)``, so loading runs no
pickled code.  A network class names its kind in ``KIND`` and its settings
class in ``CONFIG``; :data:`NETWORK_CLASSES` says where each kind's class
lives, resolved when a file is read.
"""

from __future__ import annotations

import importlib
import warnings
from pathlib import Path
from typing import Any, TypeVar

from vehicle_model.atomic import atomic_path
from vehicle_model.errors import ConfigError, DataFileError
from vehicle_model.extras import optional_imports

with optional_imports(__name__):
    import torch
    from torch import nn

FORMAT, VERSION = "ftl-dnn", 1
#: The ONNX opset every exported graph uses.
OPSET = 17
#: Where each network kind's class lives (``module:Class``).
NETWORK_CLASSES = {"mcn": "followers.dnn.nets:ClassifierNet", "rn": "followers.dnn.nets:RegressionNet",
                   "detector": "followers.vision.net:DetectorNet",
                   "detector-v2": "followers.vision.people_net:PeopleDetectorNet"}
NetworkT = TypeVar("NetworkT", bound=nn.Module)


def scale_frames(frames: torch.Tensor) -> torch.Tensor:
    """uint8 frames -> float in [0, 1]; a batch of several frames laid out channels-last.

    The layout changes the values only by float rounding (~1e-7) and lets
    oneDNN's convolutions and max-pools run 3x faster on a batch on a CPU
    (``python -m benchmarks.dnn_batch_eval``).  A single frame keeps the
    default layout, so one-at-a-time episodes of ``dnn-hierarchy-v1`` stay
    bit for bit what they were.
    """
    scaled = frames.float() * (1.0 / 255.0)
    if scaled.dim() == 4 and scaled.shape[0] > 1:
        return scaled.contiguous(memory_format=torch.channels_last)
    return scaled


def _named(kind: str) -> str:
    return {"mcn": "an MCN", "rn": "an RN"}.get(kind, f"a {kind}")


def network_class(kind: str) -> type[nn.Module]:
    """The class of network kind ``kind`` (a key of :data:`NETWORK_CLASSES`)."""
    module, _, name = NETWORK_CLASSES[kind].partition(":")
    return getattr(importlib.import_module(module), name)


def save_network(path: str | Path, net: nn.Module, meta: dict[str, Any] | None = None) -> Path:
    """Write ``net`` with its configuration atomically (``.partial`` then rename)."""
    kind = getattr(net, "KIND", None)
    if kind not in NETWORK_CLASSES:
        raise ConfigError(f"{type(net).__name__} is not a network kind a file can hold ({sorted(NETWORK_CLASSES)})")
    config: Any = getattr(net, "config", None)
    payload = {"format": FORMAT, "version": VERSION, "network": kind, "config": config.to_dict(),
               "state_dict": net.state_dict(), "meta": dict(meta or {})}
    with atomic_path(path) as tmp:
        torch.save(payload, tmp)
    return Path(path)


def load_network(path: str | Path, expect: str | None = None) -> tuple[nn.Module, dict]:
    """Read a network file; returns the network in eval mode and its ``meta``.

    Raises
    ------
    DataFileError
        If the file is missing or not a network file.
    ConfigError
        If it holds another kind of network than ``expect``.
    """
    path = Path(path)
    if not path.is_file():
        raise DataFileError(f"network file {path} does not exist")
    try:
        payload = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as err:  # torch raises many types for a foreign or truncated file
        raise DataFileError(f"{path} is not a readable network file ({type(err).__name__})") from None
    if not isinstance(payload, dict) or payload.get("format") != FORMAT:
        raise DataFileError(f"{path} is not an ftl network file")
    kind = payload.get("network")
    if kind not in NETWORK_CLASSES:
        raise DataFileError(f"{path} holds an unknown network kind {kind!r}")
    if expect is not None and kind != expect:
        raise ConfigError(f"{path} holds {_named(kind)}, expected {_named(expect)}")
    cls: Any = network_class(kind)
    fields = {k: tuple(v) if isinstance(v, list) else v for k, v in payload["config"].items()}
    net = cls(cls.CONFIG(**fields))
    net.load_state_dict(payload["state_dict"])
    return net.eval(), dict(payload.get("meta", {}))


def load_typed(path: str | Path, cls: type[NetworkT]) -> NetworkT:
    """Read a network file that must hold a ``cls`` (its ``KIND``); see :func:`load_network`."""
    net, _ = load_network(path, str(getattr(cls, "KIND", "")))
    if not isinstance(net, cls):
        raise DataFileError(f"{path} did not give a {cls.__name__}")
    return net


def export_graph(module: nn.Module, args: tuple, path: Path, inputs: list[str], outputs: list[str],
                 batch_axes: dict[str, int]) -> None:
    """Export with a dynamic batch dimension (``batch_axes``: axis of each named input and output).

    Uses PyTorch's TorchScript-based exporter (``dynamo=False``): it needs
    only the ``onnx`` package, not ``onnxscript``.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the exporter's deprecation notice and tracer warnings
        torch.onnx.export(module.eval(), args, str(path), input_names=inputs, output_names=outputs,
                          opset_version=OPSET, dynamo=False,
                          dynamic_axes={name: {axis: "batch"} for name, axis in batch_axes.items()})
