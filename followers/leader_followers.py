"""New versions of the classical followers that keep *the* leader among other people.

``pursuit-kf-v2``, ``pid-gap-v2``, ``l-psi-v2``, ``klancar-v2`` and
``mpc-v3`` are their v1 (``mpc-v3``: ``mpc-v2``, iteration-capped by
default) with the :class:`~followers.leader_tracking.LeaderTracker` in
place of the single-target tracker, and one more mode, ``wait``: while the
leader is lost *behind someone* (a nearer tracked person covers its
predicted bearing, for at most ``people.hidden_keep_s``), while someone
else is in the car's way just ahead (``people.yield_range_m``,
``people.yield_half_width_m``) and before the leader is picked at the
start, the car lets go of the throttle (the ESC brakes) and keeps steering
toward the leader's prediction instead of searching; a leader lost and not hidden is *gone*, and the v1 lost-target
policy (forecast, search, stop) runs as before.  The released ids keep
their single-target tracker and are the measured baseline.

Tunables: each v1's, plus ``people.*`` (:class:`PEOPLE_TUNABLES`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

from followers.classical import ClassicalFollower
from followers.contract import FollowerSettings
from followers.klancar import KlancarFollower, KlancarSettings
from followers.l_psi import LPsiFollower, LPsiSettings
from followers.leader_tracking import LeaderTracker, PeopleTrackerParams
from followers.lost_target import MODES
from followers.ocp.follower import MpcV2Follower, MpcV2FollowerSettings
from followers.pid_gap import PidGapFollower, PidGapSettings
from followers.pursuit import PursuitFollower, PursuitSettings
from followers.tunables import Tunable
from vehicle_model.actuators import Command, saturate
from vehicle_model.sensors import Observation

#: The multi-person tracker's tunables, shared by every v2 follower.
PEOPLE_TUNABLES: dict[str, Tunable] = {
    "people.appearance_weight": Tunable(0.1, 5.0, log=True),
    "people.descriptor_gate": Tunable(0.15, 0.6),
    "people.reid_distance": Tunable(0.03, 0.15, log=True),
    "people.delete_after_s": Tunable(0.3, 3.0),
    "people.hidden_keep_s": Tunable(1.0, 10.0),
}


class LeaderTrackingMixin:
    """Swaps in the :class:`LeaderTracker` and adds the ``wait`` mode (put it first among the bases)."""

    def __init__(self, settings: Any = None, **kwargs: Any) -> None:
        super().__init__(settings, **kwargs)  # type: ignore[call-arg]
        me: Any = self
        me.tracker = LeaderTracker(me.settings.tracker, me.sensor_model, me.settings.people)
        me.modes = type(me).modes + ("wait",)
        me.mode = me.modes[0]

    def _mode(self, obs: Observation) -> str:
        me: Any = self
        tracker: LeaderTracker = me.tracker
        if not tracker.initialised:
            return "wait"  # the leader is picked once its track is confirmed: a few frames at the start
        mode = ClassicalFollower._mode(me, obs)
        if tracker.in_path(obs.t_s):
            return "wait"
        lost_since = me.policy.lost_since
        if (mode in MODES[1:] and tracker.hidden(obs.t_s) and lost_since is not None
                and obs.t_s - lost_since < me.settings.people.hidden_keep_s):
            return "wait"
        return mode

    def _other_mode_command(self, obs: Observation, mode: str) -> Command:
        me: Any = self
        if mode != "wait":
            return ClassicalFollower._other_mode_command(me, obs, mode)
        if not me.tracker.initialised:
            return Command(0.0, 0.0)
        steering = me._follow(obs, me.tracker.view(obs.t_s)).steering
        return saturate(Command(steering, 0.0))


@dataclass(frozen=True)
class PursuitV2Settings(PursuitSettings):
    """``pursuit-kf-v1``'s settings and the multi-person tracker's."""

    TUNABLES: ClassVar[dict[str, Tunable]] = PEOPLE_TUNABLES
    people: PeopleTrackerParams = field(default_factory=PeopleTrackerParams)


class PursuitV2Follower(LeaderTrackingMixin, PursuitFollower):
    """``pursuit-kf-v2``: ``pursuit-kf-v1`` keeping the leader among others."""

    settings_type: ClassVar[type[FollowerSettings]] = PursuitV2Settings


@dataclass(frozen=True)
class PidGapV2Settings(PidGapSettings):
    """``pid-gap-v1``'s settings and the multi-person tracker's."""

    TUNABLES: ClassVar[dict[str, Tunable]] = PEOPLE_TUNABLES
    people: PeopleTrackerParams = field(default_factory=PeopleTrackerParams)


class PidGapV2Follower(LeaderTrackingMixin, PidGapFollower):
    """``pid-gap-v2``: ``pid-gap-v1`` keeping the leader among others."""

    settings_type: ClassVar[type[FollowerSettings]] = PidGapV2Settings


@dataclass(frozen=True)
class LPsiV2Settings(LPsiSettings):
    """``l-psi-v1``'s settings and the multi-person tracker's."""

    TUNABLES: ClassVar[dict[str, Tunable]] = PEOPLE_TUNABLES
    people: PeopleTrackerParams = field(default_factory=PeopleTrackerParams)


class LPsiV2Follower(LeaderTrackingMixin, LPsiFollower):
    """``l-psi-v2``: ``l-psi-v1`` keeping the leader among others."""

    settings_type: ClassVar[type[FollowerSettings]] = LPsiV2Settings


@dataclass(frozen=True)
class KlancarV2Settings(KlancarSettings):
    """``klancar-v1``'s settings and the multi-person tracker's."""

    TUNABLES: ClassVar[dict[str, Tunable]] = PEOPLE_TUNABLES
    people: PeopleTrackerParams = field(default_factory=PeopleTrackerParams)


class KlancarV2Follower(LeaderTrackingMixin, KlancarFollower):
    """``klancar-v2``: ``klancar-v1`` keeping the leader among others."""

    settings_type: ClassVar[type[FollowerSettings]] = KlancarV2Settings


@dataclass(frozen=True)
class MpcV3Settings(MpcV2FollowerSettings):
    """``mpc-v2``'s settings and the multi-person tracker's."""

    TUNABLES: ClassVar[dict[str, Tunable]] = PEOPLE_TUNABLES
    people: PeopleTrackerParams = field(default_factory=PeopleTrackerParams)


class MpcV3Follower(LeaderTrackingMixin, MpcV2Follower):
    """``mpc-v3``: ``mpc-v2`` keeping the leader among others (registered iteration-capped)."""

    settings_type: ClassVar[type[FollowerSettings]] = MpcV3Settings
