"""``creep-v1``: steers toward the detected pedestrian's bearing and creeps forward while it sees them.

A template, not a strategy to compare: copy the package, rename it, and
replace :meth:`Creep._act`.  The settings dataclass is frozen, names its
units, and validates in ``__post_init__``; the follower declares the sensors
it reads and the modes it reports.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from followers import BaseFollower, Command, ConfigError, FollowerSettings, Observation, Sensor, saturate


@dataclass(frozen=True)
class CreepSettings(FollowerSettings):
    """Tunables of ``creep-v1`` (``target_gap_m`` and ``control_rate_hz`` come with the base).

    Attributes
    ----------
    bearing_gain_rc_per_rad
        Steering per radian of bearing to the pedestrian, RC units / rad.
    throttle_rc
        Throttle while the pedestrian is seen and farther than the target gap, RC units.
    """

    bearing_gain_rc_per_rad: float = 120.0
    throttle_rc: float = 25.0

    def __post_init__(self) -> None:
        super().__post_init__()
        if not 0.0 <= self.throttle_rc <= 100.0:
            raise ConfigError(f"CreepSettings.throttle_rc must be in [0, 100], got {self.throttle_rc!r}")


class Creep(BaseFollower):
    """Steers toward the last detection and creeps forward while the gap is open."""

    settings_type: ClassVar[type[FollowerSettings]] = CreepSettings
    settings: CreepSettings
    sensors: ClassVar[frozenset[Sensor]] = frozenset({Sensor.ODOMETRY, Sensor.DETECTOR})
    modes: ClassVar[tuple[str, ...]] = ("track", "wait")

    def _reset(self) -> None:
        self.mode = "wait"

    def _act(self, obs: Observation) -> Command:
        if obs.detection is None:
            self.mode = "wait"
            return Command(0.0, 0.0)
        self.mode = "track"
        s = self.settings
        throttle = s.throttle_rc if obs.detection.range_m > s.target_gap_m else 0.0
        return saturate(Command(s.bearing_gain_rc_per_rad * obs.detection.bearing_rad, throttle))
