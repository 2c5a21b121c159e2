"""MPC solve time at N = 20: built-once sqpmethod vs a plain ipopt Opti rebuilt each step.

The MPC follower drives random-walk (seed 0) and every solve's inputs are
recorded; the same inputs are then solved by (a) the follower's built-once,
expanded sqpmethod/qrqp solver with its warm start, (b) the same NLP built
once for ipopt, and (c) a plain casadi ``Opti`` with ipopt, rebuilt and
solved at every step as a straightforward implementation would.  Targets
(issue 3): (a) median under 1.5 ms and at least 8x faster than (c).

Run: ``python -m benchmarks.mpc_solve [--plain-every 4]``
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import followers
from benchmarks.results import write_section
from eval.episode.runner import run_episode
from eval.episode.scenarios import get_scenario
from followers.mpc import IPOPT_OPTIONS, MpcProblem, MpcSettings, MpcSolver


def record_inputs() -> tuple[MpcProblem, list[tuple[np.ndarray, np.ndarray]]]:
    follower = followers.make("mpc-v1")
    inputs: list[tuple[np.ndarray, np.ndarray]] = []
    solve = follower.mpc.solve

    def recording(parameters: np.ndarray, guess: np.ndarray):
        inputs.append((parameters.copy(), guess.copy()))
        return solve(parameters, guess)

    follower.mpc.solve = recording
    run_episode(follower, get_scenario("random-walk"), 0)
    return follower.problem, inputs


def plain_opti_solve(problem: MpcProblem, parameters: np.ndarray, guess: np.ndarray) -> float:
    """Build an Opti from scratch and solve it with ipopt; wall time in s."""
    import casadi as ca

    started = time.perf_counter()
    opti = ca.Opti()
    w, p = opti.variable(problem.n_variables), opti.parameter(problem.n_parameters)
    residuals, cons = problem.formulate(w, p)
    opti.minimize(ca.sumsqr(residuals))
    for expr, low, high in cons:
        opti.subject_to(opti.bounded(low, expr, high) if low != high else expr == low)
    lbx, ubx = problem.bounds()
    finite = np.isfinite(lbx) | np.isfinite(ubx)
    opti.subject_to(opti.bounded(lbx[finite], w[np.flatnonzero(finite).tolist()], ubx[finite]))
    opti.solver("ipopt", {k: v for k, v in IPOPT_OPTIONS.items() if k != "ipopt"}, IPOPT_OPTIONS["ipopt"])
    opti.set_value(p, parameters)
    opti.set_initial(w, guess)
    opti.solve_limited()
    return time.perf_counter() - started


def time_solver(solver: MpcSolver, inputs, repeats: int) -> tuple[np.ndarray, float]:
    times, ok = [], 0
    for _ in range(repeats):
        for parameters, guess in inputs:
            sol = solver.solve(parameters, guess)
            times.append(sol.solve_s)
            ok += sol.success
    return np.array(times), ok / (repeats * len(inputs))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="passes over the recorded solves")
    parser.add_argument("--plain-every", type=int, default=4, help="solve every k-th input with plain Opti")
    args = parser.parse_args()
    problem, inputs = record_inputs()
    sqp_times, sqp_ok = time_solver(MpcSolver(problem), inputs, args.repeats)
    ipopt_problem = MpcProblem(MpcSettings(solver="ipopt"), problem.vehicle, problem.actuators,
                               problem.camera_offset_m)
    ipopt_times, ipopt_ok = time_solver(MpcSolver(ipopt_problem), inputs, 1)
    plain_times = np.array([plain_opti_solve(problem, p, g) for p, g in inputs[:: args.plain_every]])
    rows = []
    for name, t, ok in (("built once, expanded, sqpmethod + qrqp (mpc-v1)", sqp_times, f"{sqp_ok:.1%}"),
                        ("built once, expanded, ipopt", ipopt_times, f"{ipopt_ok:.1%}"),
                        ("plain Opti + ipopt, rebuilt every step", plain_times, "n/a")):
        rows.append(f"| {name} | {len(t)} | {np.median(t) * 1e3:.2f} | {np.percentile(t, 99) * 1e3:.2f} | {ok} |")
    ratio = np.median(plain_times) / np.median(sqp_times)
    body = (f"N = {problem.n}, dt = {problem.settings.step_s} s; the {len(inputs)} solves of mpc-v1 on "
            "random-walk seed 0, replayed with their warm starts (the plain Opti on every "
            f"{args.plain_every}th).\n\n| solver | solves | median [ms] | p99 [ms] | usable |\n"
            "|---|---:|---:|---:|---:|\n"
            + "\n".join(rows) + f"\n\nPlain Opti / built-once sqpmethod, ratio of medians: **{ratio:.0f}x**.")
    print(body)
    write_section("MPC solve time", "python -m benchmarks.mpc_solve", body)


if __name__ == "__main__":
    main()
