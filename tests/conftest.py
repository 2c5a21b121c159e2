"""Shared fixtures."""

from __future__ import annotations

import pytest

from vehicle_model.pedestrian import Pause, WalkPlan, Waypoint


@pytest.fixture
def straight_plan() -> WalkPlan:
    """A pedestrian 3 m ahead walking east at 1.2 m/s, with a pause."""
    return WalkPlan.from_legs((3.0, 0.0), [Waypoint(9.0, 0.0, 1.2), Pause(2.0), Waypoint(9.0, 4.0, 1.0)])
