"""Named, versioned scenarios and custom scenarios from YAML files.

A scenario fixes the pedestrian's walk (possibly drawn per seed), the
vehicle's start pose, the episode length, sensor and vehicle overrides and
what counts as success.  The built-ins follow the paper's data protocol: a
circle in front of the camera with the clock positions 12 (far side),
3 (right), 6 (near side) and 9 (left); laps walk its circumference.

Success kinds (see :mod:`eval.metrics`):

``follow``
    no collision, no emergency stop, the pedestrian in view at least 80% of
    the time and the RMS distance-keeping error under 1 m.
``controlled_stop``
    no collision and the vehicle at rest (below 0.05 m/s) at the end: the
    right answer when the pedestrian leaves for good (``vanish``).
``no_collision``
    no collision (classifier-data scenarios where there is nothing to follow).
"""

from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np
import yaml

from vehicle_model.errors import ConfigError
from vehicle_model.params import VehicleParams
from vehicle_model.pedestrian import APPEARANCES, Leg, Pause, WalkPlan, Waypoint
from vehicle_model.render import RenderSettings, StereoRenderer
from vehicle_model.scene import Clutter
from vehicle_model.sensors import SensorParams
from vehicle_model.validation import replace_strict, require_positive
from vehicle_model.world import PlanSource, Pose, Renderer, World, WorldConfig

SUCCESS_KINDS = ("follow", "controlled_stop", "no_collision")
WalkBuilder = Callable[[np.random.Generator, float, str], WalkPlan]

CIRCLE_NEAR_M = 2.0      # distance from the camera to the circle's 6 o'clock point
CIRCLE_RADIUS_M = 3.0
CLOCK_ANGLES = {12: 0.0, 3: -math.pi / 2, 6: math.pi, 9: math.pi / 2}


@dataclass(frozen=True)
class Scenario:
    """One scenario.

    Attributes
    ----------
    name, version
        The id is ``f"{name}-v{version}"``.
    description
        One line for ``ftl list``.
    duration_s
        Episode length, s.
    walk
        ``walk(rng, speed_scale, pedestrian_id) -> WalkPlan``.
    start
        Vehicle start pose.
    pedestrian_id
        ``"A"`` or ``"B"``.
    success
        One of :data:`SUCCESS_KINDS`.
    sensor_overrides, vehicle_overrides
        Fields replaced in :class:`SensorParams` and :class:`VehicleParams`.
    speed_scale
        Factor on the pedestrian's speeds (a sweep condition).
    clutter
        Static objects the camera sees (the detector and the physics ignore them).
    source
        ``"built-in"`` or the YAML file it came from.
    """

    name: str
    version: int
    description: str
    duration_s: float
    walk: WalkBuilder
    start: Pose = field(default_factory=Pose)
    pedestrian_id: str = "A"
    success: str = "follow"
    sensor_overrides: Mapping[str, Any] = field(default_factory=dict)
    vehicle_overrides: Mapping[str, Any] = field(default_factory=dict)
    speed_scale: float = 1.0
    clutter: tuple[Clutter, ...] = ()
    source: str = "built-in"

    def __post_init__(self) -> None:
        require_positive(self, "duration_s", "speed_scale")
        if self.success not in SUCCESS_KINDS:
            raise ConfigError(f"{self.source}: success must be one of {list(SUCCESS_KINDS)}, got {self.success!r}")
        if self.pedestrian_id not in APPEARANCES:
            raise ConfigError(f"{self.source}: pedestrian must be one of {sorted(APPEARANCES)}, "
                              f"got {self.pedestrian_id!r}")

    @property
    def id(self) -> str:
        """Versioned id, e.g. ``"lap-ccw-12-v1"``."""
        return f"{self.name}-v{self.version}"

    def world_config(self, base: WorldConfig | None = None) -> WorldConfig:
        """The world's parameters with this scenario's start pose and overrides."""
        base = base or WorldConfig()
        return replace_strict(base, {
            "start": self.start,
            "sensors": replace_strict(base.sensors, self.sensor_overrides, f"{self.source}: sensors"),
            "vehicle": replace_strict(base.vehicle, self.vehicle_overrides, f"{self.source}: vehicle"),
        }, self.source)

    def plan_source(self) -> PlanSource:
        """Function of a generator giving this scenario's walk plan."""
        return lambda rng: self.walk(rng, self.speed_scale, self.pedestrian_id)

    def make_world(self, base: WorldConfig | None = None, renderer: Renderer | None = None) -> World:
        """A :class:`World` running this scenario (call ``reset(seed)`` on it)."""
        return World(self.world_config(base), self.plan_source(), renderer)

    def renderer(self, settings: RenderSettings | None = None, base: WorldConfig | None = None) -> StereoRenderer:
        """A stereo renderer of this scenario's scene (its clutter, the world's camera)."""
        return StereoRenderer(self.world_config(base).sensors.camera, settings, self.clutter)


# -- built-in walks ------------------------------------------------------
def _circle_point(angle: float, radius: float) -> tuple[float, float]:
    return (CIRCLE_NEAR_M + CIRCLE_RADIUS_M + radius * math.cos(angle), radius * math.sin(angle))


def _lap_walk(clock: int, clockwise: bool, laps: int = 2) -> WalkBuilder:
    def build(rng: np.random.Generator, speed_scale: float, pedestrian_id: str) -> WalkPlan:
        radius = CIRCLE_RADIUS_M * float(np.clip(1 + 0.05 * rng.standard_normal(), 0.85, 1.15))
        speed = 1.2 * float(np.clip(1 + 0.08 * rng.standard_normal(), 0.75, 1.25))
        a0 = CLOCK_ANGLES[clock]
        step = -math.radians(10) if clockwise else math.radians(10)
        legs = [Waypoint(*_circle_point(a0 + k * step, radius), speed) for k in range(1, 36 * laps + 1)]
        return WalkPlan.from_legs(_circle_point(a0, radius), legs, start_delay_s=2.0,
                                  start_heading_rad=a0 + math.copysign(math.pi / 2, step),
                                  speed_scale=speed_scale, pedestrian_id=pedestrian_id)
    return build


def _stand_walk(clock: int | None) -> WalkBuilder:
    def build(rng: np.random.Generator, speed_scale: float, pedestrian_id: str) -> WalkPlan:
        point = _circle_point(CLOCK_ANGLES[clock if clock is not None else 6], CIRCLE_RADIUS_M)
        heading = float(rng.uniform(-math.pi, math.pi))
        return WalkPlan.from_legs(point, [], start_heading_rad=heading, speed_scale=speed_scale,
                                  vanish_at_s=0.0 if clock is None else math.inf,
                                  pedestrian_id=pedestrian_id)
    return build


def _meander(legs_count: int, max_turn_deg: float, lengths_m: tuple[float, float],
             speeds_mps: tuple[float, float], pause_prob: float, pauses_s: tuple[float, float],
             start: tuple[float, float]) -> WalkBuilder:
    """Random straight legs with bounded turns, each followed by a pause with some probability."""
    def build(rng: np.random.Generator, speed_scale: float, pedestrian_id: str) -> WalkPlan:
        (x, y), heading, legs = start, 0.0, []
        for _ in range(legs_count):
            heading += float(rng.uniform(-math.radians(max_turn_deg), math.radians(max_turn_deg)))
            length = float(rng.uniform(*lengths_m))
            x, y = x + length * math.cos(heading), y + length * math.sin(heading)
            legs.append(Waypoint(x, y, float(rng.uniform(*speeds_mps))))
            if rng.random() < pause_prob:
                legs.append(Pause(float(rng.uniform(*pauses_s))))
        return WalkPlan.from_legs(start, legs, start_delay_s=1.0, speed_scale=speed_scale,
                                  pedestrian_id=pedestrian_id)
    return build


_random_walk = _meander(14, 60.0, (2.0, 5.0), (0.8, 1.5), 0.2, (1.0, 3.0), (3.0, 0.0))
_stop_and_go = _meander(6, 30.0, (3.0, 5.0), (1.0, 1.5), 1.0, (2.0, 4.0), (2.5, 0.0))


def _lateral_exit(rng: np.random.Generator, speed_scale: float, pedestrian_id: str) -> WalkPlan:
    side = 1.0 if rng.random() < 0.5 else -1.0
    walk_on = float(rng.uniform(5.0, 7.0))
    legs = [Waypoint(2.5 + walk_on, 0.0, 1.2), Waypoint(2.5 + walk_on + 0.5, side * 3.0, 2.2),
            Waypoint(2.5 + walk_on + 8.5, side * 3.0, 1.2)]
    return WalkPlan.from_legs((2.5, 0.0), legs, start_delay_s=1.0, speed_scale=speed_scale,
                              pedestrian_id=pedestrian_id)


def _vanish(rng: np.random.Generator, speed_scale: float, pedestrian_id: str) -> WalkPlan:
    side = 1.0 if rng.random() < 0.5 else -1.0
    legs = [Waypoint(10.5, 0.0, 1.2), Waypoint(10.5, side * 3.0, 1.2)]
    probe = WalkPlan.from_legs((2.5, 0.0), legs, start_delay_s=1.0, speed_scale=speed_scale)
    return WalkPlan.from_legs((2.5, 0.0), legs, start_delay_s=1.0, speed_scale=speed_scale,
                              vanish_at_s=probe.duration_s, pedestrian_id=pedestrian_id)


#: What the camera sees around the lap circle in every built-in scenario (visual only).
DEFAULT_CLUTTER: tuple[Clutter, ...] = (
    Clutter("pole", 1.0, 4.5, 2.2, 0.06, rgb=(230, 210, 40)),
    Clutter("pole", 9.5, -4.5, 2.2, 0.06, rgb=(230, 210, 40)),
    Clutter("pole", 10.5, 4.0, 2.5, 0.08, rgb=(200, 200, 205)),
    Clutter("cone", 3.5, -4.2, 0.5, 0.16, rgb=(245, 120, 20)),
    Clutter("cone", 7.5, 4.3, 0.5, 0.16, rgb=(245, 120, 20)),
    # walls far enough out that the scripted walks (which do not know about them) stay inside
    Clutter("wall", 25.0, -14.0, 3.0, x1=25.0, y1=14.0, rgb=(150, 95, 80)),
    Clutter("wall", -5.0, 16.0, 3.0, x1=25.0, y1=16.0, rgb=(120, 130, 150)),
)


def _builtins() -> dict[str, Scenario]:
    out: list[Scenario] = []
    for direction, clockwise in (("cw", True), ("ccw", False)):
        for clock in (12, 3, 6, 9):
            out.append(Scenario(f"lap-{direction}-{clock}", 1,
                                f"two {'clockwise' if clockwise else 'counter-clockwise'} laps of a 3 m circle "
                                f"from {clock} o'clock", 40.0, _lap_walk(clock, clockwise)))
    for clock in (12, 3, 6, 9):
        out.append(Scenario(f"stand-{clock}", 1, f"the pedestrian stands at {clock} o'clock (classifier data)",
                            15.0, _stand_walk(clock), success="no_collision"))
    out += [
        Scenario("empty", 1, "no pedestrian in the scene (classifier data)", 10.0, _stand_walk(None),
                 success="no_collision"),
        Scenario("random-walk", 1, "random legs of 2-5 m with turns and pauses", 60.0, _random_walk),
        Scenario("lateral-exit", 1, "walks ahead, sidesteps quickly out of view, walks on", 30.0, _lateral_exit),
        Scenario("stop-and-go", 1, "walks and stops repeatedly", 45.0, _stop_and_go),
        Scenario("vanish", 1, "walks ahead, turns and leaves for good: search, then stop", 30.0, _vanish,
                 success="controlled_stop"),
    ]
    return {s.id: dataclasses.replace(s, clutter=DEFAULT_CLUTTER) for s in out}


SCENARIOS: dict[str, Scenario] = _builtins()


def scenario_ids() -> list[str]:
    """Ids of the built-in scenarios."""
    return list(SCENARIOS)


def get_scenario(name: str | Path) -> Scenario:
    """A built-in scenario by id (``lap-ccw-12`` or ``lap-ccw-12-v1``) or a YAML file.

    Raises
    ------
    ConfigError
        For an unknown id or a bad file.
    """
    text = str(name)
    if text.endswith((".yaml", ".yml")):
        return load_scenario(Path(text))
    if text in SCENARIOS:
        return SCENARIOS[text]
    versions = [s for s in SCENARIOS.values() if s.name == text]
    if versions:
        return max(versions, key=lambda s: s.version)
    raise ConfigError(f"unknown scenario {text!r} (built-in: {', '.join(SCENARIOS)}; or a .yaml file)")


# -- YAML ----------------------------------------------------------------
def _keys(mapping: Any, where: str, required: set[str], optional: set[str]) -> dict[str, Any]:
    if not isinstance(mapping, dict):
        raise ConfigError(f"{where}: expected a mapping, got {mapping!r}")
    unknown = sorted(set(mapping) - required - optional)
    if unknown:
        raise ConfigError(f"{where}: unknown key {unknown[0]!r} "
                          f"(allowed: {', '.join(sorted(required | optional))})")
    missing = sorted(required - set(mapping))
    if missing:
        raise ConfigError(f"{where}: missing required key {missing[0]!r}")
    return mapping


def _number(value: Any, where: str, *, positive: bool = False, non_negative: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(f"{where} must be a finite number, got {value!r}")
    if positive and value <= 0:
        raise ConfigError(f"{where} must be > 0, got {value!r}")
    if non_negative and value < 0:
        raise ConfigError(f"{where} must be >= 0, got {value!r}")
    return float(value)


def _point(value: Any, where: str) -> tuple[float, float]:
    if not (isinstance(value, (list, tuple)) and len(value) == 2):
        raise ConfigError(f"{where} must be a pair [x, y] in m, got {value!r}")
    return _number(value[0], f"{where}[0]"), _number(value[1], f"{where}[1]")


def _legs(items: Any, where: str) -> list[Leg]:
    if not isinstance(items, list) or not items:
        raise ConfigError(f"{where} must be a non-empty list of legs")
    legs: list[Leg] = []
    for i, item in enumerate(items):
        here = f"{where}[{i}]"
        if isinstance(item, dict) and "pause" in item:
            _keys(item, here, {"pause"}, set())
            legs.append(Pause(_number(item["pause"], f"{here}.pause", non_negative=True)))
        else:
            _keys(item, here, {"to", "speed"}, set())
            x, y = _point(item["to"], f"{here}.to")
            legs.append(Waypoint(x, y, _number(item["speed"], f"{here}.speed", positive=True)))
    return legs


def _clutter(items: Any, where: str) -> tuple[Clutter, ...]:
    if not isinstance(items, list):
        raise ConfigError(f"{where} must be a list of objects")
    out = []
    for i, item in enumerate(items):
        here = f"{where}[{i}]"
        _keys(item, here, {"kind", "at", "height"}, {"radius", "to", "rgb"})
        x, y = _point(item["at"], f"{here}.at")
        x1, y1 = _point(item["to"], f"{here}.to") if "to" in item else (0.0, 0.0)
        if item["kind"] == "wall" and "to" not in item:
            raise ConfigError(f"{here}: a wall needs 'to', its other end")
        try:
            out.append(Clutter(item["kind"], x, y, _number(item["height"], f"{here}.height", positive=True),
                               _number(item.get("radius", 0.05), f"{here}.radius", positive=True), x1, y1,
                               tuple(item.get("rgb", (200, 200, 200)))))
        except ConfigError as err:
            raise ConfigError(f"{here}: {err}") from None
    return tuple(out)


def read_yaml(path: Path, what: str) -> Any:
    """The parsed content of a YAML file; a missing or malformed file is a :class:`ConfigError` naming it.

    ``what`` names the file's role in the message (``"scenario file"``, ``"sweep spec"``).
    """
    try:
        return yaml.safe_load(Path(path).read_text())
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such {what}") from None
    except yaml.YAMLError as err:
        raise ConfigError(f"{path}: not valid YAML ({err})") from None


def load_scenario(path: Path) -> Scenario:
    """Read a custom scenario from a YAML file (schema in the README).

    Raises
    ------
    ConfigError
        Naming the file and the key for unknown keys, missing fields and
        impossible values.
    """
    where = str(path)
    doc = read_yaml(path, "scenario file")
    doc = _keys(doc, where, {"name", "duration_s", "walk"},
                {"version", "description", "start", "pedestrian", "success", "sensors", "vehicle",
                 "conditions", "clutter"})
    name = doc["name"]
    if not isinstance(name, str) or not re.match(r"^[a-z0-9][a-z0-9-]*$", name):
        raise ConfigError(f"{where}: name must be lower-case letters, digits and '-', got {name!r}")
    version = doc.get("version", 1)
    if isinstance(version, bool) or not isinstance(version, int) or version < 1:
        raise ConfigError(f"{where}: version must be a positive integer, got {version!r}")
    walk = _keys(doc["walk"], f"{where}: walk", {"start", "legs"},
                 {"start_delay_s", "vanish_at_s", "start_heading_rad"})
    start_point = _point(walk["start"], f"{where}: walk.start")
    legs = _legs(walk["legs"], f"{where}: walk.legs")
    delay = _number(walk.get("start_delay_s", 0.0), f"{where}: walk.start_delay_s", non_negative=True)
    vanish = walk.get("vanish_at_s")
    vanish = math.inf if vanish is None else _number(vanish, f"{where}: walk.vanish_at_s", non_negative=True)
    heading0 = _number(walk.get("start_heading_rad", 0.0), f"{where}: walk.start_heading_rad")
    start = _keys(doc.get("start", {}), f"{where}: start", set(), {"x", "y", "yaw", "speed"})
    pose = Pose(**{k: _number(v, f"{where}: start.{k}", non_negative=(k == "speed")) for k, v in start.items()})
    conditions = _keys(doc.get("conditions", {}), f"{where}: conditions", set(), {"pedestrian_speed_scale"})
    speed_scale = _number(conditions.get("pedestrian_speed_scale", 1.0),
                          f"{where}: conditions.pedestrian_speed_scale", positive=True)
    clutter = _clutter(doc.get("clutter", []), f"{where}: clutter")
    sensors = doc.get("sensors", {}) or {}
    vehicle = doc.get("vehicle", {}) or {}
    replace_strict(SensorParams(), sensors, f"{where}: sensors")
    replace_strict(VehicleParams(), vehicle, f"{where}: vehicle")

    def build(rng: np.random.Generator, scale: float, pedestrian_id: str) -> WalkPlan:
        return WalkPlan.from_legs(start_point, legs, start_heading_rad=heading0, speed_scale=scale,
                                  start_delay_s=delay, vanish_at_s=vanish, pedestrian_id=pedestrian_id)

    return Scenario(
        name, version, str(doc.get("description", "")), _number(doc["duration_s"], f"{where}: duration_s",
                                                               positive=True),
        build, pose, str(doc.get("pedestrian", "A")), str(doc.get("success", "follow")),
        sensors, vehicle, speed_scale, clutter, where)
