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
from typing import Any, ClassVar, Sequence, cast

import numpy as np

from followers.contract import BaseFollower, FollowerSettings, batch_frames
from followers.dnn.backends import BACKENDS
from followers.dnn.shipped import RELEASES
from followers.dnn.supervisor import MODES, Supervisor, SupervisorParams
from followers.tunables import Tunable
from vehicle_model.actuators import Command, saturate
from vehicle_model.errors import ConfigError
from vehicle_model.extras import optional_imports
from vehicle_model.render import RenderSettings
from vehicle_model.sensors import Observation, Sensor
from vehicle_model.validation import require_choice


@dataclass(frozen=True)
class DnnHierarchySettings(FollowerSettings):
    """Tunables and model files of ``dnn-hierarchy``.

    Attributes
    ----------
    backend
        ``"onnx"`` (onnxruntime, the default in every install: a folder from ``ftl export``) or
        ``"torch"`` (network files; needs the ``train`` extra).
    release
        Which shipped networks stand in for the files not given
        (:data:`followers.dnn.shipped.RELEASES`).
    mcn_weights, rn_weights
        Network files for the torch backend (None: the release's shipped ``compact`` ones).
    onnx_dir
        ONNX folder for the onnx backend (None: the release's shipped ``compact`` export).
    threads
        Inference threads.  For torch this sets ``torch.set_num_threads`` for
        the process (1 by default: a vehicle computer's budget, and sweeps
        run one episode per process).
    supervisor
        The supervisory loop (:class:`SupervisorParams`).
    """

    TUNABLES: ClassVar[dict[str, Tunable]] = {
        "supervisor.steering_threshold_rc": Tunable(10.0, 60.0),
        "supervisor.throttle_window": Tunable(3, 20, integer=True),
        "supervisor.rn_search_max_s": Tunable(0.3, 3.0),
        "supervisor.sweep_timeout_s": Tunable(3.0, 20.0),
    }

    backend: str = "onnx"
    release: str = "v1"
    mcn_weights: str | None = None
    rn_weights: str | None = None
    onnx_dir: str | None = None
    threads: int = 1
    supervisor: SupervisorParams = field(default_factory=SupervisorParams)

    def __post_init__(self) -> None:
        super().__post_init__()
        require_choice(self, "backend", BACKENDS)
        require_choice(self, "release", RELEASES)
        if self.backend == "onnx" and (self.mcn_weights or self.rn_weights):
            raise ConfigError("DnnHierarchySettings.mcn_weights and rn_weights are network files for backend "
                              "'torch'; backend 'onnx' (the default) reads an export folder, onnx_dir")
        if self.backend == "torch" and self.onnx_dir:
            raise ConfigError("DnnHierarchySettings.onnx_dir is an export folder for backend 'onnx'; backend "
                              "'torch' reads network files, mcn_weights and rn_weights")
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
        from followers.dnn.shipped import shipped, shipped_onnx

        s = self.settings
        if s.backend == "torch":
            with optional_imports(__name__):
                import torch

            torch.set_num_threads(s.threads)
            self.net: TorchHierarchy | OnnxHierarchy = TorchHierarchy(
                Path(s.mcn_weights or shipped("mcn", release=s.release)),
                Path(s.rn_weights or shipped("rn", release=s.release)))
        else:
            self.net = OnnxHierarchy(Path(s.onnx_dir or shipped_onnx(s.release)), s.threads)
        h, w = self.net.input_hw
        self.render_settings = RenderSettings(height_px=h, width_px=w)
        self.supervisor = Supervisor(s.supervisor)

    def _reset(self) -> None:
        self.window = self.net.new_window()
        self._inferred: tuple[bool, float, float] | None = None
        self.supervisor.reset()

    @staticmethod
    def act_batch(followers: Sequence["DnnHierarchyFollower"], observations: Sequence[Observation]
                  ) -> list[Command]:
        """``act`` of several followers on their observations, with one network call for all of them.

        The followers must share one configuration (the first one's networks
        run the batch); each keeps its own window and supervisor, so the
        commands are those of ``[f.act(o) for f, o in zip(followers, observations)]``
        up to floating-point rounding of the batched network.
        """
        if not followers and not observations:
            return []
        frames = batch_frames(followers, observations)
        rn_frames = type(followers[0])._rn_inputs(followers, observations, frames)
        in_view, steering, throttle = followers[0].net.infer_batch(frames, [f.window for f in followers], rn_frames)
        commands = []
        for k, (follower, obs) in enumerate(zip(followers, observations)):
            follower._inferred = (bool(in_view[k]), float(steering[k]), float(throttle[k]))
            try:
                commands.append(follower.act(obs))
            finally:  # an inference act() never reached must not be read by the next tick
                follower._inferred = None
        return commands

    @staticmethod
    def _rn_inputs(followers: Sequence["DnnHierarchyFollower"], observations: Sequence[Observation],
                   frames: np.ndarray) -> np.ndarray | None:
        """What the RN sees of ``frames`` (None: the frames themselves, the paper's; a subclass may mask them)."""
        return None

    def _act(self, obs: Observation) -> Command:
        if self._inferred is None:
            frames = cast(np.ndarray, obs.stereo_frame)[None]  # act() checked the frame
            views, steers, throttles = self.net.infer_batch(frames, [self.window],
                                                            type(self)._rn_inputs([self], [obs], frames))
            inferred = bool(views[0]), float(steers[0]), float(throttles[0])
        else:
            inferred, self._inferred = self._inferred, None
        in_view, steering, throttle = inferred
        command = self.supervisor.step(in_view, steering, throttle, self.control_period_s)
        self.mode = self.supervisor.mode
        return saturate(command)
