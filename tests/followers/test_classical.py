"""The classical followers: closed-loop behaviour, and each law against an independent reference."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.linalg

import followers
from eval.episode.metrics import compute_metrics
from eval.episode.runner import run_episode
from eval.episode.scenarios import SCENARIOS, get_scenario
from eval.sweep.tuning import benchmark_params
from followers.klancar import reference_on_path
from followers.l_psi import LPsiFollower
from followers.mpc import MpcFollower, MpcProblem, MpcSettings, MpcSolver, goal_points, pack_guess, pack_parameters
from followers.pursuit import gap_lqr_gains
from followers.tracking import TargetView
from vehicle_model.dynamics import kinematic_bicycle
from vehicle_model.integrators import rk4_step
from vehicle_model.params import ActuatorParams, VehicleParams

CLASSICAL = ["pursuit-kf-v1", "mpc-v1", "klancar-v1", "l-psi-v1", "pid-gap-v1"]


def test_all_five_are_registered():
    assert set(CLASSICAL) <= {s.id for s in followers.registered()}


@pytest.mark.parametrize("follower_id", [pytest.param(f, marks=pytest.mark.slow) if f == "mpc-v1" else f
                                         for f in CLASSICAL])
def test_every_named_scenario_runs(follower_id):
    follower = followers.make(follower_id)
    for scenario in SCENARIOS.values():
        scenario = dataclasses.replace(scenario, duration_s=min(scenario.duration_s, 12.0))  # its start: it runs
        traj = run_episode(follower, scenario, 0)
        assert len(traj) == round(scenario.duration_s * 15)


@pytest.mark.parametrize("follower_id", CLASSICAL)
@pytest.mark.parametrize("scenario", ["lap-ccw-12", "random-walk"])
def test_keeps_the_pedestrian_in_view_without_collision(follower_id, scenario):
    # Measured on seeds 0-5 (benchmarks/RESULTS.md has 10): in view 0.89-1.00 for every
    # follower, no collision; the bar below leaves 0.09 of margin.  The MPC runs iteration-capped
    # (the benchmark's mode): with its wall-clock deadline the outcome would depend on the machine's load.
    for seed in range(3):
        follower = followers.make(follower_id, **benchmark_params(follower_id))
        m = compute_metrics(run_episode(follower, get_scenario(scenario), seed))
        assert m["collisions"] == 0, (seed, m)
        assert m["in_view_fraction"] >= 0.8, (seed, m)


@pytest.mark.parametrize("follower_id", CLASSICAL)
def test_vanish_ends_in_an_emergency_stop_at_rest(follower_id):
    traj = run_episode(followers.make(follower_id), get_scenario("vanish"), 1)
    modes = traj.mode_names
    assert "search" in modes and modes[-1] == "stop" and traj.cmd_estop[-1]
    assert traj.vehicle_speed[-1] < 0.05
    m = compute_metrics(traj)
    assert m["success"] and m["emergency_stop"]


def test_lqr_gap_gains_match_the_riccati_solution():
    k, poles = gap_lqr_gains(0.2, 8.0, 2.0, 1.0)
    a = np.array([[0, 1, 0], [0, 0, 1], [0, 0, 0]], float)
    b = np.array([[0], [0], [-1]], float)
    q, r = np.diag([0.2, 8.0, 2.0]), np.array([[1.0]])
    p = scipy.linalg.solve_continuous_are(a, b, q, r)
    np.testing.assert_allclose(k, (np.linalg.solve(r, b.T @ p)).ravel(), rtol=1e-6)
    assert np.all(np.linalg.eigvals(a - b @ k[None, :]).real < 0)
    np.testing.assert_allclose(np.sort_complex(poles), np.sort_complex(np.linalg.eigvals(a - b @ k[None, :])),
                               rtol=1e-6)


def view_of(position, velocity) -> TargetView:
    return TargetView(np.asarray(position, float), np.asarray(velocity, float), 0.0, 0.0, 0.0, 0.0, 0.0)


def test_l_psi_law_holds_formation_exactly_behind_a_walking_leader():
    f = LPsiFollower()
    f.reset(0)
    # car at the origin facing +x, leader walking +x at 1.2 m/s exactly l_d ahead of the camera
    leader = [f.camera.forward_offset_m + f.target_gap_m, 0.0]
    v, omega = f.unicycle_command(view_of(leader, [1.2, 0.0]))
    assert v == pytest.approx(1.2) and omega == pytest.approx(0.0, abs=1e-12)
    # too far behind: faster; leader to the left: turn left
    v_far, _ = f.unicycle_command(view_of([leader[0] + 1.0, 0.0], [1.2, 0.0]))
    assert v_far == pytest.approx(1.2 + f.settings.separation_gain_per_s * 1.0)
    _, omega_left = f.unicycle_command(view_of([leader[0], 0.5], [1.2, 0.0]))
    assert omega_left > 0


def test_klancar_reference_on_a_straight_and_on_a_circular_path():
    t = np.arange(0.0, 3.0, 1 / 15)
    ref = reference_on_path(t, 1.0 + 1.2 * t, 0.5 + 0 * t, t[-1], 2.0)
    assert (ref.x, ref.y, ref.heading, ref.speed, ref.yaw_rate) == pytest.approx(
        (1.0 + 1.2 * t[-1] - 2.0, 0.5, 0.0, 1.2, 0.0), abs=0.03)
    radius, w = 3.0, 0.4  # 1.2 m/s on a 3 m circle: 3 s of it is a 69 deg arc, which a quadratic
    ref = reference_on_path(t, radius * np.sin(w * t), radius * (1 - np.cos(w * t)), t[-1], 1.5)
    assert ref.speed == pytest.approx(1.2, rel=0.05)  # fits to a few percent (measured 3%, 6%)
    assert ref.yaw_rate == pytest.approx(w, rel=0.10)
    cubic = reference_on_path(t, radius * np.sin(w * t), radius * (1 - np.cos(w * t)), t[-1], 1.5, degree=3)
    assert abs(cubic.yaw_rate - w) < abs(ref.yaw_rate - w)
    assert reference_on_path(t[:3], t[:3], t[:3], t[2], 1.0) is None


def test_mpc_prediction_model_is_the_simulators_bicycle():
    # states produced by the simulator's own RK4 of kinematic_bicycle satisfy the MPC's
    # shooting constraints exactly
    import casadi as ca

    settings = MpcSettings()
    problem = MpcProblem(settings, VehicleParams(), ActuatorParams(), 0.3)
    n = problem.n
    controls = np.stack([0.2 * np.sin(np.arange(n) / 3), np.full(n, 0.5)])
    states = [np.array([0.0, 0.0, 0.1, 1.0])]
    for k in range(n):
        nxt = rk4_step(lambda s, u: kinematic_bicycle(s, u, problem.vehicle), tuple(states[-1]),
                       tuple(controls[:, k]), settings.step_s)
        states.append(np.array(nxt))
    x = np.array(states).T
    w, p = ca.SX.sym("w", problem.n_variables), ca.SX.sym("p", problem.n_parameters)
    _, cons = problem.formulate(w, p)
    shooting = ca.Function("g", [w, p], [ca.vertcat(*[c[0] for c in cons[1::2][:n]])])
    params = pack_parameters(x[:, 0], np.zeros((n + 1, 2)), np.zeros((n + 1, 2)), np.zeros(2), 0.0)
    residual = np.asarray(shooting(pack_guess(x, controls, np.zeros(n)), params)).ravel()
    assert np.max(np.abs(residual)) < 1e-12


@pytest.mark.parametrize("solver", ["sqp", "ipopt"])
def test_mpc_solves_a_plain_following_problem_with_either_solver(solver):
    settings = MpcSettings(solver=solver)
    problem = MpcProblem(settings, VehicleParams(), ActuatorParams(), 0.3)
    mpc, n = MpcSolver(problem), problem.n
    x0 = np.array([0.0, 0.0, 0.0, 1.0])
    ped = np.stack([4.0 + 1.2 * np.arange(n + 1) * 0.1, np.zeros(n + 1)], axis=1)
    goal = goal_points(ped, np.array([1.2, 0.0]), x0[:2], 1.8)
    t = np.arange(n + 1) * 0.1
    guess = pack_guess(np.vstack([t, 0 * t, 0 * t, np.ones(n + 1)]), np.zeros((2, n)), np.zeros(n))
    sol = mpc.solve(pack_parameters(x0, ped, goal, np.zeros(2), 1.2), guess)
    assert sol.success, sol.status
    assert sol.controls[1, 0] > 0  # 2.2 m too far: speed up
    assert np.all(np.abs(sol.controls[0]) <= problem.actuators.max_steer_rad + 1e-9)
    assert np.all(sol.states[3] <= settings.max_speed_mps + 1e-6)


def test_a_late_solver_falls_back_to_the_plan_then_brakes_without_crashing():
    follower = MpcFollower(problem=MpcSettings(deadline_s=1e-9))  # every solve is "late"
    traj = run_episode(follower, get_scenario("random-walk"), 0)
    modes = set(traj.mode_names)
    assert "safe-brake" in modes and "track" not in modes
    assert np.all(traj.cmd_throttle[np.array(traj.mode_names) == "safe-brake"] == 0.0)
