"""Shared fixtures."""

from __future__ import annotations

import pytest
from hypothesis import settings

from vehicle_model.pedestrian import Pause, WalkPlan, Waypoint

# no timing assertions in tests: hypothesis's default 200 ms deadline per example failed a CRC property test
# on a loaded machine (two test workers beside a benchmark); speed belongs in benchmarks/
settings.register_profile("ftl", deadline=None)
settings.load_profile("ftl")


@pytest.fixture
def straight_plan() -> WalkPlan:
    """A pedestrian 3 m ahead walking east at 1.2 m/s, with a pause."""
    return WalkPlan.from_legs((3.0, 0.0), [Waypoint(9.0, 0.0, 1.2), Pause(2.0), Waypoint(9.0, 4.0, 1.0)])


@pytest.fixture(scope="session")
def tiny_protocol(tmp_path_factory):
    """The paper's protocol recorded at scale 0.02 (every log 17-35 frames at 64x128), once per session."""
    from eval.learning.protocols import paper_protocol
    from eval.learning.recorder import record_protocol
    from vehicle_model.render import RenderSettings

    out = tmp_path_factory.mktemp("protocol")
    record_protocol(out, paper_protocol(0.02), RenderSettings(), workers=2)
    return out


@pytest.fixture(scope="session")
def tiny_extended(tmp_path_factory):
    """The extended protocol at scale 0.03 (13-52 frames per log), once per session."""
    from eval.learning.protocols import extended_protocol
    from eval.learning.recorder import record_protocol
    from vehicle_model.render import RenderSettings

    out = tmp_path_factory.mktemp("extended")
    record_protocol(out, extended_protocol(0.03), RenderSettings(), workers=2, protocol="extended")
    return out
