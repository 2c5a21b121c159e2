"""Bicycle-model dynamics as pure functions ``f(state, inputs, params)``.

States and inputs are tuples of components, so the same function takes plain
floats (one world), numpy arrays of shape ``(n,)`` (a batch of worlds) or
casadi symbols (the MPC's prediction model).  The reference point is the
centre of mass in both models.

Kinematic bicycle, state ``(x, y, yaw, v)``:
    x, y in m (world frame), yaw in rad, v in m/s.
Single-track, state ``(x, y, yaw, v, yaw_rate, beta)``:
    yaw_rate in rad/s, beta (slip angle at the centre of mass) in rad.
Inputs to both: ``(delta, accel)``, front-wheel angle in rad and
longitudinal acceleration in m/s^2.

The single-track model's linear tyres with longitudinal load transfer follow
Althoff & Wuersching, "CommonRoad: Vehicle Models" (2020), section ST; it is
blended smoothly into the kinematic model at low speed instead of switching
at a hard threshold, so it stays differentiable for the MPC.
"""

from __future__ import annotations

from typing import Any, Callable, Sequence

from vehicle_model.backend import Ops, ops_for
from vehicle_model.params import GRAVITY_MPS2, VehicleParams

State = tuple
Dynamics = Callable[..., tuple]

KINEMATIC_STATE = ("x", "y", "yaw", "v")
SINGLE_TRACK_STATE = ("x", "y", "yaw", "v", "yaw_rate", "beta")


def kinematic_slip_angle(delta: Any, params: VehicleParams, ops: Ops) -> Any:
    """Slip angle at the centre of mass of a kinematic bicycle, rad."""
    return ops.atan(params.cog_to_rear_m / params.wheelbase_m * ops.tan(delta))


def _kinematic_slip_sin_cos(delta: Any, params: VehicleParams, ops: Ops) -> tuple[Any, Any]:
    """``(sin, cos)`` of the kinematic slip angle, without evaluating the angle itself."""
    t = params.cog_to_rear_m / params.wheelbase_m * ops.tan(delta)
    c = 1.0 / ops.sqrt(1.0 + t * t)
    return t * c, c


def kinematic_bicycle(
    state: Sequence[Any], inputs: Sequence[Any], params: VehicleParams, ops: Ops | None = None
) -> State:
    """Time derivative of the kinematic bicycle state.

    Parameters
    ----------
    state
        ``(x [m], y [m], yaw [rad], v [m/s])``.
    inputs
        ``(delta [rad], accel [m/s^2])``.
    params
        Vehicle geometry.
    ops
        Backend; picked from the arguments' types when omitted.

    Returns
    -------
    tuple
        ``(dx/dt, dy/dt, dyaw/dt, dv/dt)``.
    """
    _, _, yaw, v = state
    delta, accel = inputs
    ops = ops or ops_for(v, delta)
    # sin/cos of (yaw + beta) by the addition theorem: two transcendental
    # calls instead of five, which is most of the batched cost.
    sb, cb = _kinematic_slip_sin_cos(delta, params, ops)
    cy, sy = ops.cos(yaw), ops.sin(yaw)
    return (
        v * (cy * cb - sy * sb),
        v * (sy * cb + cy * sb),
        v * sb / params.cog_to_rear_m,
        accel,
    )


def single_track(
    state: Sequence[Any], inputs: Sequence[Any], params: VehicleParams, ops: Ops | None = None
) -> State:
    """Time derivative of the dynamic single-track state (linear tyres).

    Parameters
    ----------
    state
        ``(x [m], y [m], yaw [rad], v [m/s], yaw_rate [rad/s], beta [rad])``.
    inputs
        ``(delta [rad], accel [m/s^2])``.
    params
        Vehicle geometry, mass, inertia and tyres.
    ops
        Backend; picked from the arguments' types when omitted.

    Returns
    -------
    tuple
        The six state derivatives, in the order of ``state``.
    """
    _, _, yaw, v, yaw_rate, beta = state
    delta, accel = inputs
    ops = ops or ops_for(v, delta)
    p = params
    lf, lr, wheelbase = p.cog_to_front_m, p.cog_to_rear_m, p.wheelbase_m
    c_f, c_r = p.cornering_stiffness_front_per_rad, p.cornering_stiffness_rear_per_rad
    mu, h = p.friction_mu, p.cog_height_m

    # Dynamic part, evaluated at a speed kept away from the 1/v singularity.
    vs = ops.fmax(v, p.blend_low_mps)
    load_f = GRAVITY_MPS2 * lr - accel * h
    load_r = GRAVITY_MPS2 * lf + accel * h
    k = mu * p.mass_kg / (p.yaw_inertia_kgm2 * wheelbase)
    d_yaw_rate_dyn = k * (
        -(lf * lf * c_f * load_f + lr * lr * c_r * load_r) * yaw_rate / vs
        + (lr * c_r * load_r - lf * c_f * load_f) * beta
        + lf * c_f * load_f * delta
    )
    d_beta_dyn = (
        (mu / (vs * vs * wheelbase) * (c_r * load_r * lr - c_f * load_f * lf) - 1.0) * yaw_rate
        - mu / (vs * wheelbase) * (c_r * load_r + c_f * load_f) * beta
        + mu / (vs * wheelbase) * c_f * load_f * delta
    )

    # Kinematic part: the values a kinematic bicycle would have now.
    beta_kin = kinematic_slip_angle(delta, p, ops)
    yaw_rate_kin = v * _kinematic_slip_sin_cos(delta, p, ops)[0] / lr
    tau = p.kinematic_relaxation_s

    # Smoothstep weight: 0 below blend_low (kinematic), 1 above blend_high.
    s = ops.clip((v - p.blend_low_mps) / (p.blend_high_mps - p.blend_low_mps), 0.0, 1.0)
    w = s * s * (3.0 - 2.0 * s)
    beta_eff = w * beta + (1.0 - w) * beta_kin
    yaw_rate_eff = w * yaw_rate + (1.0 - w) * yaw_rate_kin
    return (
        v * ops.cos(yaw + beta_eff),
        v * ops.sin(yaw + beta_eff),
        yaw_rate_eff,
        accel,
        w * d_yaw_rate_dyn + (1.0 - w) * (yaw_rate_kin - yaw_rate) / tau,
        w * d_beta_dyn + (1.0 - w) * (beta_kin - beta) / tau,
    )


def dynamics_for(params: VehicleParams) -> Dynamics:
    """The dynamics function that ``params.model`` names."""
    return single_track if params.model == "single_track" else kinematic_bicycle


def state_names(params: VehicleParams) -> tuple[str, ...]:
    """Names of the state components of ``params.model``."""
    return SINGLE_TRACK_STATE if params.model == "single_track" else KINEMATIC_STATE


def initial_state(x: Any, y: Any, yaw: Any, v: Any, params: VehicleParams) -> State:
    """A state of ``params.model`` at the given pose and speed, not turning."""
    if params.model == "single_track":
        zero = 0.0 * v
        return (x, y, yaw, v, zero, zero)
    return (x, y, yaw, v)


def yaw_rate_of(state: Sequence[Any], delta: Any, params: VehicleParams, ops: Ops | None = None) -> Any:
    """Yaw rate of a state under front-wheel angle ``delta``, rad/s."""
    if params.model == "single_track":
        return dynamics_for(params)(state, (delta, 0.0 * state[3]), params, ops)[2]
    ops = ops or ops_for(state[3], delta)
    return state[3] * _kinematic_slip_sin_cos(delta, params, ops)[0] / params.cog_to_rear_m
