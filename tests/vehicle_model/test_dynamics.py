"""Analytic checks of the bicycle models and agreement with CommonRoad's reference."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from vehicle_model.backend import MATH, NUMPY
from vehicle_model.dynamics import initial_state, kinematic_bicycle, single_track
from vehicle_model.integrators import rk4_integrate, rk4_step, substeps
from vehicle_model.params import VehicleParams

KIN = VehicleParams(model="kinematic")
ST = VehicleParams(model="single_track")


def simulate(dynamics, state, delta, accel, params, duration, dt=0.005):
    """States at every step of a fixed-input RK4 integration."""
    rhs = lambda s, u: dynamics(s, u, params)  # noqa: E731
    out = [state]
    for _ in range(int(round(duration / dt))):
        state = rk4_step(rhs, state, (delta, accel), dt)
        out.append(state)
    return np.array(out)


def rear_axle(states, params):
    x, y, yaw = states[:, 0], states[:, 1], states[:, 2]
    return x - params.cog_to_rear_m * np.cos(yaw), y - params.cog_to_rear_m * np.sin(yaw)


@pytest.mark.parametrize("delta", [0.1, 0.3, -0.45])
def test_constant_steer_circle_has_radius_wheelbase_over_tan_delta(delta):
    states = simulate(kinematic_bicycle, (0.0, 0.0, 0.0, 1.5), delta, 0.0, KIN, duration=12.0)
    radius = KIN.wheelbase_m / math.tan(abs(delta))
    rx, ry = rear_axle(states, KIN)
    centre = (rx[0], ry[0] + math.copysign(radius, delta))
    distance = np.hypot(rx - centre[0], ry - centre[1])
    np.testing.assert_allclose(distance, radius, rtol=1e-7)
    # and the yaw rate is v / R about the rear axle
    yaw_rate = np.diff(np.unwrap(states[:, 2])) / 0.005
    rear_speed = 1.5 * math.cos(math.atan(KIN.cog_to_rear_m / KIN.wheelbase_m * math.tan(delta)))
    np.testing.assert_allclose(np.abs(yaw_rate), rear_speed / radius, rtol=1e-6)


def test_straight_line_at_constant_speed():
    states = simulate(kinematic_bicycle, (1.0, 2.0, math.pi / 6, 2.0), 0.0, 0.0, KIN, duration=3.0)
    t = np.arange(len(states)) * 0.005
    np.testing.assert_allclose(states[:, 0], 1.0 + 2.0 * t * math.cos(math.pi / 6), atol=1e-9)
    np.testing.assert_allclose(states[:, 1], 2.0 + 2.0 * t * math.sin(math.pi / 6), atol=1e-9)
    np.testing.assert_allclose(states[:, 2], math.pi / 6, atol=1e-12)


def test_constant_acceleration_gives_quadratic_distance():
    states = simulate(kinematic_bicycle, (0.0, 0.0, 0.0, 0.5), 0.0, 0.8, KIN, duration=2.0)
    t = np.arange(len(states)) * 0.005
    np.testing.assert_allclose(states[:, 0], 0.5 * t + 0.4 * t * t, atol=1e-9)


def test_single_track_is_kinematic_below_the_blend_speed():
    v = 0.8 * ST.blend_low_mps
    kin = simulate(kinematic_bicycle, (0.0, 0.0, 0.0, v), 0.3, 0.0, ST, duration=5.0)
    dyn = simulate(single_track, initial_state(0.0, 0.0, 0.0, v, ST), 0.3, 0.0, ST, duration=5.0)
    # the slip angle and yaw rate relax to their kinematic values within ~5 time constants;
    # after that the poses advance identically
    np.testing.assert_allclose(np.diff(dyn[200:, :3], axis=0), np.diff(kin[200:, :3], axis=0), atol=1e-9)


def test_single_track_agrees_with_kinematic_at_low_lateral_acceleration():
    v, delta = 1.0, 0.05
    kin = simulate(kinematic_bicycle, (0.0, 0.0, 0.0, v), delta, 0.0, ST, duration=8.0)
    dyn = simulate(single_track, initial_state(0.0, 0.0, 0.0, v, ST), delta, 0.0, ST, duration=8.0)
    # lateral acceleration v^2 tan(delta)/L = 0.1 m/s^2: tyre slip is tiny, so the steady
    # yaw rate (the turn radius) is within 2% of the kinematic one (slightly understeering,
    # since the rear tyres are stiffer)
    kin_rate = np.diff(kin[-400:, 2]).mean() / 0.005
    assert dyn[-1, 4] == pytest.approx(kin_rate, rel=0.02)
    assert dyn[-1, 4] < kin_rate


def _commonroad_params(params: VehicleParams):
    vm = pytest.importorskip("vehiclemodels.parameters_vehicle2")
    p = vm.parameters_vehicle2()
    p.a, p.b = params.cog_to_front_m, params.cog_to_rear_m
    p.m, p.I_z, p.h_s = params.mass_kg, params.yaw_inertia_kgm2, params.cog_height_m
    p.tire.p_dy1 = params.friction_mu
    p.tire.p_ky1 = -params.cornering_stiffness_front_per_rad * params.friction_mu
    p.steering.min, p.steering.max = -1.0, 1.0
    p.steering.v_min, p.steering.v_max = -10.0, 10.0
    p.longitudinal.v_min, p.longitudinal.v_max = -10.0, 10.0
    p.longitudinal.v_switch, p.longitudinal.a_max = 100.0, 10.0
    return p


@pytest.mark.parametrize("v0, delta, accel", [(2.0, 0.1, 0.0), (1.5, -0.25, 0.4), (2.5, 0.2, -0.5)])
def test_single_track_matches_commonroad_reference(v0, delta, accel):
    from scipy.integrate import solve_ivp
    from vehiclemodels.vehicle_dynamics_st import vehicle_dynamics_st

    # CommonRoad's ST model uses one cornering stiffness for both axles.
    params = dataclasses.replace(ST, cornering_stiffness_rear_per_rad=ST.cornering_stiffness_front_per_rad)
    p = _commonroad_params(params)
    duration = 2.0
    ref = solve_ivp(lambda t, x: vehicle_dynamics_st(x, [0.0, accel], p), (0.0, duration),
                    [0.0, 0.0, delta, v0, 0.0, 0.0, 0.0], rtol=1e-10, atol=1e-12, t_eval=[duration])
    sx, sy, _, v, psi, psi_dot, beta = ref.y[:, -1]
    ours = rk4_integrate(lambda s, u: single_track(s, u, params), initial_state(0.0, 0.0, 0.0, v0, params),
                         (delta, accel), duration, 0.001)
    np.testing.assert_allclose(ours, [sx, sy, psi, v, psi_dot, beta], atol=1e-6)


def test_same_equations_on_floats_arrays_and_casadi():
    ca = pytest.importorskip("casadi")
    state, inputs = (0.3, -0.2, 0.4, 1.7, 0.2, 0.05), (0.12, 0.3)
    scalar = single_track(state, inputs, ST, MATH)
    batch = single_track(tuple(np.array([s, s]) for s in state), tuple(np.array([u, u]) for u in inputs),
                         ST, NUMPY)
    xs, us = ca.SX.sym("x", 6), ca.SX.sym("u", 2)
    f = ca.Function("f", [xs, us], [ca.vertcat(*single_track(tuple(xs[i] for i in range(6)),
                                                               (us[0], us[1]), ST))])
    symbolic = np.array(f(state, inputs)).ravel()
    np.testing.assert_allclose(np.array(batch)[:, 0], scalar, rtol=1e-12)
    np.testing.assert_allclose(symbolic, scalar, rtol=1e-12)


def test_substeps_fill_the_period_without_exceeding_the_step():
    count, dt = substeps(1 / 15, 0.02)
    assert count == 4 and count * dt == pytest.approx(1 / 15) and dt <= 0.02
    assert substeps(0.02, 0.02) == (1, 0.02)
