"""``mpc-v2`` and ``mpc-st-v1``: ``mpc-v1``'s problem at embedded-solver speed, and on the single-track model.

``mpc-v2`` is ``mpc-v1`` (same tracker, forecast, goal points, costs,
limits, kinematic-bicycle prediction and fallbacks) with the problem laid
out stage by stage (:mod:`followers.ocp.staged`) and solved by real-time
iterations with HPIPM (:mod:`followers.ocp.rti`): one Gauss-Newton SQP
iteration per control step from the shifted previous solution; a cold start
iterates to convergence.  ``rti.iterations="full"`` solves to convergence at
every step instead.

``mpc-st-v1`` predicts with the simulator's dynamic single-track model
(tyre slip, longitudinal load transfer; :func:`vehicle_model.dynamics.single_track`)
in RK4 sub-steps of at most ``prediction_max_step_s``.  Its initial state
adds the yaw rate (from odometry) and the slip angle, which no sensor
measures: it is taken as the kinematic slip angle of the wheel angle last
commanded (exact at low speed, where the model is kinematic).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from followers.contract import FollowerSettings
from followers.mpc import MpcFollower, MpcFollowerSettings, MpcSolution
from followers.ocp.rti import RtiSettings, RtiSolver
from followers.ocp.staged import StagedProblem
from vehicle_model.backend import MATH
from vehicle_model.dynamics import kinematic_slip_angle
from vehicle_model.sensors import Observation
from vehicle_model.validation import require_positive


@dataclass(frozen=True)
class MpcV2FollowerSettings(MpcFollowerSettings):
    """Tunables of ``mpc-v2``: ``mpc-v1``'s and the solver's.

    Attributes
    ----------
    rti
        Iteration scheme, code generation and HPIPM's options (:class:`RtiSettings`).
    """

    rti: RtiSettings = field(default_factory=RtiSettings)


class MpcV2Follower(MpcFollower):
    """``mpc-v1``'s problem, stage by stage, in real-time iterations (tunables: :class:`MpcV2FollowerSettings`)."""

    settings_type: ClassVar[type[FollowerSettings]] = MpcV2FollowerSettings
    settings: MpcV2FollowerSettings
    #: Prediction model of :class:`StagedProblem`.
    prediction_model: ClassVar[str] = "kinematic"

    def _prediction_max_step_s(self) -> float | None:
        return None

    def _build_controller(self) -> None:
        self.problem: Any = StagedProblem(self.settings.problem, self.vehicle, self.actuators,
                                          self.camera.forward_offset_m, self.prediction_model,
                                          self._prediction_max_step_s())
        self.mpc: Any = RtiSolver(self.problem, self.settings.rti)

    def _solve(self, parameters: np.ndarray, x0: np.ndarray) -> MpcSolution:
        x, u = self._shifted_plan(x0)
        guess = self.problem.pack(x, u, np.zeros(self.problem.n), self._u_prev)
        cold = self._last is None or not np.all(np.isfinite(self._last.iterate))
        return self.mpc.solve(parameters, guess, self.settings.rti.max_iterations if cold else None)


@dataclass(frozen=True)
class SingleTrackMpcFollowerSettings(MpcV2FollowerSettings):
    """Tunables of ``mpc-st-v1``: ``mpc-v2``'s and the prediction's sub-step.

    Attributes
    ----------
    prediction_max_step_s
        Longest RK4 sub-step of the single-track prediction, s (its tyre
        dynamics are faster than the 0.1 s interval).
    """

    prediction_max_step_s: float = 0.025

    def __post_init__(self) -> None:
        super().__post_init__()
        require_positive(self, "prediction_max_step_s")


class SingleTrackMpcFollower(MpcV2Follower):
    """MPC on the dynamic single-track model (tunables: :class:`SingleTrackMpcFollowerSettings`)."""

    settings_type: ClassVar[type[FollowerSettings]] = SingleTrackMpcFollowerSettings
    settings: SingleTrackMpcFollowerSettings
    prediction_model: ClassVar[str] = "single_track"

    def _prediction_max_step_s(self) -> float | None:
        return self.settings.prediction_max_step_s

    def _model_state(self, obs: Observation, speed_mps: float) -> np.ndarray:
        odo = self.tracker.odometry
        beta = kinematic_slip_angle(float(self._u_prev[0]), self.vehicle, MATH)
        return np.array([odo.x, odo.y, odo.yaw, speed_mps, obs.odometry.yaw_rate_radps, beta])
