"""Procedural walks: named families with difficulty parameters, drawn from a seeded generator.

A family turns a generation seed into one walk: a scenario document (the
YAML schema of :func:`eval.episode.scenarios.load_scenario`) plus the
difficulty features it drew (``walk_info.features``), which the benchmark
uses to say which walk breaks which follower.  The same family and seed
give the same document, bit for bit.

Every walk is feasible by construction, and :func:`feasibility_problems`
checks it independently of the generator (a test runs it over every walk of
every suite):

- the leader never walks faster than :data:`MAX_LEADER_SPEED_MPS`;
- a step back toward the car ends at least :data:`STEP_BACK_CLEARANCE_M`
  ahead of where a car holding the default target gap would stand (the car
  cannot reverse), so a step back is at most ``gap - clearance`` long;
- the walk stays inside the arena (:data:`ARENA`, closed by walls that the
  camera sees) with :data:`ARENA_MARGIN_M` to spare, starts at least
  ``gap + clearance`` from the vehicle's start point and first walks away from it.

The vehicle always starts at the origin facing +x; the walks head mostly
along +x.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from eval.episode.pen import (
    ARENA,
    ARENA_MARGIN_M,
    MAX_LEADER_SPEED_MPS,
    MAX_STEP_BACK_M,
    STEP_BACK_CLEARANCE_M,
    TAIL_S,
    Pen,
    arena_walls,
)
from eval.episode.people_walks import PEOPLE_FAMILIES, people_problems
from followers.contract import DEFAULT_TARGET_GAP_M
from vehicle_model.errors import ConfigError
from vehicle_model.pedestrian import APPEARANCES, LEADER_APPEARANCES_V1


def _meander(pen: Pen, rng: np.random.Generator, legs: int, speed: tuple[float, float] = (0.9, 1.4),
             max_turn_deg: float = 40.0, pause_prob: float = 0.15) -> None:
    for _ in range(legs):
        pen.turn(float(rng.uniform(-1, 1)) * math.radians(max_turn_deg))
        pen.steer_home()
        pen.straight(float(rng.uniform(2.0, 4.5)), float(rng.uniform(*speed)))
        if rng.random() < pause_prob:
            pen.pause(float(rng.uniform(0.5, 2.5)))


@dataclass(frozen=True)
class Family:
    """A family of walks: what it stresses and the difficulty features it draws.

    Attributes
    ----------
    name
        Lower-case id (``curve``, ``step-back``...).
    description
        One line.
    features
        Feature name -> its unit and meaning.
    draw
        ``draw(rng) -> (pen, features, extra)``: the walk, the drawn features
        and extra scenario keys (``sensors``, ``clutter``, ``pedestrian``).
    """

    name: str
    description: str
    features: dict[str, str]
    draw: Callable[[np.random.Generator], tuple[Pen, dict[str, float], dict[str, Any]]]


def _curve(rng: np.random.Generator):
    min_radius = float(rng.uniform(1.0, 4.0))
    speed = float(rng.uniform(0.8, 1.5))
    pen = Pen(2.5, 0.0)
    pen.straight(2.0, speed)
    side = float(rng.choice([-1.0, 1.0]))
    for _ in range(int(rng.integers(3, 6))):
        pen.arc(min_radius * float(rng.uniform(1.0, 1.8)), side * math.radians(float(rng.uniform(50, 120))), speed)
        side = -side
        pen.steer_home(math.radians(100))
        pen.straight(float(rng.uniform(1.0, 3.0)), speed)
    return pen, {"min_radius_m": min_radius, "speed_mps": speed}, {}


def _speed_profile(rng: np.random.Generator):
    sprint = float(rng.uniform(1.4, MAX_LEADER_SPEED_MPS))
    stops = int(rng.integers(1, 5))
    stop_s = float(rng.uniform(1.0, 4.0))
    pen = Pen(2.5, 0.0)
    for k in range(stops + 1):
        pen.turn(math.radians(float(rng.uniform(-30, 30))))
        pen.steer_home()
        pen.straight(float(rng.uniform(2.0, 4.0)), float(rng.uniform(0.7, 1.2)))
        pen.straight(float(rng.uniform(2.0, 5.0)), sprint)
        if k < stops:
            pen.pause(stop_s)
    return pen, {"sprint_mps": sprint, "stops": float(stops), "stop_s": stop_s}, {}


def _step_back(rng: np.random.Generator):
    length = float(rng.uniform(0.2, MAX_STEP_BACK_M))
    count = int(rng.integers(1, 4))
    back_speed = float(rng.uniform(0.5, 1.0))
    pen = Pen(2.5, 0.0)
    for _ in range(count):
        pen.turn(math.radians(float(rng.uniform(-25, 25))))
        pen.steer_home()
        pen.straight(float(rng.uniform(3.0, 5.0)), float(rng.uniform(0.9, 1.4)))
        pen.pause(float(rng.uniform(1.5, 3.0)))
        pen.back(length, back_speed)
        pen.pause(float(rng.uniform(1.0, 2.5)))
    pen.straight(float(rng.uniform(2.0, 4.0)), 1.1)
    return pen, {"step_back_m": length, "step_backs": float(count), "back_speed_mps": back_speed}, {}


def _lateral_exit(rng: np.random.Generator):
    offset = float(rng.uniform(1.5, 4.0))
    exit_speed = float(rng.uniform(1.2, MAX_LEADER_SPEED_MPS))
    away = float(rng.uniform(1.0, 5.0))
    side = float(rng.choice([-1.0, 1.0]))
    pen = Pen(2.5, 0.0)
    pen.straight(float(rng.uniform(3.0, 5.0)), 1.2)
    pen.sidestep(side * offset, exit_speed)
    pen.straight(away, 1.2)
    pen.sidestep(-side * offset * float(rng.uniform(0.6, 1.0)), exit_speed)
    pen.straight(float(rng.uniform(3.0, 5.0)), 1.2)
    return pen, {"exit_offset_m": offset, "exit_speed_mps": exit_speed, "away_m": away}, {}


def _spiral(rng: np.random.Generator):
    end_radius = float(rng.uniform(1.0, 2.0))
    turns = float(rng.uniform(0.75, 1.75))
    speed = float(rng.uniform(0.8, 1.3))
    pen = Pen(2.5, 0.0)
    pen.straight(float(rng.uniform(3.0, 5.0)), speed)
    side = float(rng.choice([-1.0, 1.0]))
    pieces = max(2, round(turns * 4))
    for k in range(pieces):
        radius = 4.0 + (end_radius - 4.0) * (k + 1) / pieces
        pen.arc(radius, side * turns * 2 * math.pi / pieces, speed)
    pen.steer_home(math.radians(100))
    pen.straight(3.0, speed)
    return pen, {"end_radius_m": end_radius, "turns": turns, "speed_mps": speed}, {}


def _u_turn(rng: np.random.Generator):
    radius = float(rng.uniform(1.0, 2.5))
    count = int(rng.integers(1, 3))
    speed = float(rng.uniform(0.8, 1.3))
    pen = Pen(2.5, 0.0)
    side = float(rng.choice([-1.0, 1.0]))
    for _ in range(count):
        pen.straight(float(rng.uniform(4.0, 7.0)), speed)
        pen.arc(radius, side * math.pi, speed)
        pen.straight(float(rng.uniform(2.0, 4.0)), speed)
        pen.arc(radius, side * math.pi, speed)
        side = -side
    pen.straight(3.0, speed)
    return pen, {"radius_m": radius, "u_turns": float(2 * count), "speed_mps": speed}, {}


def _start_offset(rng: np.random.Generator):
    bearing = math.radians(float(rng.uniform(-110, 110)))
    distance = float(rng.uniform(2.6, 5.0))
    pen = Pen(distance * math.cos(bearing), distance * math.sin(bearing), heading=bearing / 2)
    _meander(pen, rng, int(rng.integers(4, 7)))
    return pen, {"start_bearing_deg": abs(math.degrees(bearing)), "start_distance_m": distance}, {}


def _sensing(rng: np.random.Generator):
    sensors = {"noise_scale": float(rng.uniform(1.0, 3.0)), "dropout_prob": float(rng.uniform(0.05, 0.4)),
               "latency_s": float(rng.uniform(0.0667, 0.2)), "haze_extinction_per_m": float(rng.uniform(0.0, 0.1))}
    pen = Pen(2.5, 0.0)
    _meander(pen, rng, int(rng.integers(4, 7)))
    features = {"noise_scale": sensors["noise_scale"], "dropout_prob": sensors["dropout_prob"],
                "latency_s": sensors["latency_s"], "haze_per_m": sensors["haze_extinction_per_m"]}
    return pen, features, {"sensors": {k: round(v, 4) for k, v in sensors.items()}}


def _clutter(rng: np.random.Generator):
    pen = Pen(2.5, 0.0)
    _meander(pen, rng, int(rng.integers(4, 7)))
    decoys = int(rng.integers(2, 7))
    offset = float(rng.uniform(0.8, 2.5))
    points = [pen.start] + [tuple(leg["to"]) for leg in pen.legs if "to" in leg]
    clutter = []
    for _ in range(decoys):
        k = int(rng.integers(1, len(points)))
        (ax, ay), (bx, by) = points[k - 1], points[k]
        t = float(rng.uniform(0.2, 0.8))
        length = math.hypot(bx - ax, by - ay) or 1.0
        side = float(rng.choice([-1.0, 1.0]))
        x = ax + t * (bx - ax) - side * offset * (by - ay) / length
        y = ay + t * (by - ay) + side * offset * (bx - ax) / length
        person = APPEARANCES[str(rng.choice(LEADER_APPEARANCES_V1))]
        clutter.append({"kind": "pole", "at": [round(x, 3), round(y, 3)],
                        "height": round(person.height_m * float(rng.uniform(0.95, 1.05)), 3),
                        "radius": round(person.body_radius_m * float(rng.uniform(0.7, 1.0)), 3),
                        "rgb": list(person.shirt_rgb)})
    return pen, {"decoys": float(decoys), "decoy_offset_m": offset}, {"clutter": clutter}


FAMILIES: dict[str, Family] = {f.name: f for f in (
    Family("curve", "alternating arcs down to a 1 m radius", {
        "min_radius_m": "tightest arc's radius, m", "speed_mps": "walking speed, m/s"}, _curve),
    Family("speed-profile", "walks, sprints up to 1.8 m/s and dead stops", {
        "sprint_mps": "sprint speed, m/s", "stops": "dead stops", "stop_s": "length of each stop, s"},
        _speed_profile),
    Family("step-back", "stops, then steps back toward the car", {
        "step_back_m": "length of each step back, m", "step_backs": "how many",
        "back_speed_mps": "speed of the step back, m/s"}, _step_back),
    Family("lateral-exit", "sidesteps out of the view, walks on, comes back", {
        "exit_offset_m": "sidestep, m", "exit_speed_mps": "sidestep speed, m/s",
        "away_m": "distance walked while aside, m"}, _lateral_exit),
    Family("spiral", "an inward spiral ending at a 1-2 m radius", {
        "end_radius_m": "final radius, m", "turns": "full turns", "speed_mps": "walking speed, m/s"}, _spiral),
    Family("u-turn", "walks out and back round tight U-turns", {
        "radius_m": "U-turn radius, m", "u_turns": "how many", "speed_mps": "walking speed, m/s"}, _u_turn),
    Family("start-offset", "starts off the car's axis, often outside the view", {
        "start_bearing_deg": "start bearing from the camera's axis, deg",
        "start_distance_m": "start distance, m"}, _start_offset),
    Family("sensing", "a meander under noise, dropouts, latency and haze", {
        "noise_scale": "factor on sensor noise", "dropout_prob": "detection dropout probability",
        "latency_s": "detection latency, s", "haze_per_m": "haze extinction, 1/m"}, _sensing),
    Family("clutter", "a meander past person-sized poles in the pedestrians' colours", {
        "decoys": "person-like poles", "decoy_offset_m": "their distance from the path, m"}, _clutter),
)}


def _people_family(name: str) -> Family:
    description, features, draw = PEOPLE_FAMILIES[name]
    return Family(name, description, features, draw)


def _clutter_bare(rng: np.random.Generator):
    pen, features, _ = _clutter(rng)
    return pen, features, {}


#: The families of the v1 suites (tune-v1, test-v1).
FAMILIES_V1 = tuple(FAMILIES)
#: The families with other people in the scene (:mod:`eval.episode.people_walks`).
PEOPLE_FAMILY_NAMES = ("crossing", "alongside", "overtaking", "standing", "fork")
# appended after the v1 families: a family's index seeds its walks, so those of tune-v1 and test-v1 stay
FAMILIES.update({f.name: f for f in (
    *(_people_family(name) for name in PEOPLE_FAMILY_NAMES),
    Family("clutter-bare", "a clutter walk without its poles (same generation seed, same walk)",
           FAMILIES["clutter"].features, _clutter_bare),
)})
#: Families that draw from another family's generator (same seed, same walk).
SAME_DRAW_AS = {"clutter-bare": "clutter"}

_ATTEMPTS = 50


def generate_walk(family: str, generation_seed: int, name: str) -> dict[str, Any]:
    """The scenario document of one procedural walk.

    Parameters
    ----------
    family
        A key of :data:`FAMILIES`.
    generation_seed
        Seeds the draw (>= 0); the same seed gives the same walk.
    name
        The scenario's name.

    Raises
    ------
    ConfigError
        For an unknown family.
    """
    if family not in FAMILIES:
        raise ConfigError(f"unknown walk family {family!r} (known: {', '.join(FAMILIES)})")
    rng = np.random.default_rng([generation_seed, list(FAMILIES).index(SAME_DRAW_AS.get(family, family))])
    for _ in range(_ATTEMPTS):
        pen, features, extra = FAMILIES[family].draw(rng)
        doc = _document(pen, features, extra, family, generation_seed, name)
        if not feasibility_problems(doc):
            return doc
    raise ConfigError(f"family {family!r} drew no feasible walk from seed {generation_seed} in {_ATTEMPTS} tries")


def _document(pen: Pen, features: dict[str, float], extra: dict[str, Any], family: str, seed: int,
              name: str) -> dict[str, Any]:
    start_delay = 1.0
    doc: dict[str, Any] = {
        "name": name, "version": 1, "description": FAMILIES[family].description,
        "duration_s": round(min(90.0, start_delay + pen.time_s + TAIL_S), 1),
        "walk": {"start": [round(pen.start[0], 3), round(pen.start[1], 3)], "start_delay_s": start_delay,
                 "start_heading_rad": round(math.atan2(pen.start[1], pen.start[0]), 4), "legs": pen.legs},
        "walk_info": {"family": family, "generation_seed": seed,
                      "features": {k: round(float(v), 4) for k, v in features.items()}},
    }
    doc.update({k: v for k, v in extra.items() if k != "clutter"})
    doc["clutter"] = list(extra.get("clutter", [])) + arena_walls()
    return doc


def feasibility_problems(doc: dict[str, Any], target_gap_m: float = DEFAULT_TARGET_GAP_M) -> list[str]:
    """What makes a walk document infeasible for a follower (empty: feasible).

    Checked from the legs alone, not from how they were drawn: speeds, step
    backs toward the car (a leg against the last forward direction), the
    arena and the start's distance from the camera.
    """
    problems = []
    walk = doc["walk"]
    points = [tuple(walk["start"])]
    x0, x1, y0, y1 = ARENA
    m = ARENA_MARGIN_M
    forward: np.ndarray | None = None
    backed = 0.0
    first = True
    for i, leg in enumerate(walk["legs"]):
        if "pause" in leg:
            continue
        if leg["speed"] > MAX_LEADER_SPEED_MPS + 1e-9:
            problems.append(f"leg {i}: speed {leg['speed']} m/s > {MAX_LEADER_SPEED_MPS}")
        here, there = np.array(points[-1]), np.array(leg["to"], dtype=float)
        step = there - here
        length = float(np.hypot(*step))
        points.append(tuple(there))
        if length == 0.0:
            continue
        direction = step / length
        if first and float(direction @ here) < 0.0:
            problems.append("the first leg walks toward the car")
        first = False
        if forward is None or float(direction @ forward) >= 0.0:
            forward, backed = direction, 0.0
        else:
            backed += length * float(-(direction @ forward))
            if backed > target_gap_m - STEP_BACK_CLEARANCE_M + 1e-6:
                problems.append(f"leg {i}: steps back {backed:.2f} m toward the car, more than the target gap "
                                f"{target_gap_m} m less {STEP_BACK_CLEARANCE_M} m")
    for x, y in points:
        if not (x0 + m <= x <= x1 - m and y0 + m <= y <= y1 - m):
            problems.append(f"point ({x:.2f}, {y:.2f}) is outside the arena less {m} m")
            break
    if math.hypot(*points[0]) < target_gap_m + STEP_BACK_CLEARANCE_M:
        problems.append(f"starts {math.hypot(*points[0]):.2f} m from the vehicle, closer than the target gap "
                        f"+ {STEP_BACK_CLEARANCE_M} m")
    if doc.get("others"):
        problems += people_problems(doc)
    return problems
