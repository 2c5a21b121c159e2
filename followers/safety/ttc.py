"""A time-to-collision brake under any follower: it sees every person itself, and only ever brakes.

Real stacks put a follower-independent emergency brake under the planner (the
F1TENTH safety node's time-to-collision brake, automatic emergency braking in
production cars).  :class:`TTCBrake` is this project's: it takes every
detection of the person detector (no identities; in simulation the simulated
detector's, on the car detector v2's), places each in a frame fixed to the
ground by the car's own odometry (speed and yaw rate, integrated; a detection
is placed where the car was when its frame was taken), associates them frame
to frame by position, and fits every person's own ground velocity (a
least-squares line through their last ``history_s`` of positions).  So the
closing speed of a person ahead is the car's measured speed minus the person's
own forward velocity: the car's braking shows in it at once, and the person's
stepping back toward the car in full.  The time to collision is

    TTC = (forward - clearance) / closing speed,

and the brake acts, like production AEB, when that time no longer leaves room
to stop: with the car at speed ``v`` closing at ``c`` on a person who
approaches at ``u = c - v`` (negative: walking away), braking at ``a`` after
the reaction ``tau`` (the filter's latency and the ESC's lag) uses up

    D(a) = c tau + (c**2 - max(u, 0)**2) / (2 a)

of the gap (the car stops, or stops closing, before the person's own approach
counts no more: contact with a standing car is not the car's doing).  It
passes the follower's command through unchanged, or

* ``limit`` (reason ``ttc``): the throttle to zero (the ESC's brake,
  ``brake_decel_mps2``) when the gap is within ``limit_margin_m`` of
  ``D(brake_decel_mps2)``: the cut is still enough, and has to come now;
* ``brake`` (reason ``cannot-stop``): the ESC's emergency brake when the gap is
  within ``brake_margin_m`` of ``D(emergency_brake_decel_mps2)`` (or less, the
  car cannot stop in time at all): a car that cannot stop in time brakes at once.

A person the detector misses for a few frames (up to ``keep_s``) keeps their
track, at the place their fitted motion takes them (never through the car), so
a dropout does not turn the leader into a stranger and a person who steps under
the stereo detector's minimum depth is still there.  A person lost for longer,
who would now be nearer than ``near_m`` and whom nobody seen stands in front of
(a person behind another is no danger the nearer one is not), is kept as a
*ghost*: it walks on at their fitted velocity for up to ``ghost_drift_s`` (a
person who walks out of the view to the side leaves the corridor) and then
stands, moved by the car's own odometry.  While a ghost stands in the corridor
within ``ghost_block_m`` beyond the distance the throttle cut needs, the
throttle is cut, and it is braked for like anyone standing.  A ghost goes when
someone is seen again in the corridor ahead, when it leaves the corridor (the
car turns, the person walks on), after ``ghost_walking_s`` if the person was
walking (they have walked on), or after ``ghost_s``.

A person seen fewer than ``min_points`` times has no fitted motion yet: only
the brake's rule applies to them, taken as standing, so a person who appears
too close to stop for is braked for at once, and one who reappears from behind
another is not braked for on a guess.  It never changes the steering.  The
corridor (half-width ``corridor_half_width_m``) follows the arc the car drives
on now (its odometry's yaw rate over its speed; straight ahead at a crawl), so a
car turning toward someone beside it is heading for them; a person counts if
their motion across the arc brings them into it by the time to collision (and
one in it who will have left it by then does not).  Distances are measured from
the camera mount, which sits at the car's front and is the point the odometry
moves.

The defaults were chosen on recorded episodes of the ``tune-v2/train`` walks
(never a test suite): ``tools/tune_safety.py`` replays the brake on them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from vehicle_model.actuators import Command
from vehicle_model.params import ActuatorParams
from vehicle_model.sensors import Detection
from vehicle_model.validation import require_positive

#: How fast a person unseen for a while may have walked on, m/s (the association gate widens at this pace).
WALKING_MPS = 1.5
#: The fastest a fitted person is taken to move, m/s (a faster fit is noise or a wrong association).
RUNNING_MPS = 3.0
#: A person's width as the camera sees it, m (one nearer than another within it hides them).
BODY_WIDTH_M = 0.5
#: Below this speed the corridor is straight ahead (the odometry's curvature is meaningless), m/s.
CRAWL_MPS = 0.3
#: The tightest path the corridor follows, 1/m (the car's own tightest turn is about 2 1/m).
MAX_CURVATURE_PER_M = 2.0
#: A person fitted slower than this is taken as standing (their ghost stays), m/s.
STANDING_MPS = 0.3
#: What the filter did on a step: nothing, the throttle cut, or the emergency brake.
ACTIONS = ("none", "limit", "brake")
#: Why: nothing, too little time left for more than the throttle cut, too little to stop but braking hard,
#: or a person lost from view close ahead.
REASONS = ("none", "ttc", "cannot-stop", "ghost")


@dataclass(frozen=True)
class TTCSettings:
    """The brake's thresholds.

    Attributes
    ----------
    limit_margin_m
        The throttle is cut when the gap is within this of what the ESC's brake needs to stop, m.
    brake_margin_m
        The emergency brake is applied when the gap is within this of what it needs to stop, m.
    clearance_m
        Distance from the camera mount to a person that counts as a collision, m.
    corridor_half_width_m
        Half the width of the car's corridor ahead (half the car's width plus a margin), m.
    reaction_s
        The filter's own latency plus one control step before the ESC acts, s (the ESC's lag is added).
    history_s
        How far back a person's positions are fitted for their velocity, s.
    min_points
        Sightings a person needs before their own motion is fitted (fewer: taken as standing).
    gate_m
        Largest jump of a person between two frames still taken as the same person, m.
    keep_s
        A person unseen for up to this long is kept for association (the detector's dropouts), s.
    near_m
        A person lost from view for longer than ``keep_s`` who would now be nearer than this becomes a ghost, m.
    ghost_block_m
        Within this distance beyond what the throttle cut needs, a ghost in the corridor cuts the throttle, m.
    ghost_drift_s
        How long a ghost walks on at the person's last fitted velocity before it is taken to stand, s.
    ghost_walking_s
        The longest the ghost of someone last seen walking (over ``STANDING_MPS``) is kept: by then they have
        walked on, s.
    ghost_s
        The longest the ghost of someone last seen standing is kept, s.
    """

    limit_margin_m: float = 0.15
    brake_margin_m: float = 0.05
    clearance_m: float = 0.3
    corridor_half_width_m: float = 0.45
    reaction_s: float = 0.15
    history_s: float = 0.7
    min_points: int = 3
    gate_m: float = 0.6
    keep_s: float = 0.5
    near_m: float = 0.9
    ghost_block_m: float = 0.2
    ghost_drift_s: float = 1.0
    ghost_walking_s: float = 1.5
    ghost_s: float = 10.0

    def __post_init__(self) -> None:
        require_positive(self, "clearance_m", "corridor_half_width_m", "history_s", "gate_m", "min_points",
                         "keep_s", "near_m", "ghost_block_m", "ghost_walking_s", "ghost_s")
        for name in ("limit_margin_m", "brake_margin_m", "reaction_s", "ghost_drift_s"):
            if not getattr(self, name) >= 0.0:
                raise ValueError(f"TTCSettings.{name} must be >= 0, got {getattr(self, name)!r}")
        if self.brake_margin_m > self.limit_margin_m:
            raise ValueError(f"brake_margin_m ({self.brake_margin_m}) must not exceed limit_margin_m "
                             f"({self.limit_margin_m}): the throttle is cut before the brake")


@dataclass
class _Person:
    """One associated person's recent sightings: frame times and positions in the odometry's ground frame."""

    t: list[float] = field(default_factory=list)
    x: list[float] = field(default_factory=list)
    y: list[float] = field(default_factory=list)

    def motion(self, min_points: int) -> tuple[float, float, float, float] | None:
        """Fitted ground position at the last sighting and velocity (x, y, vx, vy), or None (too few sightings)."""
        if len(self.t) < min_points:
            return None
        t = np.asarray(self.t) - self.t[-1]
        (vx, x0), (vy, y0) = np.polyfit(t, self.x, 1), np.polyfit(t, self.y, 1)
        speed = math.hypot(vx, vy)
        if speed > RUNNING_MPS:
            vx, vy = vx * RUNNING_MPS / speed, vy * RUNNING_MPS / speed
        return float(x0), float(y0), float(vx), float(vy)

    def ghost(self, min_points: int) -> _Ghost:
        """The person as a ghost: last seen where, walking on at their fitted velocity (none fitted: standing)."""
        motion = self.motion(min_points)
        vx, vy = (0.0, 0.0) if motion is None else motion[2:]
        return _Ghost(self.x[-1], self.y[-1], vx, vy, self.t[-1])


@dataclass
class _Ghost:
    """A person lost from view close to the car: where, how fast they last moved (ground frame), since when."""

    x: float
    y: float
    vx: float
    vy: float
    since: float

    def at(self, t_s: float, drift_s: float) -> tuple[float, float]:
        """Where the ghost is at ``t_s`` (ground frame, m): walked on for at most ``drift_s``, then standing."""
        drift = min(max(t_s - self.since, 0.0), drift_s)
        return self.x + self.vx * drift, self.y + self.vy * drift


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


def stopping_use_m(closing_mps: float, approach_mps: float, decel_mps2: float, reaction_s: float) -> float:
    """How much of the gap braking at ``decel_mps2`` after ``reaction_s`` uses up, m (``D(a)`` of the module).

    Parameters
    ----------
    closing_mps
        The closing speed now (car speed minus the person's forward velocity), m/s.
    approach_mps
        The person's own speed toward the car (negative: walking away), m/s.
    decel_mps2
        The car's deceleration once braking, m/s^2.
    reaction_s
        Time before the deceleration starts, s.
    """
    if closing_mps <= 0.0:
        return 0.0
    return closing_mps * reaction_s + (closing_mps ** 2 - max(approach_mps, 0.0) ** 2) / (2.0 * decel_mps2)


def path_curvature(speed_mps: float, yaw_rate_radps: float) -> float:
    """The curvature of the car's path from its odometry, 1/m (0 below a crawl, at most that of a tight turn).

    The corridor ahead follows it: a car turning toward a person beside it is heading for them.
    """
    if speed_mps < CRAWL_MPS:
        return 0.0
    return max(-MAX_CURVATURE_PER_M, min(MAX_CURVATURE_PER_M, yaw_rate_radps / speed_mps))


def along_path(forward: float, left: float, forward_v: float, left_v: float,
               curvature: float) -> tuple[float, float, float, float]:
    """A person in the car's path coordinates: the arc of ``curvature`` the car drives on from the camera mount.

    Parameters
    ----------
    forward, left
        The person in the mount frame, m.
    forward_v, left_v
        Their own ground velocity in the mount frame's axes, m/s.
    curvature
        Of the car's path, 1/m (positive: turning left; 0: straight ahead).

    Returns
    -------
    tuple of float
        Distance along the arc to the person's foot point (m), their offset from the arc (m, toward the
        turn's outside positive), their velocity along the arc (m/s) and across it (m/s, outward positive).
    """
    if abs(curvature) < 1e-3:
        return forward, left, forward_v, left_v
    sign = 1.0 if curvature > 0 else -1.0  # a right turn is a mirrored left turn
    radius, left, left_v = 1.0 / abs(curvature), sign * left, sign * left_v
    theta = math.atan2(left - radius, forward)  # the person as seen from the turn's centre at (0, radius)
    rho = math.hypot(forward, left - radius)
    swept = (theta + 0.5 * math.pi) % (2.0 * math.pi)
    if swept > 1.5 * math.pi:
        swept -= 2.0 * math.pi  # just behind the car: negative
    along_v = -math.sin(theta) * forward_v + math.cos(theta) * left_v
    out_v = math.cos(theta) * forward_v + math.sin(theta) * left_v
    return swept * radius, rho - radius, along_v, out_v


def _hidden(forward: float, left: float, detections: tuple[Detection, ...]) -> bool:
    """Whether someone seen now stands between the camera and a point (mount frame, m): it hides the person there.

    A person behind another is no danger the nearer one is not; they are seen again once it has passed.
    """
    bearing, distance = math.atan2(left, forward), math.hypot(forward, left)
    return any(det.range_m < distance and abs(det.bearing_rad - bearing) < math.atan2(BODY_WIDTH_M, det.range_m)
               for det in detections)


class TTCBrake:
    """The time-to-collision brake; call it every control step with the step's detections and command.

    Parameters
    ----------
    settings
        Thresholds.
    actuators
        The car's ESC (its brakes and lag, for the stopping distances).
    """

    def __init__(self, settings: TTCSettings | None = None, actuators: ActuatorParams | None = None) -> None:
        self.settings = settings or TTCSettings()
        self.actuators = actuators or ActuatorParams()
        self.reset()

    def reset(self) -> None:
        """Forget every person and the car's odometric pose (a new episode)."""
        self._people: list[_Person] = []
        self._ghosts: list[_Ghost] = []
        self._last: tuple[float, float] | None = None  # the previous step's time and speed
        self._pose = (0.0, 0.0, 0.0)  # the camera mount in the odometry's ground frame: x, y (m), yaw (rad)
        self._poses: list[tuple[float, float, float, float]] = []  # recent (t, x, y, yaw)
        self._curvature = 0.0  # of the car's path now, 1/m (positive: turning left)

    def _move(self, t_s: float, speed_mps: float, yaw_rate_radps: float) -> None:
        """Integrate the car's odometry up to ``t_s`` (mean speed of the step, mid-step heading)."""
        if self._last is not None:
            dt = max(t_s - self._last[0], 0.0)
            travelled, turned = 0.5 * (speed_mps + self._last[1]) * dt, yaw_rate_radps * dt
            x, y, yaw = self._pose
            heading = yaw + 0.5 * turned
            self._pose = (x + travelled * math.cos(heading), y + travelled * math.sin(heading), yaw + turned)
        self._last = (t_s, speed_mps)
        self._curvature = path_curvature(speed_mps, yaw_rate_radps)
        self._poses.append((t_s, *self._pose))
        horizon = t_s - self.settings.history_s - 1.0
        while len(self._poses) > 1 and self._poses[0][0] < horizon:
            del self._poses[0]

    def _pose_at(self, t_s: float) -> tuple[float, float, float]:
        """The car's pose when a frame of time ``t_s`` was taken (the nearest recorded step's)."""
        best = min(self._poses, key=lambda p: abs(p[0] - t_s))
        return best[1], best[2], best[3]

    def _to_car(self, x: float, y: float) -> tuple[float, float]:
        """A ground point in the car's mount frame now: forward, left (m)."""
        px, py, yaw = self._pose
        dx, dy = x - px, y - py
        c, s = math.cos(yaw), math.sin(yaw)
        return c * dx + s * dy, -s * dx + c * dy

    def _rotate_to_car(self, vx: float, vy: float) -> tuple[float, float]:
        c, s = math.cos(self._pose[2]), math.sin(self._pose[2])
        return c * vx + s * vy, -s * vx + c * vy

    def _associate(self, t_s: float, detections: tuple[Detection, ...]) -> list[_Person]:
        """The people now: each detection associated with a person of the last ``keep_s`` or new, and those unseen.

        The nearest within the gate (widening at walking pace with the time unseen) is taken.  A person
        unseen for up to ``keep_s`` is kept (a dropout); longer, they are let go, and become a ghost if
        they would now be nearer than ``near_m`` and nobody seen hides them.
        """
        s = self.settings
        previous, now = self._people, []
        taken: set[int] = set()
        for det in detections:
            stamp = det.stamp_s if det.stamp_s is not None and math.isfinite(det.stamp_s) else t_s
            px, py, yaw = self._pose_at(stamp)
            forward, left = det.range_m * math.cos(det.bearing_rad), det.range_m * math.sin(det.bearing_rad)
            x = px + math.cos(yaw) * forward - math.sin(yaw) * left
            y = py + math.sin(yaw) * forward + math.cos(yaw) * left
            best, best_d = None, math.inf
            for i, person in enumerate(previous):
                d = math.hypot(person.x[-1] - x, person.y[-1] - y)
                gate = s.gate_m + WALKING_MPS * max(stamp - person.t[-1], 0.0)
                if i not in taken and d <= gate and d < best_d:
                    best, best_d = i, d
            person = _Person() if best is None else previous[best]
            if best is not None:
                taken.add(best)
            person.t.append(stamp)
            person.x.append(x)
            person.y.append(y)
            while len(person.t) > 1 and person.t[0] < stamp - s.history_s:
                del person.t[0], person.x[0], person.y[0]
            now.append(person)
        seen_now = list(now)
        for i, person in enumerate(previous):  # unseen this frame: kept a while (a detector's dropout), then gone
            if i in taken:
                continue
            if t_s - person.t[-1] <= s.keep_s:
                now.append(person)
                continue
            ghost = person.ghost(s.min_points)
            forward, left, _ = self._ghost_place(ghost, t_s)  # where they have walked since
            if math.hypot(forward, left) < s.near_m and not _hidden(forward, left, detections):
                self._ghosts.append(ghost)
        if any(len(p.t) == 1 and 0.0 < (fl := self._to_car(p.x[-1], p.y[-1]))[0]
               and abs(fl[1]) <= s.corridor_half_width_m for p in seen_now):
            self._ghosts = []  # someone (new) is seen in the corridor again: the lost one, most likely
        self._people = now
        return now

    def _up_to_front(self, forward: float, x_seen: float, y_seen: float) -> tuple[float, bool]:
        """An unseen person's forward distance (m), stopped at the clearance if they were last seen ahead.

        A person last seen ahead (at ground ``x_seen``, ``y_seen``) walks up to the car, not through it; the
        flag says they now stand against its front.
        """
        clearance = self.settings.clearance_m
        if forward < clearance and self._to_car(x_seen, y_seen)[0] > 0.0:
            return clearance, True
        return forward, False

    def _ghost_place(self, ghost: _Ghost, t_s: float) -> tuple[float, float, bool]:
        """A ghost's place in the car's frame now, and whether it stands against the car's front.

        It walks on for at most ``ghost_drift_s``, never through the car (:meth:`_up_to_front`).
        """
        forward, left = self._to_car(*ghost.at(t_s, self.settings.ghost_drift_s))
        forward, against = self._up_to_front(forward, ghost.x, ghost.y)
        return forward, left, against

    def _ghosts_now(self, t_s: float) -> list[tuple[float, float]]:
        """Every ghost's place in the car's frame now (walked on, then standing); ghosts gone are dropped."""
        s, kept, places = self.settings, [], []
        for ghost in self._ghosts:
            forward, left, against = self._ghost_place(ghost, t_s)
            walking = math.hypot(ghost.vx, ghost.vy) > STANDING_MPS and not against
            if t_s - ghost.since <= (s.ghost_walking_s if walking else s.ghost_s) and forward > -0.5 \
                    and abs(left) <= 2 * s.corridor_half_width_m:
                kept.append(ghost)
                places.append((forward, left))
        self._ghosts = kept
        return places

    def _judge(self, along: float, forward: float, left: float, closing: float, approach: float, ttc: float,
               cause: str, may_limit: bool, limit_extra_m: float = 0.0, limit_reason: str = "ttc") -> Intervention:
        """Brake, limit or nothing for a person ``along`` m ahead on the car's path closing at ``closing`` m/s.

        ``forward`` and ``left`` (the person in the mount frame, m) are for the record (see the module).
        """
        s, a = self.settings, self.actuators
        gap, tau = along - s.clearance_m, s.reaction_s + a.esc_time_constant_s
        braking = stopping_use_m(closing, approach, a.emergency_brake_decel_mps2, tau)
        if gap <= braking + s.brake_margin_m:
            return Intervention("brake", forward, left, closing, ttc,
                                f"cannot stop in {gap:.2f} m without the brake ({cause})", "cannot-stop")
        cutting = stopping_use_m(closing, approach, a.brake_decel_mps2, tau)
        if may_limit and gap <= cutting + s.limit_margin_m + limit_extra_m:
            return Intervention("limit", forward, left, closing, ttc, f"TTC {ttc:.2f} s ({cause})", limit_reason)
        return Intervention("none", forward, left, closing, ttc, "")

    def _assess(self, person: _Person, t_s: float, speed_mps: float) -> Intervention:
        s = self.settings
        motion = person.motion(s.min_points)
        if motion is None:  # a new person: where last seen, standing
            forward, left = self._to_car(person.x[-1], person.y[-1])
            forward_v = left_v = 0.0
            cause = "a new person, taken as standing"
        else:
            x0, y0, vx, vy = motion
            ahead = t_s - person.t[-1]  # from the frame's time to now
            forward, left = self._to_car(x0 + vx * ahead, y0 + vy * ahead)
            forward_v, left_v = self._rotate_to_car(vx, vy)
            cause = "measured"
            if ahead > 0.0:  # unseen since
                forward, _ = self._up_to_front(forward, person.x[-1], person.y[-1])
        along, off, along_v, off_v = along_path(forward, left, forward_v, left_v, self._curvature)
        closing = max(speed_mps, 0.0) - along_v
        gap = along - s.clearance_m
        ttc = gap / closing if closing > 1e-6 else math.inf
        if forward <= 0.0 or not math.isfinite(ttc):
            return Intervention("none", forward, left, closing, ttc, "")
        # where the person will be when the car gets there (a person not yet fitted: where they are)
        if abs(off + off_v * max(ttc, 0.0)) > s.corridor_half_width_m:
            return Intervention("none", forward, left, closing, ttc, "")
        return self._judge(along, forward, left, closing, -along_v, ttc, cause, motion is not None)

    def _assess_ghost(self, forward: float, left: float, speed_mps: float) -> Intervention:
        along, off, _, _ = along_path(forward, left, 0.0, 0.0, self._curvature)
        closing = max(speed_mps, 0.0)
        gap = along - self.settings.clearance_m
        ttc = gap / closing if closing > 1e-6 else math.inf
        if abs(off) > self.settings.corridor_half_width_m or forward <= 0.0:
            return Intervention("none", forward, left, closing, ttc, "")
        return self._judge(along, forward, left, closing, 0.0, ttc, "a person lost from view there", True,
                           self.settings.ghost_block_m, "ghost")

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
            Every person the detector sees now (range from the camera mount, m; bearing, rad; the frame's
            time, s).
        yaw_rate_radps
            The car's own yaw rate (odometry), rad/s.
        """
        worst: Intervention | None = None
        self._move(t_s, speed_mps, yaw_rate_radps)
        found_all = [self._assess(p, t_s, speed_mps) for p in self._associate(t_s, detections)]
        found_all += [self._assess_ghost(f, left, speed_mps) for f, left in self._ghosts_now(t_s)]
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
