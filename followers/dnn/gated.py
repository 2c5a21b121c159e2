"""The paper's hierarchy with the leader gate on the RN's input: ``dnn-hierarchy-v3``'s follower.

The MCN, the RN and the supervisor are the paper's (with ``dnn-hierarchy-v2``'s
two supervisor departures); the one addition is :mod:`followers.dnn.leader_gate`:
each frame, detector v2 and the leader tracker find the leader, and the RN
sees only the columns around them (the MCN sees the whole frame).  It reads
the car's odometry besides the camera (the tracker's dead reckoning).  With
``gate.enabled`` False it is the paper's hierarchy on the same networks: the
ablation of the departure.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from typing import Any, ClassVar, Sequence

import numpy as np

from followers.contract import FollowerSettings
from followers.dnn.follower import DnnHierarchyFollower, DnnHierarchySettings
from followers.dnn.leader_gate import LeaderGate, LeaderGateSettings, apply_bands
from followers.dnn.supervisor import SupervisorParams
from followers.registry import V2_SUPERVISOR
from vehicle_model.sensors import Observation, Sensor

_LOG = logging.getLogger(__name__)


def _v2_supervisor() -> SupervisorParams:
    """``dnn-hierarchy-v2``'s supervisor (:data:`followers.registry.V2_SUPERVISOR`)."""
    return SupervisorParams(**V2_SUPERVISOR)


@dataclass(frozen=True)
class DnnGatedSettings(DnnHierarchySettings):
    """:class:`DnnHierarchySettings` and the leader gate.

    Attributes
    ----------
    gate
        The leader gate (:class:`~followers.dnn.leader_gate.LeaderGateSettings`; ``enabled`` False: the
        RN sees whole frames).
    """

    supervisor: SupervisorParams = field(default_factory=_v2_supervisor)
    gate: LeaderGateSettings = field(default_factory=LeaderGateSettings)


class DnnGatedFollower(DnnHierarchyFollower):
    """The DNN hierarchy whose RN sees the image around the leader's track only (:class:`DnnGatedSettings`)."""

    settings_type: ClassVar[type[FollowerSettings]] = DnnGatedSettings
    settings: DnnGatedSettings
    sensors: ClassVar[frozenset[Sensor]] = frozenset({Sensor.STEREO_CAMERA, Sensor.ODOMETRY})

    def __init__(self, settings: DnnGatedSettings | None = None, **kwargs: Any) -> None:
        super().__init__(settings, **kwargs)
        self.gate = LeaderGate(self.settings.gate, self.net.input_hw)
        if self.net.rn_leader_gate != self.settings.gate.enabled:
            _LOG.warning("the RN was trained on %s but the gate is %s: it sees inputs it never trained on",
                         "gated frames" if self.net.rn_leader_gate else "whole frames",
                         "on" if self.settings.gate.enabled else "off")

    def _reset(self) -> None:
        super()._reset()
        self.gate.reset()

    @staticmethod
    def _rn_inputs(followers: Sequence[DnnHierarchyFollower], observations: Sequence[Observation],
                   frames: np.ndarray) -> np.ndarray | None:
        """Each follower's frame masked by its own gate (one tracker per episode)."""
        bands = np.concatenate([f.gate.bands(frames[k:k + 1], [obs])  # type: ignore[attr-defined]
                                for k, (f, obs) in enumerate(zip(followers, observations))])
        return apply_bands(frames, bands, followers[0].settings.gate.fill_dn)  # type: ignore[attr-defined]
