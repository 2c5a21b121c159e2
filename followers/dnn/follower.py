"""``dnn-hierarchy-v1``: the paper's follower -- the MCN gates, the RN drives, the supervisor decides.

It sees only the stereo camera (one ``(6, H, W)`` frame per control step at
the networks' input resolution; the runner renders at :attr:`render_settings`).
The modes (:data:`followers.dnn.supervisor.MODES`) are recorded in the
trajectory: ``track`` (MCN sees the pedestrian, RN drives), ``rn-search``
(not in view, RN still steering hard), ``sweep`` and ``stop``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, ClassVar

from followers.contract import BaseFollower
from followers.dnn.supervisor import MODES, Supervisor, SupervisorParams
from vehicle_model.actuators import Command
from vehicle_model.errors import ConfigError
from vehicle_model.render import RenderSettings
from vehicle_model.sensors import Observation, Sensor

BACKENDS = ("torch", "onnx")


class DnnHierarchyFollower(BaseFollower):
    """The hierarchical DNN follower.

    Parameters
    ----------
    backend
        ``"torch"`` (network files) or ``"onnx"`` (a folder from ``ftl export``).
    mcn_weights, rn_weights
        Network files for the torch backend (default: the shipped ``compact`` ones).
    onnx_dir
        ONNX folder for the onnx backend (default: the shipped ``compact`` export).
    threads
        Inference threads.  For torch this sets ``torch.set_num_threads`` for
        the process (1 by default: a vehicle computer's budget, and sweeps
        run one episode per process).
    steering_threshold_rc, sweep_steering_rc, sweep_throttle_rc, sweep_timeout_s, throttle_window, rn_search_max_s
        The supervisory loop (:class:`SupervisorParams`).
    **kwargs
        Passed to :class:`BaseFollower`.
    """

    sensors: ClassVar[frozenset[Sensor]] = frozenset({Sensor.STEREO_CAMERA})
    modes: ClassVar[tuple[str, ...]] = MODES

    def __init__(self, *, backend: str = "torch", mcn_weights: str | None = None, rn_weights: str | None = None,
                 onnx_dir: str | None = None, threads: int = 1, steering_threshold_rc: float = 30.0,
                 sweep_steering_rc: float = 100.0, sweep_throttle_rc: float = 14.0,
                 sweep_timeout_s: float = 10.0, throttle_window: int = 10, rn_search_max_s: float = 1.0,
                 **kwargs: Any) -> None:
        super().__init__(**kwargs)
        from followers.dnn.backends import OnnxHierarchy, TorchHierarchy
        from followers.dnn.shipped import ONNX_DIR, shipped

        if backend not in BACKENDS:
            raise ConfigError(f"backend must be one of {', '.join(BACKENDS)}, got {backend!r}")
        if threads < 1:
            raise ConfigError(f"threads must be >= 1, got {threads}")
        self.backend = backend
        self.params = SupervisorParams(steering_threshold_rc, sweep_steering_rc, sweep_throttle_rc,
                                       sweep_timeout_s, throttle_window, rn_search_max_s)
        if backend == "torch":
            import torch

            torch.set_num_threads(threads)
            self.net = TorchHierarchy(Path(mcn_weights or shipped("mcn")), Path(rn_weights or shipped("rn")))
        else:
            self.net = OnnxHierarchy(Path(onnx_dir or ONNX_DIR), threads)
        h, w = self.net.input_hw
        self.render_settings = RenderSettings(height_px=h, width_px=w)
        self.supervisor = Supervisor(self.params)

    def _reset(self) -> None:
        self.net.reset()
        self.supervisor.reset()

    def _act(self, obs: Observation) -> Command:
        in_view, steering, throttle = self.net.infer(obs.stereo_frame)
        command = self.supervisor.step(in_view, steering, throttle, self.control_period_s)
        self.mode = self.supervisor.mode
        return command
