"""Network files: a network's configuration, weights and provenance in one torch file.

A file holds ``{"format": "ftl-dnn", "version": 1, "network": "mcn"|"rn"|"detector",
"config": {...}, "state_dict": {...}, "meta": {...}}`` and is read with
``torch.load(weights_only=True)``, so loading runs no pickled code.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import torch

from followers.dnn.config import McnConfig, RnConfig
from followers.dnn.nets import ClassifierNet, RegressionNet
from followers.vision.config import DetectorConfig
from followers.vision.net import DetectorNet
from vehicle_model.atomic import atomic_path
from vehicle_model.errors import ConfigError, DataFileError

FORMAT, VERSION = "ftl-dnn", 1


Network = ClassifierNet | RegressionNet | DetectorNet
#: The network kinds a file can hold.
KINDS = {"mcn": (ClassifierNet, McnConfig), "rn": (RegressionNet, RnConfig), "detector": (DetectorNet, DetectorConfig)}


def _named(kind: str) -> str:
    return {"mcn": "an MCN", "rn": "an RN"}.get(kind, f"a {kind}")


def kind_of(net: Network) -> str:
    """``mcn``, ``rn`` or ``detector``."""
    return next(kind for kind, (cls, _) in KINDS.items() if isinstance(net, cls))


def save_network(path: str | Path, net: Network, meta: dict[str, Any] | None = None) -> Path:
    """Write ``net`` with its configuration atomically (``.partial`` then rename)."""
    kind = kind_of(net)
    payload = {"format": FORMAT, "version": VERSION, "network": kind, "config": net.config.to_dict(),
               "state_dict": net.state_dict(), "meta": dict(meta or {})}
    with atomic_path(path) as tmp:
        torch.save(payload, tmp)
    return Path(path)


def _config(kind: str, fields: dict[str, Any]) -> McnConfig | RnConfig | DetectorConfig:
    fields = {k: tuple(v) if isinstance(v, list) else v for k, v in fields.items()}
    return KINDS[kind][1](**fields)


def load_mcn(path: str | Path) -> ClassifierNet:
    """Read an MCN network file (see :func:`load_network`)."""
    net, _ = load_network(path, "mcn")
    assert isinstance(net, ClassifierNet)  # load_network checked the kind
    return net


def load_rn(path: str | Path) -> RegressionNet:
    """Read an RN network file (see :func:`load_network`)."""
    net, _ = load_network(path, "rn")
    assert isinstance(net, RegressionNet)  # load_network checked the kind
    return net


def load_detector_net(path: str | Path) -> DetectorNet:
    """Read a detector network file (see :func:`load_network`)."""
    net, _ = load_network(path, "detector")
    assert isinstance(net, DetectorNet)  # load_network checked the kind
    return net


def load_network(path: str | Path, expect: str | None = None) -> tuple[Network, dict]:
    """Read a network file; returns the network in eval mode and its ``meta``.

    Raises
    ------
    ConfigError
        If the file is missing, not a network file, or not the ``expect``-ed network.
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
    if kind not in KINDS:
        raise DataFileError(f"{path} holds an unknown network kind {kind!r}")
    if expect is not None and kind != expect:
        raise ConfigError(f"{path} holds {_named(kind)}, expected {_named(expect)}")
    config = _config(kind, payload["config"])
    net = KINDS[kind][0](config)
    net.load_state_dict(payload["state_dict"])
    return net.eval(), dict(payload.get("meta", {}))
