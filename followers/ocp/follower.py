"""``mpc-v2`` and ``mpc-st-v1``: ``mpc-v1``'s problem at embedded-solver speed, and on the single-track model.

``mpc-v2`` is ``mpc-v1`` (same tracker, forecast, goal points, costs,
limits, kinematic-bicycle prediction and fallbacks) with the problem laid
out stage by stage (:mod:`followers.ocp.staged`) and solved by real-time
iterations with HPIPM (:mod:`followers.ocp.rti`): Gauss-Newton SQP
iterations (one in steady following, up to three in a transient) from the
previous solution advanced by one control period -- interpolated, where
``mpc-v1`` shifts by a whole 0.1 s interval every 1/15 s step, which a full
solve forgives and a real-time iteration does not; a cold start (none yet,
or the law did not run last step) iterates to convergence.  ``rti.iterations="full"`` solves to convergence at
every step instead; ``solver="fatrop"`` or ``"sqpmethod-hpipm"`` hands each
step's problem to casadi's solvers (slower: ``python -m benchmarks.mpc_solve``).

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
from followers.ocp.nlp import PLUGINS, StagedNlpSolver
from followers.ocp.rti import RtiSettings, RtiSolver
from followers.ocp.staged import StagedProblem
from followers.tracking import TargetView
from vehicle_model.actuators import Command
from vehicle_model.backend import MATH
from vehicle_model.dynamics import kinematic_slip_angle
from vehicle_model.sensors import Observation
from vehicle_model.validation import require_choice, require_positive

#: Solvers of the staged problem: this package's Gauss-Newton SQP with HPIPM (real-time or full, per
#: ``rti``), or a full solve by casadi's fatrop or sqpmethod + HPIPM (:mod:`followers.ocp.nlp`).
SOLVERS = ("gauss-newton-hpipm", *PLUGINS)


@dataclass(frozen=True)
class MpcV2FollowerSettings(MpcFollowerSettings):
    """Tunables of ``mpc-v2``: ``mpc-v1``'s and the solver's.

    Attributes
    ----------
    solver
        One of :data:`SOLVERS`.
    rti
        Iteration scheme, code generation and HPIPM's options (:class:`RtiSettings`); the
        casadi solvers take only its ``jit`` (casadi's own compilation, no cache).
    """

    solver: str = "gauss-newton-hpipm"
    rti: RtiSettings = field(default_factory=RtiSettings)

    def __post_init__(self) -> None:
        super().__post_init__()
        require_choice(self, "solver", SOLVERS)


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
        if self.settings.solver == "gauss-newton-hpipm":
            self.mpc = RtiSolver(self.problem, self.settings.rti)
        else:
            self.mpc = StagedNlpSolver(self.problem, self.settings.solver, self.settings.rti.jit)

    def _reset_law(self) -> None:
        super()._reset_law()
        self._last_solve_t: float | None = None
        self._cold = True

    def _follow(self, obs: Observation, target: TargetView) -> Command:
        # no recent solution to iterate from: none yet, a non-finite one, or one from before a gap
        # (the law did not run last control step: the target was lost, searched for, reacquired)
        self._cold = (self._last is None or not np.all(np.isfinite(self._last.iterate))
                      or self._last_solve_t is None or obs.t_s - self._last_solve_t > 1.5 * self.control_period_s)
        command = super()._follow(obs, target)
        self._last_solve_t = obs.t_s
        return command

    def _shifted_plan(self, x0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The last solution advanced by one control period (not one interval), ``x0`` first."""
        last, n = self._last, self.problem.n
        if self._cold or last is None:
            return super()._shifted_plan(x0)
        grid = np.arange(n + 1) + self.control_period_s / self.settings.problem.step_s
        states = np.vstack([np.interp(grid, np.arange(n + 1), row) for row in last.states])
        controls = last.controls[:, np.minimum(np.floor(grid[:-1]).astype(int), n - 1)]
        states[:, 0] = x0
        return states, controls

    def _solve(self, parameters: np.ndarray, x0: np.ndarray) -> MpcSolution:
        x, u = self._shifted_plan(x0)
        guess = self.problem.pack(x, u, np.zeros(self.problem.n), self._u_prev)
        return self.mpc.solve(parameters, guess, self.settings.rti.max_iterations if self._cold else None)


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
