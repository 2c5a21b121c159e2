"""A time-to-collision brake under any follower: it sees every person itself, and only ever brakes.

Real stacks put a follower-independent emergency brake under the planner (the
F1TENTH safety node's time-to-collision brake, automatic emergency braking in
production cars).  :class:`TTCBrake` is this project's: it takes every
detection of the person detector (no identities; in simulation the simulated
detector's, on the car detector v2's), associates them frame to frame by
position, and for every person in or heading into the car's corridor ahead
estimates the closing speed (a least-squares line through the person's recent
forward distances) and the time to collision

    TTC = (forward - clearance) / closing speed.

It then passes the follower's command through unchanged, or

* ``limit``: the throttle to zero (the ESC's drag brake) when TTC < ``ttc_limit_s``;
* ``brake``: the ESC's emergency brake when TTC < ``ttc_brake_s``, or when even
  the ESC's ordinary brake could not stop the car within the distance left
  (:func:`vehicle_model.actuators.stopping_distance_m` at the closing speed,
  after ``reaction_s``): a car that cannot stop in time brakes at once.

A person the detector misses for a few frames (up to ``keep_s``) keeps their
track, so a dropout does not turn the leader into a stranger.  A person lost
from view under ``blind_m`` (the stereo detector sees nobody nearer than its
minimum depth), or for longer than ``keep_s`` within ``near_m``, is kept as a *ghost*
where they were last seen, moved by the car's own odometry: while a
ghost stands in the corridor within ``ghost_block_m`` (plus the stopping
distance) the throttle is cut, and braked for like anyone else.  A ghost
goes when someone is seen again in the corridor ahead, when the car's turn
takes it out of the corridor, or after ``ghost_s``.

A person seen fewer than ``min_points`` times has no fitted motion yet: only
the last rule applies to them, with the car's own speed as the closing speed
(as if they stood), so a person who appears too close to stop for is braked
for at once, and one who reappears from behind another is not braked for on
a guess.  It never changes the steering.  The corridor is straight ahead of the camera
mount (half-width ``corridor_half_width_m``; the car's curvature is not
followed), and a person counts if their lateral motion brings them
into it by the time to collision (and one in it who will have left it by
then does not).  Forward distances are measured from the
camera mount, which sits at the car's front.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from vehicle_model.actuators import Command, stopping_distance_m
from vehicle_model.params import ActuatorParams
from vehicle_model.sensors import Detection
from vehicle_model.validation import require_positive

#: How fast a person unseen for a while may have walked on, m/s (the association gate widens at this pace).
WALKING_MPS = 1.5
#: What the filter did on a step: nothing, the throttle cut, or the emergency brake.
ACTIONS = ("none", "limit", "brake")
#: Why: nothing, the time to collision, or a stopping distance longer than the distance left.
REASONS = ("none", "ttc", "cannot-stop", "ghost")


@dataclass(frozen=True)
class TTCSettings:
    """The brake's thresholds.

    Attributes
    ----------
    ttc_limit_s
        Below this time to collision the throttle is cut, s.
    ttc_brake_s
        Below this the emergency brake is applied, s.
    clearance_m
        Distance from the camera mount to a person that counts as a collision, m.
    corridor_half_width_m
        Half the width of the car's corridor ahead (half the car's width plus a margin), m.
    reaction_s
        The filter's own latency plus the brake's actuation, s (in the stopping distance).
    history_s
        How far back a person's forward distances are fitted for the closing speed, s.
    min_points
        Sightings a person needs before their own motion is fitted (fewer: taken as standing).
    gate_m
        Largest jump of a person between two frames still taken as the same person, m.
    keep_s
        A person unseen for up to this long is kept for association (the detector's dropouts), s.
    blind_m
        A person lost from view nearer than this (the stereo detector's 0.5 m minimum depth and a margin)
        becomes a ghost at once, m.
    near_m
        A person lost from view for longer than ``keep_s``, last seen nearer than this, becomes a ghost, m.
    ghost_block_m
        Within this distance (beyond the clearance and the stopping distance) a ghost cuts the throttle, m.
    ghost_s
        The longest a ghost is kept, s.
    """

    ttc_limit_s: float = 1.2
    ttc_brake_s: float = 0.6
    clearance_m: float = 0.3
    corridor_half_width_m: float = 0.45
    reaction_s: float = 0.15
    history_s: float = 0.4
    min_points: int = 3
    gate_m: float = 0.6
    keep_s: float = 0.5
    blind_m: float = 0.8
    near_m: float = 1.2
    ghost_block_m: float = 0.5
    ghost_s: float = 10.0

    def __post_init__(self) -> None:
        require_positive(self, "ttc_limit_s", "ttc_brake_s", "clearance_m", "corridor_half_width_m", "history_s",
                         "gate_m", "min_points", "keep_s", "blind_m", "near_m", "ghost_block_m", "ghost_s")
        if self.ttc_brake_s > self.ttc_limit_s:
            raise ValueError(f"ttc_brake_s ({self.ttc_brake_s}) must not exceed ttc_limit_s ({self.ttc_limit_s})")


@dataclass
class _Person:
    """One associated person's recent sightings: times and positions in the mount frame."""

    t: list[float] = field(default_factory=list)
    forward: list[float] = field(default_factory=list)
    left: list[float] = field(default_factory=list)


@dataclass
class _Ghost:
    """A person lost from view close to the car: where they were, in the mount frame, and since when."""

    forward: float
    left: float
    since: float


@dataclass(frozen=True)
class Intervention:
    """What the brake did on one step and why: the reason (:data:`REASONS`), the person, the closing speed, the TTC."""

    action: str
    forward_m: float
    left_m: float
    closing_mps: float
    ttc_s: float
    cause: str
    reason: str = "none"


class TTCBrake:
    """The time-to-collision brake; call it every control step with the step's detections and command.

    Parameters
    ----------
    settings
        Thresholds.
    actuators
        The car's ESC (its brake, for the stopping distance).
    """

    def __init__(self, settings: TTCSettings | None = None, actuators: ActuatorParams | None = None) -> None:
        self.settings = settings or TTCSettings()
        self.actuators = actuators or ActuatorParams()
        self._people: list[_Person] = []
        self._ghosts: list[_Ghost] = []
        self._last: tuple[float, float] | None = None  # the previous step's time and speed

    def reset(self) -> None:
        """Forget every person (a new episode)."""
        self._people, self._ghosts, self._last = [], [], None

    def _associate(self, t_s: float, detections: tuple[Detection, ...]) -> list[_Person]:
        """The people seen now, each detection associated with a person of the last ``keep_s`` or new.

        The nearest within the gate (widening at walking pace with the time unseen) is taken.  A person
        unseen for longer than ``keep_s`` is let go, and becomes a ghost if last seen nearer than ``near_m``.
        """
        s = self.settings
        previous, now = self._people, []
        taken: set[int] = set()
        for det in detections:
            forward, left = det.range_m * math.cos(det.bearing_rad), det.range_m * math.sin(det.bearing_rad)
            best, best_d = None, math.inf
            for i, person in enumerate(previous):
                d = math.hypot(person.forward[-1] - forward, person.left[-1] - left)
                gate = s.gate_m + WALKING_MPS * (t_s - person.t[-1])
                if i not in taken and d <= gate and d < best_d:
                    best, best_d = i, d
            person = _Person() if best is None else previous[best]
            if best is not None:
                taken.add(best)
            person.t.append(t_s)
            person.forward.append(forward)
            person.left.append(left)
            while len(person.t) > 1 and person.t[0] < t_s - s.history_s:
                del person.t[0], person.forward[0], person.left[0]
            now.append(person)
        seen_now = list(now)
        for i, person in enumerate(previous):  # unseen this frame: kept a while (a detector's dropout), then gone
            if i in taken:
                continue
            distance = math.hypot(person.forward[-1], person.left[-1])
            if distance < s.blind_m:  # gone under the detector's minimum depth: there, unseen
                self._ghosts.append(_Ghost(person.forward[-1], person.left[-1], t_s))
            elif t_s - person.t[-1] <= s.keep_s:
                now.append(person)
            elif distance < s.near_m:
                self._ghosts.append(_Ghost(person.forward[-1], person.left[-1], t_s))  # close by: still there
        if any(len(p.t) == 1 and abs(p.left[-1]) <= s.corridor_half_width_m and p.forward[-1] > 0
               for p in seen_now):
            self._ghosts = []  # someone (new) is seen in the corridor again: the lost one, most likely
        self._people = now
        return seen_now

    def _move_ghosts(self, t_s: float, speed_mps: float, yaw_rate_radps: float) -> None:
        """The car's own motion since the last step moves every ghost back (and round, as the car turns)."""
        s = self.settings
        if self._last is not None:
            dt = max(t_s - self._last[0], 0.0)
            travelled, turned = 0.5 * (speed_mps + self._last[1]) * dt, yaw_rate_radps * dt
            c, sn = math.cos(turned), math.sin(turned)
            for ghost in self._ghosts:
                f, left = ghost.forward - travelled, ghost.left
                ghost.forward, ghost.left = c * f + sn * left, -sn * f + c * left
        self._ghosts = [g for g in self._ghosts if t_s - g.since <= s.ghost_s and g.forward > -0.5
                        and abs(g.left) <= 2 * s.corridor_half_width_m]
        self._last = (t_s, speed_mps)

    def _assess_ghost(self, ghost: _Ghost, speed_mps: float) -> Intervention:
        s = self.settings
        gap = ghost.forward - s.clearance_m
        closing = max(speed_mps, 0.0)
        ttc = gap / closing if closing > 1e-6 else math.inf
        if abs(ghost.left) > s.corridor_half_width_m:
            return Intervention("none", ghost.forward, ghost.left, closing, ttc, "")
        stopping = stopping_distance_m(closing, s.reaction_s, self.actuators)
        if gap <= stopping and closing > 0.0:
            return Intervention("brake", ghost.forward, ghost.left, closing, ttc,
                                f"cannot stop in {gap:.2f} m (a person lost from view there)", "cannot-stop")
        if gap <= stopping + s.ghost_block_m:
            return Intervention("limit", ghost.forward, ghost.left, closing, ttc,
                                f"a person lost from view {ghost.forward:.2f} m ahead", "ghost")
        return Intervention("none", ghost.forward, ghost.left, closing, ttc, "")

    def _assess(self, person: _Person, speed_mps: float) -> Intervention:
        s = self.settings
        forward, left = person.forward[-1], person.left[-1]
        fitted = len(person.t) >= s.min_points
        if fitted:
            t = np.asarray(person.t) - person.t[-1]
            forward_rate, left_rate = np.polyfit(t, person.forward, 1)[0], np.polyfit(t, person.left, 1)[0]
            closing, cause = max(-float(forward_rate), 0.0), "measured"
        else:
            closing, left_rate, cause = max(speed_mps, 0.0), 0.0, "a new person, taken as standing"
        gap = forward - s.clearance_m
        ttc = gap / closing if closing > 1e-6 else math.inf
        if forward <= 0.0 or not math.isfinite(ttc):
            return Intervention("none", forward, left, closing, ttc, "")
        # where the person will be when the car gets there (a person not yet fitted: where they are)
        if abs(left + float(left_rate) * ttc) > s.corridor_half_width_m:
            return Intervention("none", forward, left, closing, ttc, "")
        if gap <= stopping_distance_m(closing, s.reaction_s, self.actuators):
            return Intervention("brake", forward, left, closing, ttc, f"cannot stop in {gap:.2f} m ({cause})",
                                "cannot-stop")
        if not fitted:
            return Intervention("none", forward, left, closing, ttc, "")
        if ttc < s.ttc_brake_s:
            return Intervention("brake", forward, left, closing, ttc, f"TTC {ttc:.2f} s ({cause})", "ttc")
        if ttc < s.ttc_limit_s:
            return Intervention("limit", forward, left, closing, ttc, f"TTC {ttc:.2f} s ({cause})", "ttc")
        return Intervention("none", forward, left, closing, ttc, "")

    def danger(self, t_s: float, speed_mps: float, detections: tuple[Detection, ...],
               yaw_rate_radps: float = 0.0) -> Intervention | None:
        """The worst danger of this step's detections (None: none), whatever the follower commands.

        Parameters
        ----------
        t_s
            The detections' time, s.
        speed_mps
            The car's own forward speed (odometry), m/s.
        detections
            Every person the detector sees now (range from the camera mount, m; bearing, rad).
        yaw_rate_radps
            The car's own yaw rate (odometry), rad/s: it turns the ghosts.
        """
        worst: Intervention | None = None
        self._move_ghosts(t_s, speed_mps, yaw_rate_radps)
        found_all = [self._assess(p, speed_mps) for p in self._associate(t_s, detections)]
        found_all += [self._assess_ghost(g, speed_mps) for g in self._ghosts]
        for found in found_all:
            if found.action != "none" and (worst is None or ACTIONS.index(found.action) > ACTIONS.index(worst.action)
                                           or (found.action == worst.action and found.ttc_s < worst.ttc_s)):
                worst = found
        return worst

    def __call__(self, t_s: float, speed_mps: float, detections: tuple[Detection, ...],
                 command: Command, yaw_rate_radps: float = 0.0) -> tuple[Command, Intervention | None]:
        """The command to execute and the intervention: :func:`overrule` with this step's :meth:`danger`."""
        return overrule(self.danger(t_s, speed_mps, detections, yaw_rate_radps), command)


def overrule(danger: Intervention | None, command: Command) -> tuple[Command, Intervention | None]:
    """The command to execute against ``danger`` and the intervention (None: ``command`` passes unchanged).

    An intervention is counted only where it changes the command: a follower that brakes hard itself,
    or already sends no throttle where the throttle would be cut, is not overruled.  The steering is
    always the follower's.
    """
    if danger is None or command.emergency_stop:
        return command, None
    if danger.action == "brake":
        return Command(command.steering, 0.0, True), danger
    if command.throttle <= 0.0:
        return command, None
    return Command(command.steering, 0.0, False), danger
