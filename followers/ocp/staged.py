"""``mpc-v1``'s problem, laid out stage by stage for structure-exploiting solvers.

HPIPM and fatrop solve optimal-control problems whose variables come stage
by stage, ``x0 u0 x1 u1 ... xN``, whose constraints are ``gap0 path0 gap1
path1 ...`` with each gap of the form ``x_{k+1} - F(x_k, u_k)``, and whose
cost and path constraints couple nothing across stages.  ``mpc-v1``'s NLP
(:class:`followers.mpc.MpcProblem`) is rewritten into that form without
changing its solution:

- the state is augmented with the previous control, ``(model state...,
  delta_prev, accel_prev)``, so the control-rate cost and the servo-rate
  limit become stage-local (the standard move, e.g. acados' examples);
- the control is ``(delta, accel, slack)``: the slack of the minimum-distance
  constraint of the *next* state becomes a control of this stage, and that
  constraint is written on ``F(x_k, u_k)``, which equals ``x_{k+1}`` wherever
  the gaps close;
- the initial state (and the previous control) are fixed by an equality path
  constraint of stage 0.

Costs, weights, limits and the prediction model are ``mpc-v1``'s, built
from the same pieces (:func:`followers.mpc.control_residuals`,
:func:`followers.mpc.state_residuals`).  One departure, stated: the speed
bound ``0 <= v <= v_max`` applies to stages 1..N, not to the measured
initial speed, so an odometry reading above ``v_max`` no longer makes the
problem infeasible (v1 bounds ``x0`` too).

The prediction model is the simulator's own dynamics function:
``kinematic_bicycle`` with one RK4 step per interval (as v1), or
``single_track`` with RK4 sub-steps no longer than ``max_step_s`` (its tyre
and relaxation dynamics are too fast for one 0.1 s step).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any, Callable

import numpy as np

from followers.mpc import (
    MpcSettings,
    ParameterLayout,
    control_residuals,
    squared_camera_distance,
    state_residuals,
    weight_roots,
)
from vehicle_model.dynamics import KINEMATIC_STATE, SINGLE_TRACK_STATE, kinematic_bicycle, single_track
from vehicle_model.errors import ConfigError
from vehicle_model.integrators import rk4_integrate, substeps
from vehicle_model.params import ActuatorParams, VehicleParams

#: Prediction model name -> (dynamics function, state names).
MODELS: dict[str, tuple[Callable[..., tuple], tuple[str, ...]]] = {
    "kinematic": (kinematic_bicycle, KINEMATIC_STATE),
    "single_track": (single_track, SINGLE_TRACK_STATE),
}
#: Controls per stage: wheel angle (rad), acceleration (m/s^2), minimum-distance slack (m^2).
N_CONTROLS = 3
#: Finite stand-in for an infinite bound (HPIPM's own default).
INFINITY = 1e8


@dataclass(frozen=True)
class Formulation:
    """The staged NLP in casadi SX: decision vector, parameters, cost residuals, constraints and their bounds."""

    w: Any
    p: Any
    residuals: Any
    g: Any
    lbg: np.ndarray
    ubg: np.ndarray


class StagedProblem:
    """``mpc-v1``'s problem, stage by stage, for one prediction model.

    Parameters
    ----------
    settings
        Horizon, weights and limits (``mpc-v1``'s :class:`MpcSettings`; its
        ``solver`` and ``max_sqp_iter`` are not used here).
    vehicle, actuators
        The car's calibration.
    camera_offset_m
        Camera mount ahead of the centre of mass, m.
    model
        ``"kinematic"`` or ``"single_track"``.
    max_step_s
        Longest RK4 sub-step of the prediction, s (None: one step per interval).
    """

    def __init__(self, settings: MpcSettings, vehicle: VehicleParams, actuators: ActuatorParams,
                 camera_offset_m: float, model: str = "kinematic", max_step_s: float | None = None) -> None:
        if model not in MODELS:
            raise ConfigError(f"prediction model must be one of {sorted(MODELS)}, got {model!r}")
        if max_step_s is not None and max_step_s <= 0:
            raise ConfigError(f"max_step_s must be > 0, got {max_step_s!r}")
        self.settings, self.vehicle, self.actuators = settings, vehicle, actuators
        self.camera_offset_m, self.model = camera_offset_m, model
        self.dynamics, self.state_names = MODELS[model]
        self.max_step_s = max_step_s if max_step_s is not None else settings.step_s
        self.substeps = substeps(settings.step_s, self.max_step_s)[0]

    @property
    def key(self) -> tuple:
        """Everything that defines the problem (equal keys: the same NLP)."""
        return (self.settings, self.vehicle, self.actuators, self.camera_offset_m, self.model, self.max_step_s)

    @property
    def n(self) -> int:
        """Horizon length ``N``."""
        return self.settings.horizon_steps

    @property
    def n_model(self) -> int:
        """States of the prediction model."""
        return len(self.state_names)

    @property
    def nx(self) -> int:
        """States per stage: the model's and the previous control."""
        return self.n_model + 2

    @property
    def nu(self) -> int:
        """Controls per stage."""
        return N_CONTROLS

    @property
    def n_variables(self) -> int:
        """Length of the decision vector."""
        return (self.n + 1) * self.nx + self.n * self.nu

    @property
    def layout(self) -> ParameterLayout:
        """The parameter vector's layout (:class:`followers.mpc.ParameterLayout` with this model's ``x0``)."""
        return ParameterLayout(self.n_model, self.n)

    @property
    def n_parameters(self) -> int:
        """Length of the parameter vector."""
        return self.layout.size

    def stage_sizes(self) -> dict[str, Any]:
        """``N`` and the per-stage ``nx``, ``nu``, ``ng`` (the layout HPIPM and fatrop are told)."""
        n = self.n
        return {"N": n, "nx": [self.nx] * (n + 1), "nu": [self.nu] * n + [0],
                "ng": [self.nx + 2] + [2] * (n - 1) + [0]}

    def stage_offset(self, k: int) -> int:
        """Index of stage ``k``'s first variable (its state; the controls follow)."""
        return k * (self.nx + self.nu)

    def predict(self, state: tuple, control: tuple) -> tuple:
        """The model state one interval ahead (RK4 sub-steps of the simulator's own dynamics)."""
        vp = self.vehicle

        def rhs(s: tuple, u: tuple) -> tuple:
            return self.dynamics(s, u, vp)

        return rk4_integrate(rhs, state, control, self.settings.step_s, self.max_step_s)

    @cached_property
    def formulation(self) -> Formulation:
        """The staged NLP (built once)."""
        import casadi as ca

        s, n, m, nx = self.settings, self.n, self.n_model, self.nx
        sq = weight_roots(s)
        xs = [ca.SX.sym(f"x{k}", nx) for k in range(n + 1)]
        us = [ca.SX.sym(f"u{k}", self.nu) for k in range(n)]
        p = ca.SX.sym("p", self.n_parameters)
        x0, ped, goal, u_prev, ped_speed = self.layout.unpack(p)
        max_rate = self.actuators.servo_rate_radps * s.step_s
        w: list[Any] = []
        residuals: list[Any] = []
        g: list[Any] = []
        lbg: list[float] = []
        ubg: list[float] = []

        def constrain(expr: Any, low: float, high: float) -> None:
            g.append(expr)
            lbg.extend([low] * expr.numel())
            ubg.extend([high] * expr.numel())

        for k in range(n):
            x, u = xs[k], us[k]
            w += [x, u]
            state = tuple(x[i] for i in range(m))
            nxt = self.predict(state, (u[0], u[1]))
            constrain(xs[k + 1] - ca.vertcat(*nxt, u[0], u[1]), 0.0, 0.0)
            if k == 0:
                constrain(x - ca.vertcat(x0, u_prev), 0.0, 0.0)
            constrain(u[0] - x[m], -max_rate, max_rate)
            constrain(squared_camera_distance(nxt, ped[:, k + 1], self.camera_offset_m) + u[2],
                      s.min_distance_m ** 2, INFINITY)
            residuals += control_residuals((u[0], u[1]), (x[m], x[m + 1]), sq)
            residuals.append(sq["w_slack"] * u[2])
            if k > 0:
                residuals += state_residuals(state, ped[:, k], goal[:, k], ped_speed, sq, self.camera_offset_m)
        w.append(xs[n])
        residuals += state_residuals(tuple(xs[n][i] for i in range(m)), ped[:, n], goal[:, n], ped_speed, sq,
                                     self.camera_offset_m)
        return Formulation(ca.vertcat(*w), p, ca.vertcat(*residuals), ca.vertcat(*g),
                           np.array(lbg), np.array(ubg))

    @cached_property
    def variable_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of the decision vector (finite: +-:data:`INFINITY` for none)."""
        s, n = self.settings, self.n
        speed = self.state_names.index("v")
        lx, ux = np.full(self.nx, -INFINITY), np.full(self.nx, INFINITY)
        lx[speed], ux[speed] = 0.0, s.max_speed_mps
        steer = self.actuators.max_steer_rad
        lu = np.array([-steer, s.min_accel_mps2, 0.0])
        uu = np.array([steer, s.max_accel_mps2, INFINITY])
        free = np.full(self.nx, INFINITY)
        lower = [-free, lu] + [lx, lu] * (n - 1) + [lx]
        upper = [free, uu] + [ux, uu] * (n - 1) + [ux]
        return np.concatenate(lower), np.concatenate(upper)

    def pack(self, states: np.ndarray, controls: np.ndarray, slack: np.ndarray, u_prev: np.ndarray) -> np.ndarray:
        """Decision vector from the model's states, controls, slacks and the control before the horizon.

        Shapes: states ``(n_model, N+1)``, controls ``(2, N)``, slacks ``(N,)``, ``u_prev`` ``(2,)``.
        """
        n = self.n
        before = np.hstack([np.asarray(u_prev, float).reshape(2, 1), controls])
        parts: list[np.ndarray] = []
        for k in range(n):
            parts += [states[:, k], before[:, k], controls[:, k], slack[k: k + 1]]
        parts += [states[:, n], before[:, n]]
        return np.concatenate(parts)

    def unpack(self, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Model states ``(n_model, N+1)``, controls ``(2, N)`` and slacks ``(N,)`` of a decision vector."""
        n, m, stride = self.n, self.n_model, self.nx + self.nu
        stages = np.vstack([w[: n * stride].reshape(n, stride)[:, : self.nx],
                            w[n * stride:].reshape(1, self.nx)])
        controls = w[: n * stride].reshape(n, stride)[:, self.nx:]
        return stages[:, :m].T.copy(), controls[:, :2].T.copy(), controls[:, 2].copy()
