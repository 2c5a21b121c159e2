"""Other people in the scene: their scripted walks, and the rule that they wait for a stopped car.

The leader plays its :class:`~vehicle_model.pedestrian.WalkPlan` back by the
world's clock, exactly as before others existed.  Everyone else walks a plan
of their own on a clock of their own: each control period it advances by
one period, unless the car stands still (below :data:`STOPPED_SPEED_MPS`)
and the next step would take the person closer to the car's body than
:data:`WAIT_MARGIN_M` -- then the person waits where they are (speed 0)
until the car moves or the way is clear.  The rule reads only the car's and
the person's states, so it is deterministic.  A person already inside the
margin (the car drove up to them) may step away, never closer.
"""

from __future__ import annotations

import math
from typing import Sequence

from vehicle_model.backend import MATH
from vehicle_model.geometry import body_clearance
from vehicle_model.params import VehicleParams
from vehicle_model.pedestrian import PedestrianState, Walker, WalkPlan

#: Speed below which the car counts as stopped, m/s (the metrics' threshold too).
STOPPED_SPEED_MPS = 0.05
#: Clearance a scripted person keeps from a stopped car's body, m.
WAIT_MARGIN_M = 0.5


class OtherWalker:
    """Plays one other person's plan back on its own clock, waiting for a stopped car.

    Parameters
    ----------
    plan
        The person's walk (its ``pedestrian_id`` is their appearance).
    """

    def __init__(self, plan: WalkPlan) -> None:
        self.plan = plan
        self._ahead = Walker(plan)
        self._radius_m = plan.appearance.body_radius_m
        self.clock_s = 0.0
        self.state = self._ahead.at(0.0)

    def advance(self, period_s: float, car_x: float, car_y: float, car_yaw: float, car_speed: float,
                vehicle: VehicleParams) -> PedestrianState:
        """Move one control period on, or wait; returns the new state.

        Parameters
        ----------
        period_s
            Control period, s.
        car_x, car_y, car_yaw, car_speed
            The car's pose (m, rad) and speed (m/s) at the end of the period.
        vehicle
            The car's dimensions.
        """
        candidate = self._ahead.at(self.clock_s + period_s)
        if car_speed < STOPPED_SPEED_MPS and candidate.present:
            def clearance(p: PedestrianState) -> float:
                return body_clearance(car_x, car_y, car_yaw, p.x, p.y, self._radius_m, vehicle, MATH)

            ahead = clearance(candidate)
            if ahead < WAIT_MARGIN_M and ahead < clearance(self.state):
                s = self.state
                self.state = PedestrianState(s.x, s.y, s.heading, 0.0, s.present, s.distance_m)
                return self.state
        self.clock_s += period_s
        self.state = candidate
        return self.state


def start_overlaps(leader: WalkPlan, others: Sequence[WalkPlan], car_x: float, car_y: float, car_yaw: float,
                   vehicle: VehicleParams) -> list[str]:
    """Problems with where people start: two bodies overlapping, or another person on the car.

    Bodies are discs of each appearance's ``body_radius_m``; ``[]`` means
    every start is clear.  People are named ``leader`` and ``others[i]``.
    The leader's start is checked against the others only (single-person
    scenarios load as they always did).
    """
    people = [("leader", leader)] + [(f"others[{i}]", p) for i, p in enumerate(others)]
    starts = [(name, float(p.xs_m[0]), float(p.ys_m[0]), p.appearance.body_radius_m) for name, p in people]
    problems = []
    for i, (name, x, y, r) in enumerate(starts):
        if name != "leader" and body_clearance(car_x, car_y, car_yaw, x, y, r, vehicle, MATH) <= 0.0:
            problems.append(f"{name} starts on the car (at {x:g}, {y:g})")
        for other, ox, oy, orad in starts[i + 1:]:
            gap = math.hypot(x - ox, y - oy) - r - orad
            if gap < 0.0:
                problems.append(f"{other} starts overlapping {name} (at {ox:g}, {oy:g}; "
                                f"bodies overlap by {-gap:.2f} m)")
    return problems
