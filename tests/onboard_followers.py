"""Misbehaving followers for the onboard tests, loaded by the runtime's workers as ``tests.onboard_followers:X``."""

from __future__ import annotations

import time

from followers.contract import BaseFollower
from vehicle_model.actuators import Command


class CreepsThenRaises(BaseFollower):
    """Creeps forward, then raises on its 4th act (in shadow, when swapped to)."""

    def _reset(self) -> None:
        self.calls = 0

    def _act(self, obs):
        self.calls += 1
        if self.calls >= 4:
            raise RuntimeError("deliberate failure in act")
        return Command(0.0, 10.0)


class HangsAfterWarmup(BaseFollower):
    """Drives forward, then hangs in act from its 30th call on."""

    def _reset(self) -> None:
        self.calls = 0

    def _act(self, obs):
        self.calls += 1
        if self.calls >= 30:
            time.sleep(3600)
        return Command(0.0, 30.0)


class HoldStill(BaseFollower):
    """Holds still at once: the cheapest follower, for runs of many ticks."""

    def _act(self, obs):
        return Command(0.0, 0.0)


class DrivesStraight(BaseFollower):
    """Drives straight on at throttle 35 whatever it sees: into anyone in the way (the safety filter's test)."""

    def _act(self, obs):
        return Command(0.0, 35.0)
