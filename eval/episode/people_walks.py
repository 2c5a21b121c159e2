"""Procedural walks with other people: crossings, walking alongside, overtaking, standing by, a fork.

Each family draws the leader's walk with :class:`~eval.episode.pen.Pen`
and the others' walks timed against it (``others:`` of the scenario
schema).  Their events happen while the leader walks straight at a
constant speed, so the *slot* -- the point on the leader's path ``u`` of a
target gap behind the leader, between a car holding the gap and the leader
-- moves at the leader's speed, and a person who steps into it and walks
with it hides the leader from that car for as long as they stay.

- ``crossing``: someone crosses between the car and the leader, walks with
  the slot for a moment, and leaves on the other side;
- ``alongside``: someone walks beside the leader, then peels off;
- ``overtaking``: someone overtakes the car at a safe lateral distance,
  cuts into the slot, then walks on past the leader;
- ``standing``: people stand near the path;
- ``fork``: a look-alike cuts into the slot, walks in single file with the
  leader, and at a fork goes the other way.

In ``crossing``, ``overtaking`` and ``fork`` the one who cuts in is the
leader's look-alike (``A-lookalike`` for ``A``).  Every walk of these
families turns the detector's ray-cast occlusion on
(``sensors: {occlusion: true}``): people hide each other.

Feasible by construction, checked independently by
:func:`people_problems` from the document alone: everybody walks at most
:data:`~eval.episode.procedural.MAX_LEADER_SPEED_MPS` inside the arena,
and whenever someone steps into the way of a car that holds the target gap
behind the leader along its path at the leader's speed, that car can stop
short of them (:func:`car_stopping_distance_m`: the detector's latency and
the ESC's lag at speed, then ``ActuatorParams.brake_decel_mps2``).
:func:`hiding` measures what a test asks of these families: how long that
car's camera loses the leader behind someone, and how close a look-alike
is when it reappears.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from eval.episode.pen import ARENA, ARENA_MARGIN_M, MAX_LEADER_SPEED_MPS, Pen
from followers.contract import DEFAULT_TARGET_GAP_M
from vehicle_model.actuators import stopping_distance_m
from vehicle_model.camera import StereoCamera
from vehicle_model.crowd import start_overlaps
from vehicle_model.params import ActuatorParams, VehicleParams
from vehicle_model.pedestrian import LEADER_APPEARANCES_V1, WalkPlan, Waypoint, appearance
from vehicle_model.pedestrian import Pause as PauseLeg
from vehicle_model.sensors import SensorParams
from vehicle_model.visibility import VISIBLE_FRACTION, leader_fractions

#: Time before the leader's first step (the procedural documents' ``start_delay_s``), s.
LEADER_DELAY_S = 1.0
#: Looks of people who are not look-alikes.
BYSTANDERS = ("C", "D", "E", "F")
#: Clearance a person's body keeps from a car's side to count as out of its way, m.
WAY_MARGIN_M = 0.1
#: Sampling period of the checks, s.
CHECK_DT_S = 0.05
_STAND_S = 120.0


def lookalike_of(leader: str) -> str:
    """The look-alike of a leader appearance (``A`` -> ``A-lookalike``)."""
    return f"{leader}-lookalike"


def car_stopping_distance_m(speed_mps: float) -> float:
    """Stopping distance of the default car with the default detector latency, m (:func:`stopping_distance_m`)."""
    return stopping_distance_m(speed_mps, SensorParams().latency_s, ActuatorParams())


def _pt(p: np.ndarray) -> list[float]:
    return [round(float(p[0]), 3), round(float(p[1]), 3)]


class _Straight:
    """The leader walking straight at constant speed: position and slot at a time."""

    def __init__(self, start: tuple[float, float], heading: float, speed: float) -> None:
        self.p0, self.speed = np.array(start, dtype=float), speed
        self.d = np.array([math.cos(heading), math.sin(heading)])
        self.n = np.array([-self.d[1], self.d[0]])

    def at(self, t: float) -> np.ndarray:
        return self.p0 + self.speed * max(t - LEADER_DELAY_S, 0.0) * self.d

    def slot(self, t: float, u: float) -> np.ndarray:
        return self.at(t) - u * DEFAULT_TARGET_GAP_M * self.d


def _other(look: str, start: np.ndarray, delay: float, legs: list[dict[str, Any]]) -> dict[str, Any]:
    walk: dict[str, Any] = {"start": _pt(start), "legs": legs + [{"pause": _STAND_S}]}
    if delay > 0:
        walk["start_delay_s"] = round(delay, 3)
    return {"pedestrian": look, "walk": walk}


def _leg(to: np.ndarray, speed: float) -> dict[str, Any]:
    return {"to": _pt(to), "speed": round(min(float(speed), MAX_LEADER_SPEED_MPS), 3)}


def _extra(leader: str, others: list[dict[str, Any]]) -> dict[str, Any]:
    """The scenario keys of a people walk: the leader's look, the others, and ray-cast occlusion on."""
    return {"pedestrian": leader, "others": others, "sensors": {"occlusion": True}}


def _cutter(rng: np.random.Generator, leader: str) -> str:
    """The one who cuts in: always the leader's look-alike (the draw keeps the random stream's layout)."""
    rng.random()
    return lookalike_of(leader)


def _leader_pen(rng: np.random.Generator, length: float) -> tuple[Pen, _Straight, float]:
    speed = float(rng.uniform(0.8, 1.3))
    heading = math.radians(float(rng.uniform(-10, 10)))
    pen = Pen(2.8, float(rng.uniform(-0.3, 0.3)), heading)
    straight = _Straight(pen.start, heading, speed)
    pen.straight(length, speed)
    return pen, straight, speed


def _crossing(rng: np.random.Generator):
    leader = str(rng.choice(LEADER_APPEARANCES_V1))
    pen, path, speed = _leader_pen(rng, float(rng.uniform(18.0, 26.0)))
    u, ride = float(rng.uniform(0.3, 0.45)), float(rng.uniform(1.3, 2.5))
    lateral, cross_speed = float(rng.uniform(2.5, 4.0)), float(rng.uniform(0.8, 1.4))
    side = float(rng.choice([-1.0, 1.0]))
    t_in = LEADER_DELAY_S + float(rng.uniform(5.0, 9.0))
    entry = path.slot(t_in, u)
    leave = path.slot(t_in + ride, u)
    look = _cutter(rng, leader)
    legs = [_leg(entry, cross_speed), _leg(leave, speed), _leg(leave - side * lateral * path.n, cross_speed)]
    others = [_other(look, entry + side * lateral * path.n, t_in - lateral / cross_speed, legs)]
    pen.turn(math.radians(float(rng.uniform(-40, 40))))
    pen.straight(float(rng.uniform(3.0, 6.0)), speed)
    return pen, {"speed_mps": speed, "ride_s": ride, "cross_speed_mps": cross_speed, "slot_share": u,
                 "lookalike": float(look.endswith("lookalike"))}, _extra(leader, others)


def _overtaking(rng: np.random.Generator):
    leader = str(rng.choice(LEADER_APPEARANCES_V1))
    pen, path, speed = _leader_pen(rng, float(rng.uniform(22.0, 30.0)))
    # the merge moves with the slot: only (1 - u) of the gap is room to stop in, so u stays small
    u, ride = float(rng.uniform(0.22, 0.35)), float(rng.uniform(1.3, 2.5))
    lateral = float(rng.uniform(1.1, 1.6))
    fast = float(rng.uniform(speed + 0.4, min(MAX_LEADER_SPEED_MPS, speed + 0.9)))
    merge_s = lateral / float(rng.uniform(0.6, 0.9))
    side = float(rng.choice([-1.0, 1.0]))
    behind = float(rng.uniform(2.0, 3.5))  # where the overtaker starts, behind the car, m
    # earliest entry that lets the overtaker start behind the car and reach the merge point at its speed
    s_slot0 = float((path.p0 - u * DEFAULT_TARGET_GAP_M * path.d) @ path.d)
    earliest = (s_slot0 - speed * (LEADER_DELAY_S + merge_s) + behind + fast * merge_s) / (fast - speed) + 0.5
    t_in = max(earliest, LEADER_DELAY_S + 5.0) + float(rng.uniform(0.0, 3.0))
    merge_from = path.slot(t_in - merge_s, u) + side * lateral * path.n
    parallel_s = (float(merge_from @ path.d) + behind) / fast
    start = merge_from - fast * parallel_s * path.d
    entry, leave = path.slot(t_in, u), path.slot(t_in + ride, u)
    out = leave + side * lateral * path.n + fast * 1.5 * path.d
    look = _cutter(rng, leader)
    legs = [_leg(merge_from, fast), _leg(entry, float(np.hypot(*(entry - merge_from))) / merge_s), _leg(leave, speed),
            _leg(out, fast), _leg(out + 8.0 * path.d, fast)]
    others = [_other(look, start, t_in - merge_s - parallel_s, legs)]
    return pen, {"speed_mps": speed, "overtake_mps": fast, "lateral_m": lateral, "ride_s": ride,
                 "lookalike": float(look.endswith("lookalike"))}, _extra(leader, others)


def _fork(rng: np.random.Generator):
    leader = str(rng.choice(LEADER_APPEARANCES_V1))
    speed = float(rng.uniform(0.8, 1.3))
    heading = math.radians(float(rng.uniform(-10, 10)))
    pen = Pen(2.8, float(rng.uniform(-0.3, 0.3)), heading)
    path = _Straight(pen.start, heading, speed)
    u, single_file = float(rng.uniform(0.3, 0.45)), float(rng.uniform(3.0, 6.0))
    lateral, cross_speed = float(rng.uniform(2.5, 3.5)), float(rng.uniform(0.8, 1.3))
    side = float(rng.choice([-1.0, 1.0]))
    t_in = LEADER_DELAY_S + float(rng.uniform(4.0, 7.0))
    fork_time = t_in + single_file + u * DEFAULT_TARGET_GAP_M / speed  # the leader is then at the fork
    pen.straight(speed * (fork_time - LEADER_DELAY_S), speed)
    turn = math.radians(float(rng.uniform(60, 90)))
    away = math.radians(float(rng.uniform(60, 90)))
    fork_side = float(rng.choice([-1.0, 1.0]))
    pen.turn(fork_side * turn)
    pen.straight(float(rng.uniform(6.0, 9.0)), speed)
    entry = path.slot(t_in, u)
    # the two part at the same instant, each where it walks then (the look-alike one slot behind): had the
    # look-alike walked on to the leader's turning point, a car turning after the leader would, for a moment,
    # have it nearest the point one gap ahead and count it followed
    its_fork = path.slot(fork_time, u)
    other_heading = heading - fork_side * away
    other_dir = np.array([math.cos(other_heading), math.sin(other_heading)])
    look = _cutter(rng, leader)
    others = [_other(look, entry + side * lateral * path.n, t_in - lateral / cross_speed,
                     [_leg(entry, cross_speed), _leg(its_fork, speed),
                      _leg(its_fork + float(rng.uniform(6.0, 9.0)) * other_dir, speed)])]
    return pen, {"speed_mps": speed, "single_file_s": single_file, "fork_deg": math.degrees(turn + away),
                 "lookalike": float(look.endswith("lookalike"))}, _extra(leader, others)


def _alongside(rng: np.random.Generator):
    leader = str(rng.choice(LEADER_APPEARANCES_V1))
    pen, path, speed = _leader_pen(rng, float(rng.uniform(16.0, 24.0)))
    lateral = float(rng.uniform(0.8, 1.3)) * float(rng.choice([-1.0, 1.0]))
    together = float(rng.uniform(6.0, 12.0))
    peel = math.radians(float(rng.uniform(30, 60))) * math.copysign(1.0, lateral)
    look = lookalike_of(leader) if rng.random() < 0.5 else str(rng.choice(BYSTANDERS))
    start = path.p0 + lateral * path.n
    split = path.at(LEADER_DELAY_S + together) + lateral * path.n
    heading = math.atan2(path.d[1], path.d[0]) + peel
    away = split + float(rng.uniform(5.0, 8.0)) * np.array([math.cos(heading), math.sin(heading)])
    others = [_other(look, start, LEADER_DELAY_S, [_leg(split, speed), _leg(away, speed)])]
    return pen, {"speed_mps": speed, "lateral_m": abs(lateral), "together_s": together,
                 "lookalike": float(look.endswith("lookalike"))}, _extra(leader, others)


def _standing(rng: np.random.Generator):
    leader = str(rng.choice(LEADER_APPEARANCES_V1))
    pen, path, speed = _leader_pen(rng, float(rng.uniform(16.0, 24.0)))
    count = int(rng.integers(2, 6))
    others, nearest = [], math.inf
    along = np.sort(rng.uniform(3.0, 15.0, count))
    for s in along:
        offset = float(rng.uniform(0.8, 2.5)) * float(rng.choice([-1.0, 1.0]))
        nearest = min(nearest, abs(offset))
        look = lookalike_of(leader) if rng.random() < 0.5 else str(rng.choice(BYSTANDERS))
        others.append(_other(look, path.p0 + s * path.d + offset * path.n, 0.0, []))
    return pen, {"speed_mps": speed, "standing": float(count), "nearest_m": nearest}, \
        _extra(leader, others)


PEOPLE_FAMILIES = {
    "crossing": ("someone crosses between the car and the leader and walks with it a moment", {
        "speed_mps": "leader's speed, m/s", "ride_s": "time walking in the gap, s",
        "cross_speed_mps": "crossing speed, m/s", "slot_share": "where in the gap, share of it from the leader",
        "lookalike": "1 if the one crossing is the leader's look-alike"}, _crossing),
    "alongside": ("someone walks beside the leader, then peels off", {
        "speed_mps": "leader's speed, m/s", "lateral_m": "distance beside, m", "together_s": "time together, s",
        "lookalike": "1 if a look-alike"}, _alongside),
    "overtaking": ("someone overtakes the car, cuts in between it and the leader, walks on past", {
        "speed_mps": "leader's speed, m/s", "overtake_mps": "overtaker's speed, m/s",
        "lateral_m": "lateral distance while passing the car, m", "ride_s": "time in the gap, s",
        "lookalike": "1 if a look-alike"}, _overtaking),
    "standing": ("people stand near the path", {
        "speed_mps": "leader's speed, m/s", "standing": "people standing", "nearest_m": "nearest to the path, m"},
        _standing),
    "fork": ("a look-alike walks in single file with the leader, then goes the other way at a fork", {
        "speed_mps": "leader's speed, m/s", "single_file_s": "time in single file, s",
        "fork_deg": "angle between their ways, deg", "lookalike": "1 if a look-alike"}, _fork),
}


# -- independent checks ------------------------------------------------------
def _plan(walk: dict[str, Any], look: str) -> WalkPlan:
    legs = [PauseLeg(leg["pause"]) if "pause" in leg else Waypoint(leg["to"][0], leg["to"][1], leg["speed"])
            for leg in walk["legs"]]
    return WalkPlan.from_legs(tuple(walk["start"]), legs, start_heading_rad=walk.get("start_heading_rad", 0.0),
                              start_delay_s=walk.get("start_delay_s", 0.0), pedestrian_id=look)


def _track(plan: WalkPlan, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(x, y, walked, present)`` of a plan at each time (the plans are piecewise linear in time)."""
    walked = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(plan.xs_m), np.diff(plan.ys_m)))])
    return (np.interp(times, plan.times_s, plan.xs_m), np.interp(times, plan.times_s, plan.ys_m),
            np.interp(times, plan.times_s, walked), times < plan.vanish_at_s)


def _gap_car(leader: WalkPlan, walked: np.ndarray, camera: StereoCamera) -> tuple[np.ndarray, ...]:
    """Pose ``(x, y, yaw)`` per step of a car whose camera mount is a target gap behind the leader along its path.

    The path runs from the mount's start point to the leader's start, then along the leader's walk; until
    the leader has walked that far the car stands at its start.
    """
    xs = np.concatenate([[camera.forward_offset_m], leader.xs_m])
    ys = np.concatenate([[0.0], leader.ys_m])
    seg = np.hypot(np.diff(xs), np.diff(ys))
    keep = np.concatenate([[True], seg > 0.0])  # drop repeated knots (pauses)
    xs, ys = xs[keep], ys[keep]
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(xs), np.diff(ys)))])
    along = np.clip(s[1] + walked - DEFAULT_TARGET_GAP_M, 0.0, s[-1])
    k = np.clip(np.searchsorted(s, along, side="right") - 1, 0, len(s) - 2)
    yaw = np.arctan2(ys[k + 1] - ys[k], xs[k + 1] - xs[k])
    mx, my = np.interp(along, s, xs), np.interp(along, s, ys)
    off = camera.forward_offset_m
    return mx - off * np.cos(yaw), my - off * np.sin(yaw), yaw


def _timeline(doc: dict[str, Any]) -> dict[str, Any]:
    """Every check step at once: times, the gap-holding car's pose and speed, the leader's and the others' tracks."""
    camera = StereoCamera()
    times = np.arange(0.0, float(doc["duration_s"]), CHECK_DT_S)
    leader = _plan(doc["walk"], doc.get("pedestrian", "A"))
    lx, ly, walked, lp = _track(leader, times)
    cx, cy, cyaw = _gap_car(leader, walked, camera)
    speed = np.concatenate([[0.0], np.hypot(np.diff(cx), np.diff(cy)) / CHECK_DT_S])
    looks = [o["pedestrian"] for o in doc.get("others", [])]
    tracks = [_track(_plan(o["walk"], o["pedestrian"]), times) for o in doc.get("others", [])]
    shape = (len(times), len(tracks))
    ox = np.column_stack([t[0] for t in tracks]) if tracks else np.zeros(shape)
    oy = np.column_stack([t[1] for t in tracks]) if tracks else np.zeros(shape)
    op = np.column_stack([t[3] for t in tracks]) if tracks else np.zeros(shape, bool)
    return {"t": times, "car": (cx, cy, cyaw), "speed": speed, "leader": (lx, ly, lp), "others": (ox, oy, op),
            "looks": looks, "camera": camera}


def people_problems(doc: dict[str, Any]) -> list[str]:
    """What makes a document with others infeasible (empty: feasible), from the document alone.

    Nobody starts overlapping anyone or on the car; every other person
    walks at most :data:`MAX_LEADER_SPEED_MPS` inside the arena less its
    margin, and never steps into the way of the gap-holding
    car (its body widened by a person's radius and :data:`WAY_MARGIN_M`)
    closer to its front than that car's :func:`car_stopping_distance_m`.
    """
    problems = []
    x0, x1, y0, y1 = ARENA
    m = ARENA_MARGIN_M
    for i, other in enumerate(doc.get("others", [])):
        walk = other["walk"]
        points = [walk["start"]] + [leg["to"] for leg in walk["legs"] if "to" in leg]
        if any(leg.get("speed", 0.0) > MAX_LEADER_SPEED_MPS + 1e-9 for leg in walk["legs"]):
            problems.append(f"others[{i}] walks faster than {MAX_LEADER_SPEED_MPS} m/s")
        if any(not (x0 + m <= x <= x1 - m and y0 + m <= y <= y1 - m) for x, y in points):
            problems.append(f"others[{i}] leaves the arena less {m} m")
    if not doc.get("others"):
        return problems
    plans = [_plan(o["walk"], o["pedestrian"]) for o in doc["others"]]
    problems += start_overlaps(_plan(doc["walk"], doc.get("pedestrian", "A")), plans, 0.0, 0.0, 0.0, VehicleParams())
    line = _timeline(doc)
    vehicle = VehicleParams()
    half_length, half_width = vehicle.length_m / 2.0, vehicle.width_m / 2.0
    cx, cy, cyaw = (a[:, None] for a in line["car"])
    ox, oy, op = line["others"]
    radius = np.array([appearance(look).body_radius_m for look in line["looks"]])[None, :]
    c, s = np.cos(cyaw), np.sin(cyaw)
    along = c * (ox - cx) + s * (oy - cy)
    across = -s * (ox - cx) + c * (oy - cy)
    in_way = op & (np.abs(across) < half_width + radius + WAY_MARGIN_M) & (along > -half_length)
    steps_in = in_way & ~np.vstack([np.ones((1, in_way.shape[1]), bool), in_way[:-1]])  # not at the first instant
    room = along - half_length - radius
    need = np.array([car_stopping_distance_m(v) for v in line["speed"]])[:, None]
    for k, i in zip(*np.nonzero(steps_in & (room < need))):
        problems.append(f"others[{i}] steps into the car's way at {line['t'][k]:.2f} s {room[k, i]:.2f} m ahead "
                        f"of it, inside its stopping distance {need[k, 0]:.2f} m")
    return problems


def hiding(doc: dict[str, Any]) -> tuple[float, float]:
    """How long a gap-holding car loses the leader behind others, and how near a look-alike is when it reappears.

    Returns the longest such time, s, and the distance from the leader to
    its nearest look-alike at the end of it, m (inf: none in the scene).
    The leader counts as hidden when it is in the camera's view and depth
    range but less than :data:`~vehicle_model.visibility.VISIBLE_FRACTION`
    of its body is seen past the others (clutter left out: people only).
    """
    line = _timeline(doc)
    camera, looks = line["camera"], line["looks"]
    leader_look = appearance(doc.get("pedestrian", "A"))
    twin = lookalike_of(doc.get("pedestrian", "A"))
    cx, cy, cyaw = line["car"]
    lx, ly, lp = line["leader"]
    ox, oy, op = line["others"]
    fwd, left = camera.relative(cx, cy, cyaw, lx, ly)
    in_sight = lp & camera.in_view(fwd, left, leader_look.detection_height_m)
    # only a step with someone nearer than the leader and near its bearing can hide it: ray-cast those alone
    ofwd, oleft = camera.relative(cx[:, None], cy[:, None], cyaw[:, None], ox, oy)
    nearer = op & (np.hypot(ofwd, oleft) < np.hypot(fwd, left)[:, None])
    close = np.abs(np.arctan2(oleft, ofwd) - np.arctan2(left, fwd)[:, None]) < 0.8
    hidden = np.zeros(len(line["t"]), bool)
    candidates = np.flatnonzero(in_sight & (nearer & close).any(axis=1))
    hidden[candidates] = leader_fractions(camera, (cx, cy, cyaw), (lx, ly), leader_look, (ox, oy, op),
                                          [appearance(look) for look in looks], candidates) < VISIBLE_FRACTION
    longest, reappear_gap, run = 0.0, math.inf, 0
    for step in range(len(hidden)):
        k = int(step)
        if hidden[k]:
            run += 1
            continue
        if run and in_sight[k] and run * CHECK_DT_S >= longest:
            twins = [math.hypot(ox[k, j] - lx[k], oy[k, j] - ly[k]) for j, look in enumerate(looks)
                     if look == twin and op[k, j]]
            longest, reappear_gap = run * CHECK_DT_S, min(twins, default=math.inf)
        if in_sight[k] or not lp[k]:
            run = 0
    return longest, reappear_gap
