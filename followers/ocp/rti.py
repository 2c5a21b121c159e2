"""Gauss-Newton SQP on the staged problem, one HPIPM QP per iteration; real-time iteration by default.

Each iteration linearises the staged problem (:mod:`followers.ocp.staged`)
at the current iterate ``w``: Gauss-Newton Hessian ``2 J'J`` and gradient
``2 J'r`` of the least-squares cost, the constraints' Jacobian and values;
HPIPM (a Riccati-based interior-point QP solver for exactly this stage
structure) solves for the step ``dw`` and ``w + dw`` is the new iterate (full
step, no line search, as in SQP-RTI).  One casadi function holds the
linearisation and the QP, so a control step costs one call from Python.

- ``"rti"``: real-time iterations from the previous solution shifted by one
  control period (Diehl's real-time iteration, acados' SQP-RTI): the iterate
  improves from step to step while the problem moves.  One iteration per
  step in steady following; a second and third only while the step still
  moves the control about to be applied by more than ``rti_control_tol`` of
  its range (an approach, a sharp turn: pure one-iteration RTI lags there and
  lost 10 points of closed-loop success against ``mpc-v1`` on the comparison
  scenarios; ``python -m benchmarks.mpc_solve``).  A cold start (no recent
  solution) iterates to convergence.
- ``"full"``: iterate until the step is below ``step_tol`` or
  ``max_iterations`` is reached.

A QP that HPIPM does not solve (infeasible linearisation, iteration cap) or
a non-finite step makes the solution unusable; the follower then falls back
as ``mpc-v1`` does (previous plan, then brake).

The linearisation is generated C, compiled once per machine
(:mod:`followers.casadi_jit`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from followers.casadi_jit import JitReport, compile_function
from followers.mpc import MpcSolution, within_bounds
from followers.ocp.staged import StagedProblem
from vehicle_model.validation import require_choice, require_positive

ITERATIONS = ("rti", "full")
#: A QP step that violates its linearised constraints by more than this was not solved (infeasible or stalled).
QP_TOL = 1e-3
HPIPM_MODES = ("speed_abs", "speed", "balance", "robust")


@dataclass(frozen=True)
class RtiSettings:
    """How ``mpc-v2`` and ``mpc-st-v1`` solve their problem.

    Attributes
    ----------
    iterations
        ``"rti"`` (real-time iterations) or ``"full"`` (iterate to convergence).
    rti_max_iterations
        SQP iterations per control step in ``"rti"`` mode at most (1: pure RTI).
    rti_control_tol
        In ``"rti"`` mode, another iteration follows while the step moved the control to be applied
        by more than this share of its range (wheel angle, acceleration) -- in steady following one
        iteration is taken, in a fast transient (an approach, a turn) up to ``rti_max_iterations``.
    max_iterations
        Iteration cap of a full solve and of an RTI cold start.
    step_tol
        A full solve has converged when no component of the step exceeds this.
    jit
        Compile the generated linearisation (falls back to casadi's VM without a compiler).
    hpipm_mode
        HPIPM's preset (``speed_abs`` is its fastest: absolute tolerances, no extra checks).
    hpipm_mu0
        Initial barrier parameter of HPIPM.
    hpipm_tol
        HPIPM's tolerance on the stationarity, equality, inequality and complementarity residuals
        (1e-4: a real-time step needs no more, and it saves a third of HPIPM's iterations; a test
        comparing converged solutions against another solver asks 1e-8).
    hpipm_max_iter
        HPIPM's iteration cap per QP.
    """

    iterations: str = "rti"
    rti_max_iterations: int = 3
    rti_control_tol: float = 0.01
    max_iterations: int = 8
    step_tol: float = 1e-6
    jit: bool = True
    hpipm_mode: str = "speed_abs"
    hpipm_mu0: float = 0.1
    hpipm_tol: float = 1e-4
    hpipm_max_iter: int = 50

    def __post_init__(self) -> None:
        require_choice(self, "iterations", ITERATIONS)
        require_choice(self, "hpipm_mode", HPIPM_MODES)
        require_positive(self, "max_iterations", "rti_max_iterations", "rti_control_tol", "step_tol", "hpipm_mu0",
                         "hpipm_tol", "hpipm_max_iter")

    def hpipm_options(self) -> dict[str, Any]:
        """HPIPM's own options."""
        tol = self.hpipm_tol
        return {"mode": self.hpipm_mode, "mu0": self.hpipm_mu0, "iter_max": self.hpipm_max_iter,
                "res_g_max": tol, "res_b_max": tol, "res_d_max": tol, "res_m_max": tol}


@dataclass(frozen=True)
class _Built:
    """The casadi functions of one problem and solver setting (shared by every solver built for them)."""

    step: Any
    constraints: Any
    lbg: np.ndarray
    ubg: np.ndarray
    jit: JitReport


#: Built functions by (problem key, settings): a sweep or a test makes many followers of one problem.
_BUILT: dict[tuple, _Built] = {}


def linearisation(problem: StagedProblem) -> Any:
    """Casadi function ``(w, p) -> (H, g, A, c)``: what one SQP iteration's QP is made of.

    Gauss-Newton Hessian ``2 J'J`` and gradient ``2 J'r`` of the cost, the
    constraints' Jacobian ``A`` and values ``c``.
    """
    import casadi as ca

    f = problem.formulation
    jac = ca.jacobian(f.residuals, f.w)
    return ca.Function(
        f"ftl_mpc_qp_{problem.model}", [f.w, f.p],
        [2.0 * ca.mtimes(jac.T, jac), 2.0 * ca.mtimes(jac.T, f.residuals), ca.jacobian(f.g, f.w), f.g],
        ["w", "p"], ["h", "g", "a", "c"])


def _build(problem: StagedProblem, settings: RtiSettings) -> _Built:
    import casadi as ca

    f = problem.formulation
    plain = linearisation(problem)
    compiled, jit = compile_function(plain, settings.jit)
    qp = ca.conic("mpc_qp", "hpipm", {"h": plain.sparsity_out("h"), "a": plain.sparsity_out("a")},
                  {**problem.stage_sizes(), "error_on_fail": False, "hpipm": settings.hpipm_options()})
    w, p = ca.MX.sym("w", problem.n_variables), ca.MX.sym("p", problem.n_parameters)
    h, grad, a, c = compiled(w, p)
    lbw, ubw = problem.variable_bounds
    lba, uba, lbx, ubx = ca.DM(f.lbg) - c, ca.DM(f.ubg) - c, ca.DM(lbw) - w, ca.DM(ubw) - w
    sol = qp(h=h, g=grad, a=a, lba=lba, uba=uba, lbx=lbx, ubx=ubx)
    dw, a_dw = sol["x"], ca.mtimes(a, sol["x"])
    # HPIPM's status does not leave an embedded QP: its step's own violation of the linearised
    # constraints tells an infeasible or unsolved QP from a solved one
    violation = ca.mmax(ca.vertcat(ca.fmax(lba - a_dw, 0), ca.fmax(a_dw - uba, 0),
                                   ca.fmax(lbx - dw, 0), ca.fmax(dw - ubx, 0)))
    # every output of the QP is wired out (casadi's HPIPM interface writes them all), the multipliers
    # and cost into a second output that nobody reads; the first is [dw; violation], one conversion
    step = ca.Function("mpc_sqp_step", [w, p], [ca.vertcat(dw, violation),
                                                ca.vertcat(sol["lam_a"], sol["lam_x"], sol["cost"])])
    constraints = ca.Function("mpc_constraints", [f.w, f.p], [f.g])
    return _Built(step, constraints, f.lbg, f.ubg, jit)


class RtiSolver:
    """The staged problem's SQP iteration; :meth:`solve` takes numbers and returns numbers.

    The casadi functions are built once per process for each problem and
    setting and shared by every solver made for them (``shared=False``:
    built for this solver alone).

    Attributes
    ----------
    jit
        How the linearisation is evaluated (:class:`followers.casadi_jit.JitReport`).
    """

    def __init__(self, problem: StagedProblem, settings: RtiSettings | None = None, shared: bool = True) -> None:
        self.problem, self.settings = problem, settings or RtiSettings()
        key = (problem.key, self.settings)
        if not shared:  # a build of its own (the benchmark times builds)
            built = _build(problem, self.settings)
        else:
            if key not in _BUILT:
                _BUILT[key] = _build(problem, self.settings)
            built = _BUILT[key]
        self.step, self.constraints, self.jit = built.step, built.constraints, built.jit
        self.lbg, self.ubg = built.lbg, built.ubg
        self.lbw, self.ubw = problem.variable_bounds
        self._first_control = np.arange(problem.nx, problem.nx + 2)
        self._control_range = self.ubw[self._first_control] - self.lbw[self._first_control]

    def iterate(self, w: np.ndarray, parameters: np.ndarray) -> tuple[np.ndarray, float]:
        """One SQP step from ``w``: the step ``dw`` and its largest violation of the linearised constraints."""
        out = self.step(w, parameters)[0].full().ravel()
        return out[:-1], float(out[-1])

    def feasible(self, w: np.ndarray, parameters: np.ndarray) -> bool:
        """Whether ``w`` satisfies every constraint and bound within ``FEASIBILITY_TOL``."""
        g = np.asarray(self.constraints(w, parameters)).ravel()
        return within_bounds(w, self.lbw, self.ubw) and within_bounds(g, self.lbg, self.ubg)

    def solve(self, parameters: np.ndarray, guess: np.ndarray, iterations: int | None = None) -> MpcSolution:
        """SQP iterations from ``guess`` (a staged decision vector) for one parameter vector.

        Parameters
        ----------
        parameters
            :func:`followers.mpc.pack_parameters` with the model's initial state.
        guess
            Initial iterate (:meth:`StagedProblem.pack`).
        iterations
            A fixed iteration budget; None: the settings' (``"rti"``: up to
            ``rti_max_iterations``, until the applied control settles; ``"full"``:
            up to ``max_iterations``, until the step is below ``step_tol``).

        Returns
        -------
        MpcSolution
            ``status`` is ``"rti"`` (real-time iterations taken, or one fixed iteration),
            ``"converged"``, ``"max-iterations"``, ``"qp-failed"`` or ``"non-finite"``.
        """
        s = self.settings
        rti = iterations is None and s.iterations == "rti"
        budget = iterations if iterations is not None else (s.rti_max_iterations if rti else s.max_iterations)
        started = time.perf_counter()
        w = np.array(guess, dtype=float)
        status, usable = ("rti", True) if rti else ("max-iterations", False)
        for _ in range(budget):
            dw, violation = self.iterate(w, parameters)
            if not (np.all(np.isfinite(dw)) and np.isfinite(violation)):
                status, usable = "non-finite", False
                break
            if violation > QP_TOL:
                status, usable = "qp-failed", False
                break
            w = w + dw
            if rti:
                if np.max(np.abs(dw[self._first_control]) / self._control_range) <= s.rti_control_tol:
                    break
            elif budget == 1:
                status, usable = "rti", True
                break
            elif np.max(np.abs(dw)) <= s.step_tol:
                status, usable = "converged", True
                break
        if status == "max-iterations":
            usable = self.feasible(w, parameters)
        elapsed = time.perf_counter() - started
        states, controls, _ = self.problem.unpack(w)
        return MpcSolution(states, controls, usable, elapsed, status, w)

