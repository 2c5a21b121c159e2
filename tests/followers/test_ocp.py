"""mpc-v2 and mpc-st-v1: the staged problem, real-time iterations, the JIT cache, fallbacks, closed loop."""

from __future__ import annotations

import dataclasses
import logging

import numpy as np
import pytest

import followers
from eval.episode import metrics
from eval.episode.runner import run_episode
from eval.episode.scenarios import get_scenario
from followers import casadi_jit as jit
from followers.mpc import MpcProblem, MpcSettings, MpcSolver, goal_points, pack_guess, pack_parameters
from followers.ocp.follower import MpcV2Follower
from followers.ocp.nlp import StagedNlpSolver
from followers.ocp.rti import RtiSettings, RtiSolver, linearisation
from followers.ocp.staged import StagedProblem
from vehicle_model.errors import ConfigError
from vehicle_model.params import ActuatorParams, VehicleParams
from vehicle_model.sensors import Detection, Observation, Odometry

CAMERA_OFFSET_M = 0.3


def staged(model: str = "kinematic", settings: MpcSettings | None = None, **kwargs) -> StagedProblem:
    return StagedProblem(settings or MpcSettings(), VehicleParams(), ActuatorParams(), CAMERA_OFFSET_M, model,
                         **kwargs)


def following_problem(problem: StagedProblem, speed_mps: float = 1.0):
    """Car at the origin heading +x; the pedestrian 3 m ahead, 0.5 m left, walking +x at 1 m/s."""
    n, dt = problem.n, problem.settings.step_s
    t = np.arange(n + 1) * dt
    x0 = np.zeros(problem.n_model)
    x0[3] = speed_mps
    ped = np.column_stack([3.0 + t, np.full(n + 1, 0.5)])
    goal = goal_points(ped, np.array([1.0, 0.0]), x0[:2], 1.5)
    parameters = pack_parameters(x0, ped, goal, np.zeros(2), 1.0)
    states = np.zeros((problem.n_model, n + 1))
    states[0], states[3] = speed_mps * t, speed_mps
    guess = problem.pack(states, np.zeros((2, n)), np.zeros(n), np.zeros(2))
    return x0, ped, goal, parameters, guess


def test_pack_and_unpack_are_inverse_and_lay_out_stages():
    problem = staged()
    rng = np.random.default_rng(0)
    n = problem.n
    states, controls, slack = rng.normal(size=(4, n + 1)), rng.normal(size=(2, n)), rng.normal(size=n)
    w = problem.pack(states, controls, slack, np.array([0.1, -0.2]))
    assert w.shape == (problem.n_variables,)
    back = problem.unpack(w)
    for a, b in zip(back, (states, controls, slack)):
        np.testing.assert_array_equal(a, b)
    stage3 = w[problem.stage_offset(3): problem.stage_offset(3) + problem.nx + problem.nu]
    # stage 3: model state x3, the control before it (u2), then u3 and its slack
    np.testing.assert_array_equal(stage3, np.concatenate([states[:, 3], controls[:, 2], controls[:, 3], slack[3:4]]))
    sizes = problem.stage_sizes()
    assert sum(sizes["nx"]) + sum(sizes["nu"]) == problem.n_variables
    assert sum(sizes["ng"]) + sum(sizes["nx"][1:]) == problem.formulation.g.numel()


def test_staged_cost_equals_mpc_v1_cost_at_v1s_solution():
    """The reformulation keeps v1's objective: at v1's (feasible) solution both costs agree."""
    import casadi as ca

    problem = staged()
    v1 = MpcProblem(problem.settings, problem.vehicle, problem.actuators, CAMERA_OFFSET_M)
    x0, ped, goal, parameters, _ = following_problem(problem)
    n = problem.n
    t = np.arange(n + 1) * 0.1
    guess = pack_guess(np.vstack([t, 0 * t, 0 * t, np.ones(n + 1)]), np.zeros((2, n)), np.zeros(n))
    ref = MpcSolver(v1).solve(parameters, guess)
    assert ref.success
    slack = ref.iterate[4 * (n + 1) + 2 * n:]
    w = problem.pack(ref.states, ref.controls, slack, np.zeros(2))
    f = problem.formulation
    staged_cost = float(ca.Function("c", [f.w, f.p], [ca.sumsqr(f.residuals)])(w, parameters))
    wv, pv = ca.SX.sym("w", v1.n_variables), ca.SX.sym("p", v1.n_parameters)
    v1_cost = float(ca.Function("c", [wv, pv], [ca.sumsqr(v1.formulate(wv, pv)[0])])(ref.iterate, parameters))
    assert staged_cost == pytest.approx(v1_cost, rel=1e-9)
    assert RtiSolver(problem).feasible(w, parameters)


def test_iterated_rti_converges_to_ipopt_on_mpc_v1s_problem():
    """Single real-time iterations on a fixed problem (each from the last result) reach the full solve of v1's NLP."""
    problem = staged()
    solver = RtiSolver(problem, RtiSettings(iterations="rti", hpipm_tol=1e-8))
    x0, ped, goal, parameters, guess = following_problem(problem)
    v1 = MpcProblem(MpcSettings(solver="ipopt"), problem.vehicle, problem.actuators, CAMERA_OFFSET_M)
    n = problem.n
    t = np.arange(n + 1) * 0.1
    ref = MpcSolver(v1).solve(parameters, pack_guess(np.vstack([t, 0 * t, 0 * t, np.ones(n + 1)]),
                                                     np.zeros((2, n)), np.zeros(n)))
    assert ref.success
    w, gaps, steps = guess, [], []
    for _ in range(25):
        sol = solver.solve(parameters, w, iterations=1)
        assert sol.status == "rti" and sol.success
        gaps.append(np.max(np.abs(sol.controls - ref.controls)))
        steps.append(np.max(np.abs(sol.iterate - w)))
        w = sol.iterate
    assert gaps[0] > 1e-2  # one iteration from a poor guess is not the solution ...
    assert steps[-1] < 1e-9  # ... the iterations settle ...
    assert gaps[-1] < 1e-4  # ... on it (within the two interior-point solvers' tolerances)
    full = RtiSolver(problem, RtiSettings(iterations="full", max_iterations=30, hpipm_tol=1e-8)).solve(
        parameters, guess)
    assert full.status == "converged"
    np.testing.assert_allclose(full.controls, sol.controls, atol=1e-6)


def test_single_track_rti_converges_to_fatrop():
    """mpc-st-v1's problem: iterated Gauss-Newton steps (HPIPM) and fatrop's interior point agree."""
    problem = staged("single_track", max_step_s=0.025)
    assert (problem.nx, problem.substeps) == (8, 4)
    _, _, _, parameters, guess = following_problem(problem, speed_mps=1.5)
    # HPIPM's default 1e-6 residual tolerance moves the converged accelerations by ~2e-3 here;
    # 1e-8 makes the QP steps exact enough to compare two solvers
    ours = RtiSolver(problem, RtiSettings(iterations="full", max_iterations=40, hpipm_tol=1e-8)).solve(
        parameters, guess)
    ref = StagedNlpSolver(problem, "fatrop").solve(parameters, guess)
    assert ours.status == "converged" and ref.success
    np.testing.assert_allclose(ours.controls, ref.controls, atol=1e-4)


def test_sqpmethod_with_hpipm_solves_the_staged_problem():
    problem = staged()
    _, _, _, parameters, guess = following_problem(problem)
    ref = RtiSolver(problem, RtiSettings(iterations="full", max_iterations=30, hpipm_tol=1e-8)).solve(
        parameters, guess)
    sol = StagedNlpSolver(problem, "sqpmethod-hpipm", max_iter=30).solve(parameters, guess)
    assert sol.success
    np.testing.assert_allclose(sol.controls, ref.controls, atol=1e-4)


def test_infeasible_problem_is_reported_not_raised():
    """5 m/s with a 2 m/s bound and -2.5 m/s^2 braking: no feasible plan, the QP says so."""
    problem = staged()
    _, _, _, parameters, guess = following_problem(problem, speed_mps=5.0)
    sol = RtiSolver(problem).solve(parameters, guess)
    assert not sol.success
    assert sol.status == "qp-failed"


def observation(t_s: float, speed_mps: float, range_m: float = 2.5) -> Observation:
    return Observation(t_s, Odometry(speed_mps, 0.0), Detection(range_m, 0.05, t_s))


def test_infeasible_step_falls_back_on_the_plan_and_records_the_mode():
    follower = followers.make("mpc-v2")
    follower.reset(0)
    period = follower.control_period_s
    for k in range(20):
        follower.act(observation(k * period, 1.0))
    assert follower.mode == "track"
    cmd = follower.act(observation(20 * period, 5.0))  # odometry claims 5 m/s: infeasible
    assert follower.mode == "plan-fallback"
    assert follower._last.status == "qp-failed"
    assert np.isfinite(cmd.steering) and 0 <= cmd.throttle <= 100
    follower.act(observation(21 * period, 1.0))
    assert follower.mode == "track"


def test_jit_cache_is_reused_and_rebuilt_when_the_problem_changes(tmp_path, monkeypatch):
    monkeypatch.setenv("FTL_CACHE_DIR", str(tmp_path))

    first, report = jit.compile_function(linearisation(staged()))
    assert report.compiled and report.built and report.library.parent == tmp_path / "mpc"
    again, report_again = jit.compile_function(linearisation(staged()))
    assert report_again.compiled and not report_again.built and report_again.library == report.library
    # a bound is a number passed at solve time (same code); a weight is part of the generated code
    _, same_code = jit.compile_function(linearisation(staged(settings=MpcSettings(min_distance_m=1.2))))
    assert not same_code.built and same_code.library == report.library
    _, report_changed = jit.compile_function(linearisation(staged(settings=MpcSettings(w_view=3.0))))
    assert report_changed.built and report_changed.library != report.library
    assert len(list((tmp_path / "mpc").glob("*.so"))) == 2
    _, _, _, parameters, guess = following_problem(staged())
    for ours, plain in zip(first(guess, parameters), linearisation(staged())(guess, parameters)):
        np.testing.assert_allclose(ours.full(), plain.full(), rtol=1e-12, atol=1e-12)


def test_without_a_compiler_the_uncompiled_path_is_used_with_one_notice(tmp_path, monkeypatch, caplog):
    monkeypatch.setenv("FTL_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv("CC", "no-such-compiler-ftl")
    monkeypatch.setattr(jit, "_noticed", set())
    problem = staged(settings=MpcSettings(w_view=2.5))  # a problem no other test compiled
    with caplog.at_level(logging.WARNING, logger="followers.casadi_jit"):
        solver = RtiSolver(problem)
        RtiSolver(staged(settings=MpcSettings(w_view=2.6)))
    assert not solver.jit.compiled and "no-such-compiler-ftl" in solver.jit.reason
    notices = [r for r in caplog.records if r.name == "followers.casadi_jit"]
    assert len(notices) == 1 and "\n" not in notices[0].getMessage()
    assert not list(tmp_path.rglob("*.so"))
    _, _, _, parameters, guess = following_problem(problem)
    compiled = RtiSolver(problem, RtiSettings(jit=False)).solve(parameters, guess)
    sol = solver.solve(parameters, guess)
    assert sol.success
    np.testing.assert_allclose(sol.iterate, compiled.iterate, atol=1e-9)


def test_settings_are_validated():
    with pytest.raises(ConfigError, match=r"RtiSettings.iterations must be one of"):
        RtiSettings(iterations="sometimes")
    with pytest.raises(ConfigError, match=r"prediction model must be one of"):
        staged("unicycle")
    with pytest.raises(ConfigError, match=r"mpc-st-v1.*prediction_max_step_s must be > 0"):
        followers.check_params("mpc-st-v1", {"prediction_max_step_s": 0.0})
    with pytest.raises(ConfigError, match=r"mpc-v2.*solver must be one of .*fatrop"):
        followers.check_params("mpc-v2", {"solver": "qpoases"})


def test_mpc_v2_is_mpc_v1_with_another_solver():
    v1, v2 = followers.make("mpc-v1"), followers.make("mpc-v2")
    assert isinstance(v2, MpcV2Follower)
    assert v2.settings.problem == v1.settings.problem and v2.settings.tracker == v1.settings.tracker
    assert v2.modes == v1.modes


@pytest.mark.parametrize("follower_id, scenario", [("mpc-v2", "lap-ccw-12"), ("mpc-v2", "random-walk"),
                                                   ("mpc-st-v1", "random-walk")])
def test_follows_in_closed_loop(follower_id, scenario):
    world = dataclasses.replace(get_scenario(scenario), vehicle_overrides={"model": "single_track"}) \
        if follower_id == "mpc-st-v1" else get_scenario(scenario)
    traj = run_episode(followers.make(follower_id), world, 0)
    assert metrics.success(traj)
    assert metrics.distance_error_rms_m(traj) < 0.5


def test_rti_takes_extra_iterations_only_while_the_applied_control_moves():
    problem = staged()
    _, _, _, parameters, guess = following_problem(problem)
    optimum = RtiSolver(problem, RtiSettings(iterations="full", max_iterations=30)).solve(parameters, guess)
    single = RtiSolver(problem, RtiSettings(rti_max_iterations=1)).solve(parameters, guess)
    adaptive = RtiSolver(problem, RtiSettings(rti_max_iterations=3)).solve(parameters, guess)
    assert single.status == adaptive.status == "rti"
    error = [np.max(np.abs(s.controls[:, 0] - optimum.controls[:, 0])) for s in (single, adaptive)]
    assert error[1] < 0.5 * error[0]  # a poor guess: the control moved, more iterations were taken
    settled = RtiSolver(problem, RtiSettings(rti_max_iterations=3)).solve(parameters, optimum.iterate)
    one = RtiSolver(problem).solve(parameters, optimum.iterate, iterations=1)
    np.testing.assert_array_equal(settled.iterate, one.iterate)  # at the solution: one iteration, then stop
