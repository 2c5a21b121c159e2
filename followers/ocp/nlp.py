"""The staged problem handed whole to a casadi NLP solver: fatrop, or sqpmethod with HPIPM.

These are the full solves the benchmark (``python -m benchmarks.mpc_solve``)
puts beside the real-time iterations of :mod:`followers.ocp.rti`:

- ``"fatrop"``: fatrop's interior-point method for optimal control, told
  the stage structure by ``structure_detection="auto"`` (which needs the
  equality constraints named); exact Hessian;
- ``"sqpmethod-hpipm"``: casadi's SQP with the Gauss-Newton Hessian (as
  ``mpc-v1``) and HPIPM as its QP solver, given the stage sizes.

``jit=True`` makes casadi compile the NLP's functions at construction
(casadi's own JIT: no cache, so the build time is paid by every process).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from followers.casadi_jit import casadi_jit_options
from followers.mpc import MpcSolution, gauss_newton_hessian, within_bounds
from followers.ocp.staged import StagedProblem
from vehicle_model.errors import ConfigError

PLUGINS = ("fatrop", "sqpmethod-hpipm")
#: Statuses of a stop short of the convergence test that still count when the point is feasible:
#: the iteration cap (as mpc-v1), and sqpmethod's step shrinking to nothing (HPIPM's inexact QP
#: solutions keep its dual test from passing at the solution).
STOPPED_FEASIBLE = ("Maximum_Iterations_Exceeded", "Search_Direction_Becomes_Too_Small")
_QUIET_SQP = {"print_header": False, "print_iteration": False, "print_status": False}


class StagedNlpSolver:
    """A full NLP solve of the staged problem with one of :data:`PLUGINS`."""

    def __init__(self, problem: StagedProblem, plugin: str, jit: bool = False, max_iter: int | None = None) -> None:
        import casadi as ca

        if plugin not in PLUGINS:
            raise ConfigError(f"plugin must be one of {list(PLUGINS)}, got {plugin!r}")
        self.problem = problem
        if max_iter is None:  # sqpmethod gets mpc-v1's cap; an interior-point method needs more
            max_iter = problem.settings.max_sqp_iter if plugin == "sqpmethod-hpipm" else 50
        f = problem.formulation
        nlp = {"x": f.w, "p": f.p, "f": ca.sumsqr(f.residuals), "g": f.g}
        options: dict[str, Any] = {"expand": True, "print_time": False, "error_on_fail": False}
        if jit:
            options.update(casadi_jit_options())
        if plugin == "fatrop":
            equality = [bool(v) for v in f.lbg == f.ubg]
            options.update({"structure_detection": "auto", "equality": equality,
                            "fatrop": {"print_level": 0, "max_iter": max_iter}})
            self.solver: Any = ca.nlpsol("mpc_fatrop", "fatrop", nlp, options)
        else:
            options.update({**_QUIET_SQP, "qpsol": "hpipm", "max_iter": max_iter,
                            "hess_lag": gauss_newton_hessian(f.residuals, f.w, f.p, f.g.numel()),
                            "qpsol_options": {**problem.stage_sizes(), "error_on_fail": False,
                                              "hpipm": {"mode": "speed_abs"}}})
            self.solver = ca.nlpsol("mpc_sqp_hpipm", "sqpmethod", nlp, options)
        self.lbg, self.ubg = f.lbg, f.ubg
        self.lbw, self.ubw = problem.variable_bounds

    def solve(self, parameters: np.ndarray, guess: np.ndarray, iterations: int | None = None) -> MpcSolution:
        """Solve for one parameter vector from a staged initial guess (``iterations`` ignored: full solves)."""
        started = time.perf_counter()
        out = self.solver(x0=guess, p=parameters, lbx=self.lbw, ubx=self.ubw, lbg=self.lbg, ubg=self.ubg)
        elapsed = time.perf_counter() - started
        w, g = np.asarray(out["x"]).ravel(), np.asarray(out["g"]).ravel()
        stats = self.solver.stats()
        feasible = within_bounds(w, self.lbw, self.ubw) and within_bounds(g, self.lbg, self.ubg)
        status = str(stats.get("return_status", "unknown"))
        ok = feasible and (bool(stats.get("success", False)) or status in STOPPED_FEASIBLE)
        states, controls, _ = self.problem.unpack(w)
        return MpcSolution(states, controls, ok, elapsed, status, w)
