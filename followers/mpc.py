"""``mpc-v1``: model predictive following with casadi.

The prediction model is the simulator's own kinematic bicycle
(:func:`vehicle_model.dynamics.kinematic_bicycle`, the same function the
world integrates) with one RK4 step per interval, in multiple-shooting form
over ``N`` intervals of ``dt`` (default 20 x 0.1 s = 2 s).  The tracker's
constant-velocity forecast of the pedestrian enters as a parameter, and from
it the point the target gap behind the pedestrian (along its direction of
walking, or along the line of sight when it stands).

Cost per step: squared distance of the car to that point, squared lateral
offset of the pedestrian from the camera's optical axis (to keep it in view),
control effort and control rate.  Constraints: wheel angle, servo rate,
speed in ``[0, v_max]``, acceleration bounds, and a minimum camera-to-
pedestrian distance (softened by a heavily weighted slack so the problem
stays feasible when the pedestrian walks up to the car).

The NLP is built once, expanded to SX and solved each step by casadi's
``sqpmethod`` with the ``qrqp`` QP solver (``ipopt`` selectable), warm-started
from the previous solution shifted by one step.  A failed or late solve
never stops the loop: the follower applies the previous plan shifted by the
steps since it was made (mode ``plan-fallback``) and, once that is used up,
brakes (mode ``safe-brake``); both are recorded in the trajectory.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, ClassVar, Protocol, Sequence

import numpy as np

from followers.classical import ClassicalFollower, ClassicalSettings
from followers.contract import FollowerSettings
from followers.lost_target import MODES
from followers.tracking import TargetView
from followers.tunables import Tunable
from vehicle_model.actuators import Command, rc_from_steering_angle, throttle_for_acceleration
from vehicle_model.dynamics import kinematic_bicycle
from vehicle_model.errors import ConfigError
from vehicle_model.integrators import rk4_step
from vehicle_model.params import ActuatorParams, VehicleParams
from vehicle_model.sensors import Observation
from vehicle_model.validation import require_choice, require_non_negative, require_positive

SOLVERS = ("sqp", "ipopt")
#: What makes a solve usable (:attr:`MpcSettings.timing`).
TIMINGS = ("deadline", "iterations")


@dataclass(frozen=True)
class MpcSettings:
    """Horizon, weights and limits of the MPC.

    Attributes
    ----------
    horizon_steps, step_s
        ``N`` and ``dt`` of the prediction, - and s.
    w_position
        Weight on the squared distance to the point behind the pedestrian, 1/m^2.
    w_speed
        Weight on the squared difference between the car's speed and the
        pedestrian's, s^2/m^2 (damps the approach from far away).
    w_view
        Weight on the pedestrian's squared offset from the optical axis, 1/m^2.
    w_steer, w_accel
        Weights on the squared wheel angle (1/rad^2) and acceleration (s^4/m^2).
    w_steer_rate, w_accel_rate
        Weights on the squared change of each per step.
    w_slack
        Weight on the minimum-distance slack, 1/m^4.
    max_speed_mps
        Speed bound, m/s.
    min_accel_mps2, max_accel_mps2
        Acceleration bounds, m/s^2.
    min_distance_m
        Minimum camera-to-pedestrian distance, m.
    solver
        ``"sqp"`` (sqpmethod + qrqp) or ``"ipopt"``.
    max_sqp_iter
        Iteration cap of sqpmethod per control step.
    deadline_s
        A solve slower than this counts as late and its result is not used, s
        (``timing = "deadline"``).
    timing
        What makes a solve usable: ``"deadline"`` (the released behaviour:
        converged or capped, and no slower than ``deadline_s`` of wall time,
        so results depend on the machine's load) or ``"iterations"`` (the
        iteration cap alone: same inputs, same commands on any load; the
        benchmark's mode).
    """

    horizon_steps: int = 20
    step_s: float = 0.1
    w_position: float = 1.0
    w_speed: float = 0.5
    w_view: float = 2.0
    w_steer: float = 0.1
    w_accel: float = 0.05
    w_steer_rate: float = 5.0
    w_accel_rate: float = 0.5
    w_slack: float = 1000.0
    max_speed_mps: float = 2.0
    min_accel_mps2: float = -2.5
    max_accel_mps2: float = 2.0
    min_distance_m: float = 0.9
    solver: str = "sqp"
    max_sqp_iter: int = 8
    deadline_s: float = 0.05
    timing: str = "deadline"

    def __post_init__(self) -> None:
        require_positive(self, "horizon_steps", "step_s", "max_speed_mps", "max_accel_mps2",
                         "min_distance_m", "max_sqp_iter", "deadline_s")
        require_non_negative(self, "w_position", "w_speed", "w_view", "w_steer", "w_accel", "w_steer_rate",
                             "w_accel_rate", "w_slack")
        require_choice(self, "solver", SOLVERS)
        require_choice(self, "timing", TIMINGS)
        if self.min_accel_mps2 >= 0:
            raise ConfigError(f"MpcSettings.min_accel_mps2 must be < 0, got {self.min_accel_mps2!r}")


WEIGHTS = ("w_position", "w_speed", "w_view", "w_steer", "w_accel", "w_steer_rate", "w_accel_rate", "w_slack")


def weight_roots(settings: MpcSettings) -> dict[str, float]:
    """Square roots of the cost weights (each residual is scaled by one, the cost is their sum of squares)."""
    return {name: math.sqrt(getattr(settings, name)) for name in WEIGHTS}


def camera_offsets(state: Sequence[Any], pedestrian: Any, camera_offset_m: float) -> tuple[Any, Any, Any]:
    """Pedestrian relative to the camera mount: world-frame ``(dx, dy)`` (m) and lateral offset (m, left +).

    ``state`` starts with ``(x, y, yaw)`` of the centre of mass; the camera
    sits ``camera_offset_m`` ahead of it on the centre line.
    """
    import casadi as ca

    px, py, yaw = state[0], state[1], state[2]
    rel_x = pedestrian[0] - (px + camera_offset_m * ca.cos(yaw))
    rel_y = pedestrian[1] - (py + camera_offset_m * ca.sin(yaw))
    return rel_x, rel_y, -ca.sin(yaw) * rel_x + ca.cos(yaw) * rel_y


def squared_camera_distance(state: Sequence[Any], pedestrian: Any, camera_offset_m: float) -> Any:
    """Squared camera-to-pedestrian distance, m^2 (the minimum-distance constraint's expression)."""
    rel_x, rel_y, _ = camera_offsets(state, pedestrian, camera_offset_m)
    return rel_x ** 2 + rel_y ** 2


def control_residuals(control: Sequence[Any], before: Sequence[Any], sq: dict[str, float]) -> list[Any]:
    """Weighted effort and rate residuals of one control ``(delta, accel)`` after ``before``."""
    return [sq["w_steer"] * control[0], sq["w_accel"] * control[1],
            sq["w_steer_rate"] * (control[0] - before[0]), sq["w_accel_rate"] * (control[1] - before[1])]


def state_residuals(state: Sequence[Any], pedestrian: Any, goal: Any, pedestrian_speed: Any,
                    sq: dict[str, float], camera_offset_m: float) -> list[Any]:
    """Weighted residuals of one predicted state: distance to the goal point, speed match, view offset."""
    _, _, lateral = camera_offsets(state, pedestrian, camera_offset_m)
    return [sq["w_position"] * (state[0] - goal[0]), sq["w_position"] * (state[1] - goal[1]),
            sq["w_speed"] * (state[3] - pedestrian_speed), sq["w_view"] * lateral]


@dataclass
class MpcProblem:
    """Symbols, cost and constraints of one MPC problem (built with casadi).

    ``variables`` stacks the states ``X`` (4 x N+1), controls ``U`` (2 x N)
    and slacks ``S`` (N); ``parameters`` stacks the initial state (4), the
    pedestrian forecast (2 x N+1), the points behind it (2 x N+1), the
    previous control (2) and the pedestrian's speed (1).
    """

    settings: MpcSettings
    vehicle: VehicleParams
    actuators: ActuatorParams
    camera_offset_m: float
    variables: Any = field(init=False)
    parameters: Any = field(init=False)

    @property
    def n(self) -> int:
        """Horizon length ``N``."""
        return self.settings.horizon_steps

    @property
    def n_variables(self) -> int:
        """Length of the decision vector."""
        return 4 * (self.n + 1) + 2 * self.n + self.n

    @property
    def layout(self) -> ParameterLayout:
        """The parameter vector's layout (a 4-element kinematic state)."""
        return ParameterLayout(4, self.n)

    @property
    def n_parameters(self) -> int:
        """Length of the parameter vector."""
        return self.layout.size

    def unpack(self, w: Any) -> tuple[Any, Any, Any]:
        """Split a decision vector into ``X``, ``U``, ``S``."""
        import casadi as ca

        n = self.n
        x = ca.reshape(w[: 4 * (n + 1)], 4, n + 1)
        u = ca.reshape(w[4 * (n + 1): 4 * (n + 1) + 2 * n], 2, n)
        return x, u, w[4 * (n + 1) + 2 * n:]

    def formulate(self, w: Any, p: Any) -> tuple[Any, list[tuple[Any, Any, Any]]]:
        """Cost residuals and ``(expression, lower, upper)`` constraints on ``w`` and ``p``.

        The cost is the sum of squares of the residuals (each already scaled
        by the square root of its weight).  One formulation serves the
        built-once ``nlpsol`` and the rebuilt ``Opti`` of the benchmark.
        """
        import casadi as ca

        s, n = self.settings, self.n
        x, u, slack = self.unpack(w)
        x0, ped, goal, u_prev, ped_speed = self.layout.unpack(p)
        vp = self.vehicle

        def rhs(state: tuple, inputs: tuple) -> tuple:
            return kinematic_bicycle(state, inputs, vp)

        sq = weight_roots(s)
        residuals: list[Any] = []
        cons: list[tuple[Any, Any, Any]] = [(x[:, 0] - x0, 0.0, 0.0)]
        max_rate = self.actuators.servo_rate_radps * s.step_s
        for k in range(n):
            state = tuple(x[i, k] for i in range(4))
            nxt = rk4_step(rhs, state, (u[0, k], u[1, k]), s.step_s)
            cons.append((x[:, k + 1] - ca.vertcat(*nxt), 0.0, 0.0))
            before = u_prev if k == 0 else u[:, k - 1]
            cons.append((u[0, k] - before[0], -max_rate, max_rate))
            residuals += control_residuals((u[0, k], u[1, k]), (before[0], before[1]), sq)
        for k in range(1, n + 1):
            state = tuple(x[i, k] for i in range(4))
            residuals += state_residuals(state, ped[:, k], goal[:, k], ped_speed, sq, self.camera_offset_m)
            residuals.append(sq["w_slack"] * slack[k - 1])
            cons.append((squared_camera_distance(state, ped[:, k], self.camera_offset_m) + slack[k - 1],
                         s.min_distance_m ** 2, ca.inf))
        return ca.vertcat(*residuals), cons

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of the decision vector."""
        s, n = self.settings, self.n
        lx = np.tile([-np.inf, -np.inf, -np.inf, 0.0], n + 1)
        ux = np.tile([np.inf, np.inf, np.inf, s.max_speed_mps], n + 1)
        steer = self.actuators.max_steer_rad
        lu = np.tile([-steer, s.min_accel_mps2], n)
        uu = np.tile([steer, s.max_accel_mps2], n)
        return np.concatenate([lx, lu, np.zeros(n)]), np.concatenate([ux, uu, np.full(n, np.inf)])


IPOPT_OPTIONS = {"print_time": False, "error_on_fail": False,
                 "ipopt": {"print_level": 0, "sb": "yes", "max_iter": 100}}


def solver_options(settings: MpcSettings, gauss_newton_hessian: Any = None) -> tuple[str, dict[str, Any]]:
    """Casadi plugin name and silent options for the chosen solver.

    sqpmethod gets the Gauss-Newton Hessian of the least-squares cost (always
    positive semi-definite, so qrqp needs no convexification; constraint
    curvature is left out, as in real-time iteration schemes); ipopt uses the
    exact Hessian.
    """
    if settings.solver == "ipopt":
        return "ipopt", {"expand": True, **IPOPT_OPTIONS}
    return "sqpmethod", {
        "expand": True, "qpsol": "qrqp", "max_iter": settings.max_sqp_iter, "error_on_fail": False,
        "print_header": False, "print_iteration": False, "print_status": False, "print_time": False,
        "hess_lag": gauss_newton_hessian,
        "qpsol_options": {"print_iter": False, "print_header": False, "print_info": False,
                          "error_on_fail": False},
    }


def gauss_newton_hessian(residuals: Any, w: Any, p: Any, n_constraints: int) -> Any:
    """Casadi Function of the Lagrangian's Hessian as sqpmethod calls it, approximated by 2 J'J."""
    import casadi as ca

    jac = ca.jacobian(residuals, w)
    lam_f, lam_g = ca.SX.sym("lam_f"), ca.SX.sym("lam_g", n_constraints)
    return ca.Function("nlp_hess_l", [w, p, lam_f, lam_g], [2.0 * lam_f * ca.mtimes(jac.T, jac)],
                       ["x", "p", "lam_f", "lam_g"], ["hess_gamma_x_x"])


@dataclass(frozen=True)
class MpcSolution:
    """One solve: states ``(4, N+1)``, controls ``(2, N)``, usable, wall time (s), status.

    ``success`` is true for a converged solve and for one stopped by the
    iteration cap at a point that satisfies every constraint within
    ``FEASIBILITY_TOL`` (the usual real-time compromise: feasible, nearly
    optimal, on time).
    """

    states: np.ndarray
    controls: np.ndarray
    success: bool
    solve_s: float
    status: str
    iterate: np.ndarray


FEASIBILITY_TOL = 1e-4


def within_bounds(values: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> bool:
    """Whether every value is finite and within its bounds up to ``FEASIBILITY_TOL``."""
    return bool(np.all(np.isfinite(values)) and np.all(values >= lower - FEASIBILITY_TOL)
                and np.all(values <= upper + FEASIBILITY_TOL))


class MpcSolver:
    """The MPC problem built once; :meth:`solve` takes numbers and returns numbers.

    ``jit=True`` has casadi compile the NLP's functions with the system C
    compiler at construction (``mpc-v1`` itself runs uncompiled).
    """

    def __init__(self, problem: MpcProblem, jit: bool = False) -> None:
        import casadi as ca

        self.problem = problem
        w = ca.SX.sym("w", problem.n_variables)
        p = ca.SX.sym("p", problem.n_parameters)
        residuals, cons = problem.formulate(w, p)
        g = ca.vertcat(*[c[0] for c in cons])
        self.lbg = np.concatenate([np.full(c[0].numel(), c[1]) for c in cons])
        self.ubg = np.concatenate([np.full(c[0].numel(), c[2]) for c in cons])
        self.lbx, self.ubx = problem.bounds()
        hessian = gauss_newton_hessian(residuals, w, p, g.numel())
        plugin, options = solver_options(problem.settings, hessian)
        if jit:  # casadi compiles the NLP's functions at construction (the benchmark's "+ JIT" rows)
            from followers.casadi_jit import casadi_jit_options

            options.update(casadi_jit_options())
        self.solver: Any = ca.nlpsol(
            "mpc", plugin, {"x": w, "p": p, "f": ca.sumsqr(residuals), "g": g}, options)

    def solve(self, parameters: np.ndarray, guess: np.ndarray, iterations: int | None = None) -> MpcSolution:
        """Solve for one parameter vector from an initial guess of the decision vector.

        ``iterations`` is ignored: the solve runs to the settings' own iteration cap.
        """
        started = time.perf_counter()
        out = self.solver(x0=guess, p=parameters, lbx=self.lbx, ubx=self.ubx, lbg=self.lbg, ubg=self.ubg)
        elapsed = time.perf_counter() - started
        w, g = np.asarray(out["x"]).ravel(), np.asarray(out["g"]).ravel()
        n = self.problem.n
        states = w[: 4 * (n + 1)].reshape(n + 1, 4).T
        controls = w[4 * (n + 1): 4 * (n + 1) + 2 * n].reshape(n, 2).T
        stats = self.solver.stats()
        status = str(stats.get("return_status", "unknown"))
        feasible = within_bounds(w, self.lbx, self.ubx) and within_bounds(g, self.lbg, self.ubg)
        ok = feasible and (bool(stats.get("success", False)) or status == "Maximum_Iterations_Exceeded")
        return MpcSolution(states, controls, ok, elapsed, status, w)


@dataclass(frozen=True)
class ParameterLayout:
    """The one layout of every MPC's parameter vector.

    In order: the model's initial state (``state_size``), the pedestrian's
    forecast and the points behind it (``N+1`` x 2 each, row by row), the
    previous control (2) and the pedestrian's speed (1).  :func:`pack_parameters`
    writes it; :meth:`unpack` reads it back from a casadi symbol.
    """

    state_size: int
    horizon_steps: int

    @property
    def size(self) -> int:
        """Length of the parameter vector."""
        return self.state_size + 4 * (self.horizon_steps + 1) + 3

    def unpack(self, p: Any) -> tuple[Any, Any, Any, Any, Any]:
        """``x0``, forecast ``(2, N+1)``, goal ``(2, N+1)``, previous control ``(2,)`` and speed of ``p``."""
        import casadi as ca

        n, m = self.horizon_steps, self.state_size
        ped = ca.reshape(p[m: m + 2 * (n + 1)], 2, n + 1)
        goal = ca.reshape(p[m + 2 * (n + 1): m + 4 * (n + 1)], 2, n + 1)
        tail = m + 4 * (n + 1)
        return p[0:m], ped, goal, p[tail: tail + 2], p[tail + 2]


def pack_parameters(x0: np.ndarray, pedestrian: np.ndarray, goal: np.ndarray, u_prev: np.ndarray,
                    pedestrian_speed: float) -> np.ndarray:
    """Parameter vector (:class:`ParameterLayout`): x0, forecast and goal points (N+1, 2) each, control, speed."""
    return np.concatenate([x0, pedestrian.ravel(), goal.ravel(), u_prev, [pedestrian_speed]])


class MpcSolverInterface(Protocol):
    """What every MPC solver offers its follower: numbers in, one :class:`MpcSolution` out.

    ``iterations`` caps the solver's iterations for this solve where the
    solver iterates in real time (None: its own default); a solver that
    always solves to its configured limit ignores it.
    """

    def solve(self, parameters: np.ndarray, guess: np.ndarray, iterations: int | None = None) -> MpcSolution:
        """Solve for one parameter vector (:class:`ParameterLayout`) from an initial guess."""
        ...


def pack_guess(states: np.ndarray, controls: np.ndarray, slack: np.ndarray) -> np.ndarray:
    """Decision vector from states (4, N+1), controls (2, N) and slacks (N,)."""
    return np.concatenate([states.T.ravel(), controls.T.ravel(), slack])


def goal_points(pedestrian: np.ndarray, velocity: np.ndarray, car_xy: np.ndarray, distance_m: float,
                min_walking_speed_mps: float = 0.3) -> np.ndarray:
    """Points ``distance_m`` behind each forecast position, along the walking direction.

    When the pedestrian walks slower than ``min_walking_speed_mps`` the
    direction is the line of sight from the car instead.
    """
    speed = float(np.hypot(*velocity))
    if speed >= min_walking_speed_mps:
        direction = np.broadcast_to(velocity / speed, pedestrian.shape)
    else:
        los = pedestrian - car_xy
        direction = los / np.maximum(np.hypot(los[:, 0], los[:, 1]), 1e-6)[:, None]
    return pedestrian - distance_m * direction


@dataclass(frozen=True)
class MpcFollowerSettings(ClassicalSettings):
    """Tunables of ``mpc``: the tracker's and lost-target policy's, and the optimal-control problem's.

    Attributes
    ----------
    problem
        Horizon, weights, limits and solver (:class:`MpcSettings`).
    """

    TUNABLES: ClassVar[dict[str, Tunable]] = {
        "problem.w_position": Tunable(0.2, 5.0, log=True),
        "problem.w_speed": Tunable(0.05, 3.0, log=True),
        "problem.w_view": Tunable(0.2, 10.0, log=True),
        "problem.w_steer_rate": Tunable(0.5, 20.0, log=True),
        "problem.w_accel_rate": Tunable(0.05, 5.0, log=True),
        "problem.min_distance_m": Tunable(0.6, 1.3),
    }

    problem: MpcSettings = field(default_factory=MpcSettings)


class MpcFollower(ClassicalFollower):
    """Model predictive follower (tunables: :class:`MpcFollowerSettings`)."""

    settings_type: ClassVar[type[FollowerSettings]] = MpcFollowerSettings
    settings: MpcFollowerSettings
    modes: ClassVar[tuple[str, ...]] = MODES + ("plan-fallback", "safe-brake")

    def __init__(self, settings: MpcFollowerSettings | None = None, **kwargs: Any) -> None:
        super().__init__(settings, **kwargs)
        self._build_controller()
        self._reset_law()

    #: Settings under which no solve is judged by wall time (the released-settings fingerprint uses them).
    clock_free_overrides: ClassVar[dict[str, Any]] = {"problem": {"deadline_s": 1e9}}

    @property
    def deterministic(self) -> bool:  # type: ignore[override]
        """True only when iterations, not wall time, decide a solve (``problem.timing = "iterations"``)."""
        return self.settings.problem.timing == "iterations"

    def _build_controller(self) -> None:
        """Build the optimal-control problem (``self.problem``) and its solver (``self.mpc``)."""
        self.problem: Any = MpcProblem(self.settings.problem, self.vehicle, self.actuators,
                                       self.camera.forward_offset_m)
        self.mpc: MpcSolverInterface = MpcSolver(self.problem)

    def _reset_law(self) -> None:
        self._plan: MpcSolution | None = None
        self._last: MpcSolution | None = None
        self._plan_age = 0
        self._u_prev = np.zeros(2)

    def _shifted_plan(self, x0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """States and controls to start from.

        The last iterate shifted by one step (even an unusable one is a good
        start) with ``x0`` first, else a constant-speed rollout from ``x0``.
        """
        n, dt = self.problem.n, self.settings.problem.step_s
        if self._last is not None and np.all(np.isfinite(self._last.iterate)):
            x = np.hstack([self._last.states[:, 1:], self._last.states[:, -1:]])
            u = np.hstack([self._last.controls[:, 1:], self._last.controls[:, -1:]])
            x[:, 0] = x0
            return x, u
        t = np.arange(n + 1) * dt
        x = np.vstack([x0[0] + x0[3] * t * math.cos(x0[2]), x0[1] + x0[3] * t * math.sin(x0[2]),
                       np.full(n + 1, x0[2]), np.full(n + 1, x0[3])]
                      + [np.full(n + 1, value) for value in x0[4:]])
        return x, np.zeros((2, n))

    def _model_state(self, obs: Observation, speed_mps: float) -> np.ndarray:
        """Initial state of the prediction model: ``(x, y, yaw, v)`` from the tracker's odometry."""
        odo = self.tracker.odometry
        return np.array([odo.x, odo.y, odo.yaw, speed_mps])

    def _solve(self, parameters: np.ndarray, x0: np.ndarray) -> MpcSolution:
        """One solve from the shifted previous plan."""
        x, u = self._shifted_plan(x0)
        return self.mpc.solve(parameters, pack_guess(x, u, np.zeros(self.problem.n)))

    def _follow(self, obs: Observation, target: TargetView) -> Command:
        s = self.settings.problem
        speed = max(obs.odometry.speed_mps, 0.0)
        x0 = self._model_state(obs, speed)
        ratio = self.control_period_s / s.step_s
        forecast = self.tracker.forecast(obs.t_s, self.problem.n, s.step_s)
        goal = goal_points(forecast, target.velocity, x0[:2], self.target_gap_m + self.camera.forward_offset_m)
        parameters = pack_parameters(x0, forecast, goal, self._u_prev, target.speed_mps)
        solution = self._solve(parameters, x0)
        self._last = solution
        if solution.success and (s.timing == "iterations" or solution.solve_s <= s.deadline_s):
            self._plan, self._plan_age = solution, 0
            delta, accel = solution.controls[:, 0]
        else:
            self._plan_age += 1
            index = int(self._plan_age * ratio)
            if self._plan is None or index >= self.problem.n:
                self.mode = "safe-brake"
                self._u_prev = np.zeros(2)
                return Command(0.0, 0.0)
            self.mode = "plan-fallback"
            delta, accel = self._plan.controls[:, index]
        self._u_prev = np.array([delta, accel])
        return Command(rc_from_steering_angle(float(delta), self.actuators),
                       throttle_for_acceleration(float(accel), speed, self.actuators))
