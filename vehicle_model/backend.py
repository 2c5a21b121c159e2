"""Elementary functions for scalar, numpy and casadi arguments alike.

The dynamics are written once against an :class:`Ops` namespace, so the
same equations integrate a single world with plain floats (fast: no
tiny-array overhead), thousands of worlds with numpy arrays, and become
the symbolic model of the MPC with casadi symbols.  casadi is imported only
when a casadi argument is seen.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np


@dataclass(frozen=True)
class Ops:
    """Namespace of the elementary functions one backend provides."""

    name: str
    sin: Callable[[Any], Any]
    cos: Callable[[Any], Any]
    tan: Callable[[Any], Any]
    atan: Callable[[Any], Any]
    atan2: Callable[[Any, Any], Any]
    sqrt: Callable[[Any], Any]
    tanh: Callable[[Any], Any]
    exp: Callable[[Any], Any]
    fmin: Callable[[Any, Any], Any]
    fmax: Callable[[Any, Any], Any]

    def clip(self, value: Any, low: Any, high: Any) -> Any:
        """``value`` limited to ``[low, high]``."""
        return self.fmin(self.fmax(value, low), high)


MATH = Ops("math", math.sin, math.cos, math.tan, math.atan, math.atan2, math.sqrt,
           math.tanh, math.exp, min, max)
NUMPY = Ops("numpy", np.sin, np.cos, np.tan, np.arctan, np.arctan2, np.sqrt,
            np.tanh, np.exp, np.fmin, np.fmax)
_CASADI: Ops | None = None


def casadi_ops() -> Ops:
    """The casadi backend (imports casadi on first use)."""
    global _CASADI
    if _CASADI is None:
        import casadi as ca

        _CASADI = Ops("casadi", ca.sin, ca.cos, ca.tan, ca.atan, ca.atan2, ca.sqrt,
                      ca.tanh, ca.exp, ca.fmin, ca.fmax)
    return _CASADI


def ops_for(*values: Any) -> Ops:
    """Pick the backend that fits the given arguments.

    casadi symbols win over numpy arrays, which win over plain numbers.
    """
    found = MATH
    for value in values:
        if type(value).__module__.startswith("casadi"):
            return casadi_ops()
        if isinstance(value, np.ndarray):
            found = NUMPY
    return found
