"""The pen that draws procedural walks leg by leg, and the arena they stay in.

Shared by the single-person families (:mod:`eval.episode.procedural`) and
the families with other people (:mod:`eval.episode.people_walks`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from followers.contract import DEFAULT_TARGET_GAP_M

#: Fastest leg a generated leader walks, m/s.
MAX_LEADER_SPEED_MPS = 1.8
#: How far ahead of a car holding the target gap a step back must end, m.
STEP_BACK_CLEARANCE_M = 1.0
#: Longest step back toward the car, m.
MAX_STEP_BACK_M = DEFAULT_TARGET_GAP_M - STEP_BACK_CLEARANCE_M
#: The arena ``(x_min, x_max, y_min, y_max)``, m, closed by four walls.
ARENA = (-8.0, 40.0, -16.0, 16.0)
#: Distance every walk keeps from the arena's walls, m.
ARENA_MARGIN_M = 1.5
#: Time the episode runs on after the walk ends, s.
TAIL_S = 4.0
#: Leg length of the polylines that approximate arcs, rad of turn.
ARC_STEP_RAD = math.radians(10.0)
_WALL_RGB = (150, 95, 80)


def arena_walls() -> list[dict[str, Any]]:
    """The four walls closing :data:`ARENA`, as scenario clutter entries."""
    x0, x1, y0, y1 = ARENA
    corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
    return [{"kind": "wall", "at": list(a), "to": list(b), "height": 3.0, "rgb": list(_WALL_RGB)}
            for a, b in zip(corners, corners[1:] + corners[:1])]


class Pen:
    """Draws a walk leg by leg, keeping position and heading (rad)."""

    def __init__(self, x: float, y: float, heading: float = 0.0) -> None:
        self.start = (x, y)
        self.x, self.y, self.heading = x, y, heading
        self.legs: list[dict[str, Any]] = []
        self.time_s = 0.0

    def _to(self, x: float, y: float, speed: float) -> None:
        speed = float(min(speed, MAX_LEADER_SPEED_MPS))
        self.time_s += math.hypot(x - self.x, y - self.y) / speed
        self.x, self.y = x, y
        self.legs.append({"to": [round(x, 3), round(y, 3)], "speed": round(speed, 3)})

    def straight(self, length: float, speed: float) -> None:
        """Walk ``length`` (m) along the heading at ``speed`` (m/s)."""
        self._to(self.x + length * math.cos(self.heading), self.y + length * math.sin(self.heading), speed)

    def turn(self, angle: float) -> None:
        """Turn on the spot by ``angle`` (rad, left positive)."""
        self.heading += angle

    def arc(self, radius: float, angle: float, speed: float) -> None:
        """Turn by ``angle`` (rad, left positive) on a circle of ``radius`` (m), in legs of 10 degrees."""
        steps = max(1, math.ceil(abs(angle) / ARC_STEP_RAD))
        side = math.copysign(1.0, angle)
        cx, cy = self.x - side * radius * math.sin(self.heading), self.y + side * radius * math.cos(self.heading)
        for _ in range(steps):
            self.heading += angle / steps
            self._to(cx + side * radius * math.sin(self.heading), cy - side * radius * math.cos(self.heading), speed)

    def pause(self, seconds: float) -> None:
        """Stand still for ``seconds``."""
        self.time_s += seconds
        self.legs.append({"pause": round(seconds, 3)})

    def back(self, length: float, speed: float) -> None:
        """Step back ``length`` (m) against the heading, still facing forward."""
        self._to(self.x - length * math.cos(self.heading), self.y - length * math.sin(self.heading), speed)

    def sidestep(self, offset: float, speed: float) -> None:
        """Move ``offset`` (m, left positive) across the heading."""
        self._to(self.x - offset * math.sin(self.heading), self.y + offset * math.cos(self.heading), speed)

    def steer_home(self, limit: float = math.radians(70)) -> None:
        """Bring the heading back within ``limit`` of +x (keeps meanders heading away from the car)."""
        wrapped = math.atan2(math.sin(self.heading), math.cos(self.heading))
        self.heading = float(np.clip(wrapped, -limit, limit))
