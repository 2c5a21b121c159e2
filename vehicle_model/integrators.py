"""Fixed-step Runge-Kutta integration, kept apart from the dynamics.

Works on tuples of components, so floats, numpy arrays and casadi symbols
integrate alike.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Sequence

Rhs = Callable[..., tuple]


def rk4_step(rhs: Rhs, state: tuple, inputs: Sequence[Any], dt: float) -> tuple:
    """One classical fourth-order Runge-Kutta step.

    Parameters
    ----------
    rhs
        ``rhs(state, inputs) -> dstate/dt``; bind parameters with a closure.
    state
        Tuple of state components.
    inputs
        Inputs held constant over the step.
    dt
        Step length, s.
    """
    half = 0.5 * dt
    # list comprehensions, not generators, inside tuple(): the same sums, a tenth less time per step
    k1 = rhs(state, inputs)
    k2 = rhs(tuple([s + half * k for s, k in zip(state, k1)]), inputs)
    k3 = rhs(tuple([s + half * k for s, k in zip(state, k2)]), inputs)
    k4 = rhs(tuple([s + dt * k for s, k in zip(state, k3)]), inputs)
    sixth = dt / 6.0
    return tuple([s + sixth * (a + 2.0 * b + 2.0 * c + d) for s, a, b, c, d in zip(state, k1, k2, k3, k4)])


def substeps(period_s: float, max_step_s: float) -> tuple[int, float]:
    """Number and length of equal sub-steps no longer than ``max_step_s`` filling a period."""
    count = max(1, math.ceil(period_s / max_step_s - 1e-9))
    return count, period_s / count


def rk4_integrate(rhs: Rhs, state: tuple, inputs: Sequence[Any], period_s: float,
                  max_step_s: float) -> tuple:
    """Integrate over ``period_s`` with equal RK4 sub-steps of at most ``max_step_s``."""
    count, dt = substeps(period_s, max_step_s)
    for _ in range(count):
        state = rk4_step(rhs, state, inputs, dt)
    return state
