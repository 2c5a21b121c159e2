"""MPC at N = 20: every solver configuration on the same replayed problems, and in closed loop.

1. **Solve time.**  ``mpc-v2`` drives random-walk (seed 0) and every solve's
   inputs (parameters and warm start: its own plan advanced by one control
   period) are recorded; each configuration then solves exactly those
   problems (the flat ones get the same points in their layout): ``mpc-v1``'s flat NLP with sqpmethod + qrqp
   and with ipopt; the staged problem (:mod:`followers.ocp.staged`) with
   fatrop, with sqpmethod + HPIPM, with this project's Gauss-Newton SQP +
   HPIPM iterated to convergence, with real-time iterations (``mpc-v2``: up
   to three while the applied control moves) and with a pure one-iteration
   RTI; each without and with compiled code; a plain ``Opti``
   rebuilt every step for reference.  ``mpc-st-v1``'s RTI is timed on its own
   replayed problems (random-walk in a single-track world).  Build times are
   cold (the RTI's JIT into an empty cache; casadi's JIT has no cache) and, for
   the RTI, warm (library in the cache).
2. **Closed loop.**  Each solver, as a follower, on the comparison scenarios
   (the demo's twelve) with ``--seeds`` seeds: success, gap-error RMS, the
   whole ``act`` p50/p99.  Compiled and uncompiled code give the same numbers
   up to floating point, so only one of each pair is driven.
3. **Single-track model.**  Where the kinematic prediction's error grows
   (2 s open-loop prediction of a cornering car whose truth is the
   single-track model) and whether ``mpc-st-v1`` helps in closed loop: both
   MPCs in a single-track world at walking speed and at 1.5x speed (both
   allowed 3 m/s there).

Targets (issue 15): ``mpc-v2`` median <= 0.5 ms, p99 <= 1.5 ms, >= 2x faster
than ``mpc-v1`` in the same run, closed loop no worse; ``mpc-st-v1`` p99 < 10 ms.

Run: ``python -m benchmarks.mpc_solve [--seeds 10] [--workers 2] [--repeats 3]``
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import os
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any, Callable

import numpy as np
from rich.progress import track

import followers
from benchmarks.results import write_section
from eval.episode import metrics
from eval.episode.runner import run_episode
from eval.episode.scenarios import Scenario, get_scenario
from eval.sweep.spec import demo_spec
from followers.mpc import IPOPT_OPTIONS, MpcProblem, MpcSettings, MpcSolution, MpcSolver, pack_guess
from followers.ocp.nlp import StagedNlpSolver
from followers.ocp.rti import RtiSettings, RtiSolver
from followers.ocp.staged import StagedProblem
from vehicle_model.dynamics import single_track
from vehicle_model.integrators import rk4_integrate
from vehicle_model.params import VehicleParams

Inputs = list[tuple[np.ndarray, np.ndarray]]


def single_track_world(scenario: Scenario, speed_scale: float = 1.0) -> Scenario:
    """``scenario`` with the world's car on the single-track model and the pedestrian's speeds scaled."""
    return dataclasses.replace(scenario, vehicle_overrides={**scenario.vehicle_overrides, "model": "single_track"},
                               speed_scale=scenario.speed_scale * speed_scale)


def record(follower_id: str, scenario: Scenario) -> tuple[Any, Inputs]:
    """The follower's problem and every solve's (parameters, initial guess) over one episode."""
    follower = followers.make(follower_id)
    inputs: Inputs = []
    solve = follower.mpc.solve

    def recording(parameters: np.ndarray, guess: np.ndarray, *rest: Any) -> MpcSolution:
        inputs.append((parameters.copy(), guess.copy()))
        return solve(parameters, guess, *rest)

    follower.mpc.solve = recording
    run_episode(follower, scenario, 0)
    return follower.problem, inputs


def flat_inputs(problem: StagedProblem, inputs: Inputs) -> Inputs:
    """Staged guesses as ``mpc-v1``'s flat decision vectors (the same points)."""
    return [(parameters, pack_guess(*problem.unpack(guess))) for parameters, guess in inputs]


def plain_opti_solve(problem: MpcProblem, parameters: np.ndarray, guess: np.ndarray) -> MpcSolution:
    """Build an ``Opti`` from scratch and solve it with ipopt (what a straightforward implementation does)."""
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
    elapsed = time.perf_counter() - started
    return MpcSolution(np.zeros((4, 1)), np.zeros((2, 1)), opti.stats()["success"], elapsed, "", np.zeros(1))


@dataclasses.dataclass
class Timing:
    """One configuration's build time, solve times and usable share."""

    name: str
    build_s: float
    times_s: np.ndarray
    usable: float
    note: str = ""

    def row(self, reference: float | None = None) -> str:
        """Its table row; ``reference``: the median (ms) the speed-up is relative to."""
        median, p99 = np.median(self.times_s) * 1e3, np.percentile(self.times_s, 99) * 1e3
        ratio = f"{reference / median:.1f}x" if reference else ""
        return (f"| {self.name} | {self.build_s:.2f} | {len(self.times_s)} | {median:.3f} | {p99:.3f} | "
                f"{self.usable:.1%} | {ratio} | {self.note} |")


def time_solver(name: str, build: Callable[[], Any], inputs: Inputs, repeats: int, note: str = "") -> Timing:
    started = time.perf_counter()
    solver = build()
    build_s = time.perf_counter() - started
    times, ok = [], 0
    for _ in range(repeats):
        for parameters, guess in inputs:
            sol = solver.solve(parameters, guess)
            times.append(sol.solve_s)
            ok += sol.success
    return Timing(name, build_s, np.array(times), ok / (repeats * len(inputs)), note)


def solve_table(args: argparse.Namespace) -> tuple[str, dict[str, Timing]]:
    problem, staged = record("mpc-v2", get_scenario("random-walk"))
    flat = MpcProblem(problem.settings, problem.vehicle, problem.actuators, problem.camera_offset_m)
    inputs = flat_inputs(problem, staged)
    ipopt = MpcProblem(MpcSettings(solver="ipopt"), flat.vehicle, flat.actuators, flat.camera_offset_m)
    st_problem, st_inputs = record("mpc-st-v1", single_track_world(get_scenario("random-walk")))
    timings: dict[str, Timing] = {}
    cache = tempfile.mkdtemp(prefix="ftl-mpc-bench-")
    os.environ["FTL_CACHE_DIR"] = cache  # cold JIT builds: nothing cached yet
    def fresh(model: str = "kinematic") -> StagedProblem:  # builds then include the symbolic problem
        if model == "kinematic":
            return StagedProblem(flat.settings, flat.vehicle, flat.actuators, flat.camera_offset_m)
        return StagedProblem(st_problem.settings, st_problem.vehicle, st_problem.actuators,
                             st_problem.camera_offset_m, "single_track", st_problem.max_step_s)

    configs: list[tuple[str, Callable[[bool], Any], Inputs, int]] = [
        ("mpc-v1: flat NLP, sqpmethod + qrqp", lambda jit: MpcSolver(flat, jit=jit), inputs, args.repeats),
        ("flat NLP, ipopt", lambda jit: MpcSolver(ipopt, jit=jit), inputs, 1),
        ("staged, fatrop (exact Hessian)", lambda jit: StagedNlpSolver(fresh(), "fatrop", jit), staged, 1),
        ("staged, sqpmethod + HPIPM", lambda jit: StagedNlpSolver(fresh(), "sqpmethod-hpipm", jit), staged, 1),
        ("**mpc-v2**: staged, RTI (1-3 Gauss-Newton SQP steps + HPIPM)",
         lambda jit: RtiSolver(fresh(), RtiSettings(jit=jit), shared=False), staged, args.repeats),
        ("staged, pure RTI (one Gauss-Newton SQP step + HPIPM)",
         lambda jit: RtiSolver(fresh(), RtiSettings(rti_max_iterations=1, jit=jit), shared=False), staged,
         args.repeats),
        ("staged, Gauss-Newton SQP + HPIPM, to convergence (same generated code as the RTI)",
         lambda jit: RtiSolver(fresh(), RtiSettings(iterations="full", jit=jit), shared=False), staged,
         args.repeats),
        ("**mpc-st-v1**: single-track, RTI (1-3 steps)",
         lambda jit: RtiSolver(fresh("single_track"), RtiSettings(jit=jit), shared=False), st_inputs, args.repeats),
    ]
    runs = [(name, build, data, repeats, jit) for name, build, data, repeats in configs for jit in (False, True)]
    for name, build, data, repeats, jit in track(runs, description="solve timings"):
        label = f"{name}{' + JIT' if jit else ''}"
        timings[label] = time_solver(label, functools.partial(build, jit), data, repeats)
    for name, build, data in (("mpc-v2", lambda: RtiSolver(fresh(), RtiSettings(), shared=False), staged),
                              ("mpc-st-v1", lambda: RtiSolver(fresh("single_track"), RtiSettings(), shared=False),
                               st_inputs)):
        warm = time_solver(f"{name} RTI + JIT, library in the cache", build, data[:1], 1)
        timings[warm.name] = warm
    plain = [plain_opti_solve(flat, p, g) for p, g in inputs[:: args.plain_every]]
    timings["plain"] = Timing(f"plain Opti + ipopt rebuilt every step (every {args.plain_every}th problem)",
                              0.0, np.array([s.solve_s for s in plain]), float(np.mean([s.success for s in plain])))
    v1 = float(np.median(timings["mpc-v1: flat NLP, sqpmethod + qrqp"].times_s)) * 1e3
    rows = [t.row(v1) if "cache" not in key else
            f"| {t.name} | {t.build_s:.2f} | | | | | | build only |" for key, t in timings.items()]
    body = (f"Solve time, N = {flat.n}, dt = {flat.settings.step_s} s: the {len(inputs)} solves of mpc-v2 on "
            f"random-walk seed 0 replayed with their warm starts, for every configuration ({args.repeats} passes "
            f"for the fast rows); mpc-st-v1 "
            f"on its own {len(st_inputs)} solves (random-walk, single-track world).  *usable*: converged, or "
            "stopped feasible (iteration cap); for RTI, solved QPs.  *speed-up*: mpc-v1's median / this "
            "median, same run.  *build*: construction from the symbolic problem, with JIT into an empty cache "
            "(casadi's own JIT has none); the last two build rows load the library from the cache.\n\n"
            "| configuration | build [s] | solves | median [ms] | p99 [ms] | usable | speed-up | |\n"
            "|---|---:|---:|---:|---:|---:|---:|---|\n" + "\n".join(rows))
    return body, timings


def _episode(job: tuple[str, str, dict[str, Any], str, float, int]) -> tuple[str, str, float, dict[str, Any]]:
    label, follower_id, params, scenario_id, speed_scale, seed = job
    scenario = get_scenario(scenario_id)
    if speed_scale:
        scenario = single_track_world(scenario, speed_scale)
    traj = run_episode(followers.make(follower_id, **params), scenario, seed)
    return label, scenario_id, speed_scale, metrics.compute_metrics(traj)


def run_jobs(jobs: list, workers: int, desc: str) -> list:
    with ProcessPoolExecutor(workers) as pool:
        return list(track(pool.map(_episode, jobs, chunksize=4), total=len(jobs), description=desc))


def summarise(results: list, key: Callable[[tuple], Any]) -> dict[Any, dict[str, float]]:
    groups: dict[Any, list[dict[str, Any]]] = {}
    for r in results:
        groups.setdefault(key(r), []).append(r[3])
    return {k: {"n": len(v), "success": float(np.mean([m["success"] for m in v])),
                "gap": float(np.mean([m["distance_error_rms_m"] for m in v])),
                "collisions": float(np.sum([m["collisions"] for m in v])),
                "p50": float(np.median([m["compute_ms_p50"] for m in v])),
                "p99": float(np.max([m["compute_ms_p99"] for m in v]))} for k, v in groups.items()}


CLOSED_LOOP = [
    ("mpc-v1 (sqpmethod + qrqp)", "mpc-v1", {}),
    ("mpc-v1, ipopt", "mpc-v1", {"problem": {"solver": "ipopt"}}),
    ("mpc-v2, fatrop", "mpc-v2", {"solver": "fatrop"}),
    ("mpc-v2, sqpmethod + HPIPM", "mpc-v2", {"solver": "sqpmethod-hpipm"}),
    ("mpc-v2, Gauss-Newton SQP to convergence", "mpc-v2", {"rti": {"iterations": "full"}}),
    ("mpc-v2, pure RTI (one iteration a step)", "mpc-v2", {"rti": {"rti_max_iterations": 1}}),
    ("**mpc-v2** (RTI, 1-3 iterations a step)", "mpc-v2", {}),
    ("mpc-st-v1 (RTI, kinematic world)", "mpc-st-v1", {}),
]


def closed_loop_table(args: argparse.Namespace) -> str:
    scenarios = list(demo_spec().scenarios)
    jobs = [(label, fid, params, s, 0.0, seed) for label, fid, params in CLOSED_LOOP for s in scenarios
            for seed in range(args.seeds)]
    stats = summarise(run_jobs(jobs, args.workers, "closed loop"), lambda r: r[0])
    rows = [f"| {label} | {stats[label]['n']} | {stats[label]['success']:.1%} | {stats[label]['gap']:.3f} | "
            f"{stats[label]['collisions']:.0f} | {stats[label]['p50']:.2f} | {stats[label]['p99']:.2f} |"
            for label, _, _ in CLOSED_LOOP]
    return (f"Closed loop on the comparison scenarios ({', '.join(scenarios)}), seeds 0-{args.seeds - 1}: "
            "success share, mean gap-error RMS, collisions, the whole `act` (median of the episodes' p50, "
            "largest p99).\n\n| follower | episodes | success | gap-error RMS [m] | collisions | act p50 [ms] | "
            "act p99 [ms] |\n|---|---:|---:|---:|---:|---:|---:|\n" + "\n".join(rows))


def truth(state: tuple, delta: float, seconds: float, vp: VehicleParams) -> tuple:
    """The single-track car after ``seconds`` at wheel angle ``delta`` (RK4, 2 ms steps)."""
    return rk4_integrate(lambda s, u: single_track(s, u, vp), state, (delta, 0.0), seconds, 0.002)


def prediction_error_table() -> str:
    """Endpoint error of 2 s open-loop predictions of a cornering car whose truth is the single-track model."""
    vp = VehicleParams(model="single_track")
    settings = MpcSettings()
    kin = StagedProblem(settings, VehicleParams(), followers.make("mpc-v2").actuators, 0.3, "kinematic")
    dyn = StagedProblem(settings, vp, kin.actuators, 0.3, "single_track", max_step_s=0.025)
    rows = []
    for speed in (1.0, 2.0, 3.0, 4.0):
        cells = []
        for delta in (0.1, 0.25):
            start = truth((0.0, 0.0, 0.0, speed, 0.0, 0.0), delta, 1.0, vp)  # steady cornering first
            true_end = truth(start, delta, 2.0, vp)
            k, d = tuple(start[:4]), tuple(start)
            for _ in range(20):
                k = kin.predict(k, (delta, 0.0))
                d = dyn.predict(d, (delta, 0.0))
            error = [float(np.hypot(p[0] - true_end[0], p[1] - true_end[1])) for p in (k, d)]
            lateral = speed * float(true_end[4])
            cells.append(f"{lateral:.1f} | {error[0]:.3f} | {error[1]:.1e}")
        rows.append(f"| {speed:.0f} | " + " | ".join(cells) + " |")
    return ("Prediction error over the 2 s horizon (20 x 0.1 s) of a car cornering at constant wheel angle, "
            "truth = the simulator's single-track model (RK4, 2 ms): endpoint position error of mpc-v2's "
            "kinematic prediction and of mpc-st-v1's single-track prediction (RK4, 25 ms sub-steps), with the "
            "lateral acceleration.\n\n| speed [m/s] | a_lat [m/s^2] (0.1 rad) | kinematic [m] | single-track [m] "
            "| a_lat [m/s^2] (0.25 rad) | kinematic [m] | single-track [m] |\n|---:|---:|---:|---:|---:|---:|---:|\n"
            + "\n".join(rows))


def single_track_table(args: argparse.Namespace) -> str:
    scenarios = list(demo_spec().scenarios)
    fast = {"problem": {"max_speed_mps": 3.0}}
    jobs = [(f"{fid}", fid, params, s, scale, seed)
            for scale, params in ((1.0, {}), (1.5, fast)) for fid in ("mpc-v2", "mpc-st-v1")
            for s in scenarios for seed in range(args.seeds)]
    results = run_jobs(jobs, args.workers, "single-track world")
    by_scale = summarise(results, lambda r: (r[0], r[2]))
    by_scenario = summarise(results, lambda r: (r[0], r[2], r[1]))
    rows = []
    for scale in (1.0, 1.5):
        for fid in ("mpc-v2", "mpc-st-v1"):
            st = by_scale[(fid, scale)]
            rows.append(f"| {scale}x{' (v_max 3 m/s)' if scale > 1 else ''} | {fid} | {st['n']} | "
                        f"{st['success']:.1%} | {st['gap']:.3f} | {st['collisions']:.0f} | {st['p99']:.2f} |")
    per = []
    for scale in (1.0, 1.5):
        for s in scenarios:
            a, b = by_scenario[("mpc-v2", scale, s)], by_scenario[("mpc-st-v1", scale, s)]
            per.append(f"| {scale}x | {s} | {a['success']:.0%} / {b['success']:.0%} | "
                       f"{a['gap']:.2f} / {b['gap']:.2f} | {a['collisions']:.0f} / {b['collisions']:.0f} |")
    return (f"Single-track world (the simulator's car on `single_track`), comparison scenarios, seeds "
            f"0-{args.seeds - 1}; at 1.5x the pedestrian's speeds both MPCs may drive 3 m/s.\n\n"
            "| pedestrian speed | follower | episodes | success | gap-error RMS [m] | collisions | act p99 [ms] |\n"
            "|---|---|---:|---:|---:|---:|---:|\n" + "\n".join(rows)
            + "\n\nPer scenario, mpc-v2 / mpc-st-v1:\n\n| speed | scenario | success | gap-error RMS [m] | "
            "collisions |\n|---|---|---:|---:|---:|\n" + "\n".join(per))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="passes over the recorded solves (fast rows)")
    parser.add_argument("--plain-every", type=int, default=8, help="solve every k-th problem with a rebuilt Opti")
    parser.add_argument("--seeds", type=int, default=10, help="closed-loop seeds per scenario")
    parser.add_argument("--workers", type=int, default=2, help="processes for the closed-loop episodes")
    parser.add_argument("--skip-closed-loop", action="store_true", help="solve times and prediction error only")
    args = parser.parse_args()
    parts = []
    solves, _ = solve_table(args)
    parts.append(solves)
    print(solves)
    parts.append(prediction_error_table())
    print(parts[-1])
    if not args.skip_closed_loop:
        for table in (closed_loop_table, single_track_table):
            parts.append(table(args))
            print(parts[-1])
    command = "python -m benchmarks.mpc_solve" + (f" --seeds {args.seeds}" if args.seeds != 10 else "")
    write_section("MPC solve time", command, "\n\n".join(parts))


if __name__ == "__main__":
    main()
