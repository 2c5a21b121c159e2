"""``dnn-hierarchy-v1``: the paper's follower -- the MCN gates, the RN drives, the supervisor decides.

It sees only the stereo camera (one ``(6, H, W)`` frame per control step at
the networks' input resolution; the runner renders at :attr:`render_settings`).
The modes (:data:`followers.dnn.supervisor.MODES`) are recorded in the
trajectory: ``track`` (MCN sees the pedestrian, RN drives), ``rn-search``
(not in view, RN still steering hard), ``sweep`` and ``stop``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar, cast

import numpy as np

from followers.contract import BaseFollower, FollowerSettings
from followers.dnn.backends import BACKENDS
from followers.dnn.supervisor import MODES, Supervisor, SupervisorParams
from vehicle_model.actuators import Command, saturate
from vehicle_model.errors import ConfigError
from vehicle_model.render import RenderSettings
from vehicle_model.sensors import Observation, Sensor
from vehicle_model.validation import require_choice


@dataclass(frozen=True)
class DnnHierarchySettings(FollowerSettings):
    """Tunables and model files of ``dnn-hierarchy``.

    Attributes
    ----------
    backend
        ``"torch"`` (network files) or ``"onnx"`` (a folder from ``ftl export``).
    mcn_weights, rn_weights
        Network files for the torch backend (None: the shipped ``compact`` ones).
    onnx_dir
        ONNX folder for the onnx backend (None: the shipped ``compact`` export).
    threads
        Inference threads.  For torch this sets ``torch.set_num_threads`` for
        the process (1 by default: a vehicle computer's budget, and sweeps
        run one episode per process).
    supervisor
        The supervisory loop (:class:`SupervisorParams`).
    """

    backend: str = "torch"
    mcn_weights: str | None = None
    rn_weights: str | None = None
    onnx_dir: str | None = None
    threads: int = 1
    supervisor: SupervisorParams = field(default_factory=SupervisorParams)

    def __post_init__(self) -> None:
        super().__post_init__()
        require_choice(self, "backend", BACKENDS)
        if isinstance(self.threads, bool) or not isinstance(self.threads, int) or self.threads < 1:
            raise ConfigError(f"DnnHierarchySettings.threads must be an integer >= 1, got {self.threads!r}")


class DnnHierarchyFollower(BaseFollower):
    """The hierarchical DNN follower (tunables: :class:`DnnHierarchySettings`)."""

    settings_type: ClassVar[type[FollowerSettings]] = DnnHierarchySettings
    settings: DnnHierarchySettings
    sensors: ClassVar[frozenset[Sensor]] = frozenset({Sensor.STEREO_CAMERA})
    modes: ClassVar[tuple[str, ...]] = MODES

    def __init__(self, settings: DnnHierarchySettings | None = None, **kwargs: Any) -> None:
        super().__init__(settings, **kwargs)
        from followers.dnn.backends import OnnxHierarchy, TorchHierarchy
        from followers.dnn.shipped import ONNX_DIR, shipped

        s = self.settings
        if s.backend == "torch":
            import torch

            torch.set_num_threads(s.threads)
            self.net: TorchHierarchy | OnnxHierarchy = TorchHierarchy(Path(s.mcn_weights or shipped("mcn")),
                                                                      Path(s.rn_weights or shipped("rn")))
        else:
            self.net = OnnxHierarchy(Path(s.onnx_dir or ONNX_DIR), s.threads)
        h, w = self.net.input_hw
        self.render_settings = RenderSettings(height_px=h, width_px=w)
        self.supervisor = Supervisor(s.supervisor)

    def _reset(self) -> None:
        self.net.reset()
        self.supervisor.reset()

    def _act(self, obs: Observation) -> Command:
        in_view, steering, throttle = self.net.infer(cast(np.ndarray, obs.stereo_frame))  # checked by act()
        command = self.supervisor.step(in_view, steering, throttle, self.control_period_s)
        self.mode = self.supervisor.mode
        return saturate(command)
