"""Walk builders: the pedestrian's walks of the built-in scenarios and the recording protocol.

A walk builder is ``build(rng, speed_scale, pedestrian_id) -> WalkPlan``: it
may draw the walk's details from ``rng`` (one draw per episode seed).  The
lap geometry follows the paper's data protocol: a circle in front of the
camera with the clock positions 12 (far side), 3 (right), 6 (near side) and
9 (left).
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from vehicle_model.pedestrian import Leg, Pause, WalkPlan, Waypoint

WalkBuilder = Callable[[np.random.Generator, float, str], WalkPlan]

CIRCLE_NEAR_M = 2.0      # distance from the camera to the circle's 6 o'clock point
CIRCLE_RADIUS_M = 3.0
CLOCK_ANGLES = {12: 0.0, 3: -math.pi / 2, 6: math.pi, 9: math.pi / 2}


def circle_point(angle: float, radius: float) -> tuple[float, float]:
    """The point at ``angle`` (rad, 0 = 12 o'clock) on a circle of ``radius`` (m) about the lap centre, m."""
    return (CIRCLE_NEAR_M + CIRCLE_RADIUS_M + radius * math.cos(angle), radius * math.sin(angle))


def lap_walk(clock: int, clockwise: bool, laps: float = 2) -> WalkBuilder:
    """``laps`` laps of the circle from a clock position (in 10-degree legs), radius and speed drawn per seed.

    The pedestrian stands at the end of the last leg.
    """
    def build(rng: np.random.Generator, speed_scale: float, pedestrian_id: str) -> WalkPlan:
        radius = CIRCLE_RADIUS_M * float(np.clip(1 + 0.05 * rng.standard_normal(), 0.85, 1.15))
        speed = 1.2 * float(np.clip(1 + 0.08 * rng.standard_normal(), 0.75, 1.25))
        a0 = CLOCK_ANGLES[clock]
        step = -math.radians(10) if clockwise else math.radians(10)
        legs = [Waypoint(*circle_point(a0 + k * step, radius), speed) for k in range(1, max(1, round(36 * laps)) + 1)]
        return WalkPlan.from_legs(circle_point(a0, radius), legs, start_delay_s=2.0,
                                  start_heading_rad=a0 + math.copysign(math.pi / 2, step),
                                  speed_scale=speed_scale, pedestrian_id=pedestrian_id)
    return build


def stand_walk(clock: int | None) -> WalkBuilder:
    """The pedestrian stands at a clock position facing a drawn way (None: nobody in the scene)."""
    def build(rng: np.random.Generator, speed_scale: float, pedestrian_id: str) -> WalkPlan:
        point = circle_point(CLOCK_ANGLES[clock if clock is not None else 6], CIRCLE_RADIUS_M)
        heading = float(rng.uniform(-math.pi, math.pi))
        return WalkPlan.from_legs(point, [], start_heading_rad=heading, speed_scale=speed_scale,
                                  vanish_at_s=0.0 if clock is None else math.inf,
                                  pedestrian_id=pedestrian_id)
    return build


def meander(legs_count: int, max_turn_deg: float, lengths_m: tuple[float, float],
             speeds_mps: tuple[float, float], pause_prob: float, pauses_s: tuple[float, float],
             start: tuple[float, float]) -> WalkBuilder:
    """Random straight legs with bounded turns, each followed by a pause with some probability."""
    def build(rng: np.random.Generator, speed_scale: float, pedestrian_id: str) -> WalkPlan:
        (x, y), heading = start, 0.0
        legs: list[Leg] = []
        for _ in range(legs_count):
            heading += float(rng.uniform(-math.radians(max_turn_deg), math.radians(max_turn_deg)))
            length = float(rng.uniform(*lengths_m))
            x, y = x + length * math.cos(heading), y + length * math.sin(heading)
            legs.append(Waypoint(x, y, float(rng.uniform(*speeds_mps))))
            if rng.random() < pause_prob:
                legs.append(Pause(float(rng.uniform(*pauses_s))))
        return WalkPlan.from_legs(start, legs, start_delay_s=1.0, speed_scale=speed_scale,
                                  pedestrian_id=pedestrian_id)
    return build


random_walk = meander(14, 60.0, (2.0, 5.0), (0.8, 1.5), 0.2, (1.0, 3.0), (3.0, 0.0))
stop_and_go = meander(6, 30.0, (3.0, 5.0), (1.0, 1.5), 1.0, (2.0, 4.0), (2.5, 0.0))


def lateral_exit(rng: np.random.Generator, speed_scale: float, pedestrian_id: str) -> WalkPlan:
    """Walks ahead, sidesteps quickly to a drawn side out of view, walks on."""
    side = 1.0 if rng.random() < 0.5 else -1.0
    walk_on = float(rng.uniform(5.0, 7.0))
    legs = [Waypoint(2.5 + walk_on, 0.0, 1.2), Waypoint(2.5 + walk_on + 0.5, side * 3.0, 2.2),
            Waypoint(2.5 + walk_on + 8.5, side * 3.0, 1.2)]
    return WalkPlan.from_legs((2.5, 0.0), legs, start_delay_s=1.0, speed_scale=speed_scale,
                              pedestrian_id=pedestrian_id)


def vanish(rng: np.random.Generator, speed_scale: float, pedestrian_id: str) -> WalkPlan:
    """Walks ahead, turns to a drawn side and leaves the scene for good."""
    side = 1.0 if rng.random() < 0.5 else -1.0
    legs = [Waypoint(10.5, 0.0, 1.2), Waypoint(10.5, side * 3.0, 1.2)]
    probe = WalkPlan.from_legs((2.5, 0.0), legs, start_delay_s=1.0, speed_scale=speed_scale)
    return WalkPlan.from_legs((2.5, 0.0), legs, start_delay_s=1.0, speed_scale=speed_scale,
                              vanish_at_s=probe.duration_s, pedestrian_id=pedestrian_id)
