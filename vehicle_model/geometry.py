"""Planar geometry shared by the world, the sensors and the metrics."""

from __future__ import annotations

import math
from typing import Any

from vehicle_model.backend import Ops, ops_for
from vehicle_model.params import VehicleParams


def wrap_angle(angle: Any) -> Any:
    """Angle wrapped to [-pi, pi), rad (floats and numpy arrays)."""
    return angle - 2.0 * math.pi * ((angle + math.pi) // (2.0 * math.pi))


def body_clearance(x: Any, y: Any, yaw: Any, px: Any, py: Any, radius_m: Any,
                   params: VehicleParams, ops: Ops | None = None) -> Any:
    """Gap between the vehicle's rectangular body and a disc (the pedestrian), m.

    The body is a ``length_m`` x ``width_m`` rectangle centred on the centre of
    mass; negative values mean overlap (a collision).
    """
    ops = ops or ops_for(x, px)
    c, s = ops.cos(yaw), ops.sin(yaw)
    dx, dy = px - x, py - y
    along, across = abs(c * dx + s * dy) - params.length_m / 2.0, abs(-s * dx + c * dy) - params.width_m / 2.0
    outside = ops.sqrt(ops.fmax(along, 0.0) ** 2 + ops.fmax(across, 0.0) ** 2)
    inside = ops.fmin(ops.fmax(along, across), 0.0)
    return outside + inside - radius_m
