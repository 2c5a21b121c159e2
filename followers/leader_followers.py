"""New versions of the classical followers that keep *the* leader among other people.

``pursuit-kf-v2``, ``pid-gap-v2``, ``l-psi-v2``, ``klancar-v2`` and
``mpc-v3`` are their v1 (``mpc-v3``: ``mpc-v2``, iteration-capped by
default) with the :class:`~followers.leader_tracking.LeaderTracker` in
place of the single-target tracker, and two more modes:

``hidden``
    the leader is lost *behind someone* (a nearer tracked person covers its
    predicted bearing): the law keeps following the leader's prediction,
    for at most ``crowd.hidden_keep_s``; a leader lost and not hidden is
    *gone*, and v1's lost-target policy (forecast, search, stop) runs.
``hold``
    someone else is in the car's way: inside its width plus a person's
    radius and ``crowd.yield_lateral_margin_m``, and nearer its front --
    now, or ``crowd.yield_lookahead_s`` on at their tracked velocity and
    the car's speed -- than its stopping distance
    (:func:`~vehicle_model.actuators.stopping_distance_m`) plus
    ``crowd.yield_margin_m``; or the leader is not picked yet (the first
    few frames).  The car lets go of the throttle (the ESC brakes) and keeps
    steering as its law would.

The released ids keep their single-target tracker and are the measured
baseline.  Tunables: each v1's, plus those of :data:`PEOPLE_TUNABLES`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

from followers.classical import ClassicalFollower
from followers.contract import FollowerSettings
from followers.klancar import KlancarFollower, KlancarSettings
from followers.l_psi import LPsiFollower, LPsiSettings
from followers.leader_tracking import LeaderTracker, PeopleTrackerParams
from followers.ocp.follower import MpcV2Follower, MpcV2FollowerSettings
from followers.pid_gap import PidGapFollower, PidGapSettings
from followers.pursuit import PursuitFollower, PursuitSettings
from followers.tunables import Tunable
from vehicle_model.actuators import Command, saturate, stopping_distance_m
from vehicle_model.sensors import Observation
from vehicle_model.validation import require_non_negative

#: Body radius assumed for someone in the way, m (the simulator's people are 0.25 m).
PERSON_RADIUS_M = 0.25


@dataclass(frozen=True)
class CrowdPolicyParams:
    """How a v2 follower behaves around other people.

    Attributes
    ----------
    hidden_keep_s
        How long the law follows the prediction of a leader hidden behind someone, s.
    yield_margin_m
        Room kept beyond the stopping distance to someone in the car's way, m.
    yield_lateral_margin_m
        Margin beyond the car's half width and a person's radius that counts as in the way, m.
    yield_lookahead_s
        How far ahead someone's tracked walk is extrapolated to find them in the way, s.
    """

    hidden_keep_s: float = 5.0
    yield_margin_m: float = 0.2
    yield_lateral_margin_m: float = 0.15
    yield_lookahead_s: float = 1.0

    def __post_init__(self) -> None:
        require_non_negative(self, "hidden_keep_s", "yield_margin_m", "yield_lateral_margin_m", "yield_lookahead_s")


#: The multi-person tracker's and the crowd policy's tunables, shared by every v2 follower.
PEOPLE_TUNABLES: dict[str, Tunable] = {
    "people.appearance_weight": Tunable(0.1, 5.0, log=True),
    "people.descriptor_gate": Tunable(0.15, 0.6),
    "people.reid_distance": Tunable(0.03, 0.15, log=True),
    "people.delete_after_s": Tunable(0.3, 3.0),
    "crowd.hidden_keep_s": Tunable(1.0, 10.0),
    "crowd.yield_margin_m": Tunable(0.05, 0.8),
}


class LeaderTrackingMixin:
    """Swaps in the :class:`LeaderTracker` and adds the ``hidden`` and ``hold`` modes (put it first among the bases)."""

    #: The law runs (for its steering, at least) in the two added modes too.
    law_modes: ClassVar[tuple[str, ...]] = ("track", "forecast", "hidden", "hold")

    def __init__(self, settings: Any = None, **kwargs: Any) -> None:
        super().__init__(settings, **kwargs)  # type: ignore[call-arg]
        me: Any = self
        me.tracker = LeaderTracker(me.settings.tracker, me.sensor_model, me.settings.people)
        me.modes = type(me).modes + ("hidden", "hold")
        me.mode = me.modes[0]

    def someone_in_the_way(self, obs: Observation) -> bool:
        """Whether another tracked person is, or is about to be, in the car's way nearer than it can stop."""
        me: Any = self
        crowd: CrowdPolicyParams = me.settings.crowd
        speed = max(obs.odometry.speed_mps, 0.0)
        front = me.vehicle.length_m / 2.0 - me.camera.forward_offset_m  # the bumper, ahead of the camera
        half_width = me.vehicle.width_m / 2.0 + PERSON_RADIUS_M + crowd.yield_lateral_margin_m
        need = stopping_distance_m(speed, me.sensor_model.latency_s, me.actuators) + crowd.yield_margin_m
        for ahead in (0.0, crowd.yield_lookahead_s):
            for fwd, left in me.tracker.others_ahead(obs.t_s, ahead):
                room = fwd - front - PERSON_RADIUS_M - speed * ahead
                if abs(left) < half_width and -PERSON_RADIUS_M < fwd and room < need:
                    return True
        return False

    def _mode(self, obs: Observation) -> str:
        me: Any = self
        tracker: LeaderTracker = me.tracker
        if not tracker.initialised:
            return "hold"  # the leader is picked once its track is confirmed: a few frames at the start
        mode = ClassicalFollower._mode(me, obs)
        lost_since = me.policy.lost_since
        if (mode != "track" and tracker.hidden(obs.t_s) and lost_since is not None
                and obs.t_s - lost_since < me.settings.crowd.hidden_keep_s):
            mode = "hidden"
        if self.someone_in_the_way(obs):
            return "hold"
        return mode

    def _other_mode_command(self, obs: Observation, mode: str) -> Command:
        me: Any = self
        if mode not in ("hidden", "hold"):
            return ClassicalFollower._other_mode_command(me, obs, mode)
        if not me.tracker.initialised:
            return Command(0.0, 0.0)
        command = saturate(me._follow(obs, me.tracker.view(obs.t_s)))
        return command if mode == "hidden" else Command(command.steering, 0.0)


@dataclass(frozen=True)
class CrowdSettings:
    """The settings every v2 follower adds to its v1's: the multi-person tracker's and the crowd policy's."""

    TUNABLES: ClassVar[dict[str, Tunable]] = PEOPLE_TUNABLES

    people: PeopleTrackerParams = field(default_factory=PeopleTrackerParams)
    crowd: CrowdPolicyParams = field(default_factory=CrowdPolicyParams)


@dataclass(frozen=True)
class PursuitV2Settings(PursuitSettings, CrowdSettings):
    """``pursuit-kf-v1``'s settings and :class:`CrowdSettings`."""


class PursuitV2Follower(LeaderTrackingMixin, PursuitFollower):
    """``pursuit-kf-v2``: ``pursuit-kf-v1`` keeping the leader among others."""

    settings_type: ClassVar[type[FollowerSettings]] = PursuitV2Settings


@dataclass(frozen=True)
class PidGapV2Settings(PidGapSettings, CrowdSettings):
    """``pid-gap-v1``'s settings and :class:`CrowdSettings`."""


class PidGapV2Follower(LeaderTrackingMixin, PidGapFollower):
    """``pid-gap-v2``: ``pid-gap-v1`` keeping the leader among others."""

    settings_type: ClassVar[type[FollowerSettings]] = PidGapV2Settings


@dataclass(frozen=True)
class LPsiV2Settings(LPsiSettings, CrowdSettings):
    """``l-psi-v1``'s settings and :class:`CrowdSettings`."""


class LPsiV2Follower(LeaderTrackingMixin, LPsiFollower):
    """``l-psi-v2``: ``l-psi-v1`` keeping the leader among others."""

    settings_type: ClassVar[type[FollowerSettings]] = LPsiV2Settings


@dataclass(frozen=True)
class KlancarV2Settings(KlancarSettings, CrowdSettings):
    """``klancar-v1``'s settings and :class:`CrowdSettings`."""


class KlancarV2Follower(LeaderTrackingMixin, KlancarFollower):
    """``klancar-v2``: ``klancar-v1`` keeping the leader among others."""

    settings_type: ClassVar[type[FollowerSettings]] = KlancarV2Settings


@dataclass(frozen=True)
class MpcV3Settings(MpcV2FollowerSettings, CrowdSettings):
    """``mpc-v2``'s settings and :class:`CrowdSettings`."""


class MpcV3Follower(LeaderTrackingMixin, MpcV2Follower):
    """``mpc-v3``: ``mpc-v2`` keeping the leader among others (registered iteration-capped)."""

    settings_type: ClassVar[type[FollowerSettings]] = MpcV3Settings
