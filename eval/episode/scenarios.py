"""Named, versioned scenarios and custom scenarios from YAML files.

A scenario fixes the pedestrian's walk (possibly drawn per seed), the
vehicle's start pose, the episode length, sensor and vehicle overrides and
what counts as success.  The built-ins follow the paper's data protocol: a
circle in front of the camera with the clock positions 12 (far side),
3 (right), 6 (near side) and 9 (left); laps walk its circumference.

Success kinds (see :mod:`eval.episode.metrics`):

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
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np

from eval.episode import walks
from eval.episode.walks import WalkBuilder
from vehicle_model import schema
from vehicle_model.crowd import start_overlaps
from vehicle_model.errors import ConfigError
from vehicle_model.params import VehicleParams
from vehicle_model.pedestrian import APPEARANCES, Leg, Pause, WalkPlan, Waypoint
from vehicle_model.render import RenderSettings, StereoRenderer
from vehicle_model.scene import Clutter
from vehicle_model.sensors import SensorParams
from vehicle_model.validation import replace_strict, require_positive
from vehicle_model.world import PlanSource, Pose, Renderer, World, WorldConfig

SUCCESS_KINDS = ("follow", "controlled_stop", "no_collision")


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
    suite
        The id of the benchmark suite the walk belongs to (``test-v1``), or ``""``.
    walk_info
        A procedural walk's family, generation seed, split and difficulty features.
    others
        The other people in the scene: each a walk plan (its ``pedestrian_id``
        their appearance) or a function of a generator giving one.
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
    suite: str = ""
    walk_info: Mapping[str, Any] = field(default_factory=dict)
    others: tuple[PlanSource, ...] = ()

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
        return World(self.world_config(base), self.plan_source(), renderer, self.others, self.clutter)

    def renderer(self, settings: RenderSettings | None = None, base: WorldConfig | None = None) -> StereoRenderer:
        """A stereo renderer of this scenario's scene (its clutter, the world's camera)."""
        return StereoRenderer(self.world_config(base).sensors.camera, settings, self.clutter)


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
                                f"from {clock} o'clock", 40.0, walks.lap_walk(clock, clockwise)))
    for clock in (12, 3, 6, 9):
        out.append(Scenario(f"stand-{clock}", 1, f"the pedestrian stands at {clock} o'clock (classifier data)",
                            15.0, walks.stand_walk(clock), success="no_collision"))
    out += [
        Scenario("empty", 1, "no pedestrian in the scene (classifier data)", 10.0, walks.stand_walk(None),
                 success="no_collision"),
        Scenario("random-walk", 1, "random legs of 2-5 m with turns and pauses", 60.0, walks.random_walk),
        Scenario("lateral-exit", 1, "walks ahead, sidesteps quickly out of view, walks on", 30.0, walks.lateral_exit),
        Scenario("stop-and-go", 1, "walks and stops repeatedly", 45.0, walks.stop_and_go),
        Scenario("vanish", 1, "walks ahead, turns and leaves for good: search, then stop", 30.0, walks.vanish,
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
def _legs(items: Any, where: str) -> list[Leg]:
    legs: list[Leg] = []
    for i, item in enumerate(schema.non_empty_list(items, where, "legs")):
        here = f"{where}[{i}]"
        if isinstance(item, dict) and "pause" in item:
            schema.mapping(item, here, required={"pause"})
            legs.append(Pause(schema.number(item["pause"], f"{here}.pause", non_negative=True)))
        else:
            schema.mapping(item, here, required={"to", "speed"})
            x, y = schema.point(item["to"], f"{here}.to")
            legs.append(Waypoint(x, y, schema.number(item["speed"], f"{here}.speed", positive=True)))
    return legs


def _clutter(items: Any, where: str) -> tuple[Clutter, ...]:
    if not isinstance(items, list):
        raise ConfigError(f"{where} must be a list of objects")
    out = []
    for i, item in enumerate(items):
        here = f"{where}[{i}]"
        schema.mapping(item, here, required={"kind", "at", "height"}, optional={"radius", "to", "rgb"})
        x, y = schema.point(item["at"], f"{here}.at")
        x1, y1 = schema.point(item["to"], f"{here}.to") if "to" in item else (0.0, 0.0)
        if item["kind"] == "wall" and "to" not in item:
            raise ConfigError(f"{here}: a wall needs 'to', its other end")
        try:
            out.append(Clutter(item["kind"], x, y, schema.number(item["height"], f"{here}.height", positive=True),
                               schema.number(item.get("radius", 0.05), f"{here}.radius", positive=True), x1, y1,
                               tuple(item.get("rgb", (200, 200, 200)))))
        except ConfigError as err:
            raise ConfigError(f"{here}: {err}") from None
    return tuple(out)


def _walk(doc: Any, where: str) -> Callable[[float, str], WalkPlan]:
    """A walk block (the leader's or another person's) as ``plan(speed_scale, pedestrian_id)``."""
    walk = schema.mapping(doc, where, required={"start", "legs"},
                          optional={"start_delay_s", "vanish_at_s", "start_heading_rad"})
    start_point = schema.point(walk["start"], f"{where}.start")
    legs = _legs(walk["legs"], f"{where}.legs")
    delay = schema.number(walk.get("start_delay_s", 0.0), f"{where}.start_delay_s", non_negative=True)
    vanish = walk.get("vanish_at_s")
    vanish = math.inf if vanish is None else schema.number(vanish, f"{where}.vanish_at_s", non_negative=True)
    heading0 = schema.number(walk.get("start_heading_rad", 0.0), f"{where}.start_heading_rad")

    def plan(speed_scale: float, pedestrian_id: str) -> WalkPlan:
        return WalkPlan.from_legs(start_point, legs, start_heading_rad=heading0, speed_scale=speed_scale,
                                  start_delay_s=delay, vanish_at_s=vanish, pedestrian_id=pedestrian_id)
    return plan


def _others(items: Any, where: str) -> tuple[WalkPlan, ...]:
    """The ``others:`` list: ``{pedestrian: <appearance>, walk: {...}}`` each, walks as fixed plans."""
    if not isinstance(items, list):
        raise ConfigError(f"{where} must be a list of {{pedestrian: <appearance>, walk: {{...}}}}")
    out = []
    for i, item in enumerate(items):
        here = f"{where}[{i}]"
        schema.mapping(item, here, required={"pedestrian", "walk"})
        person = str(item["pedestrian"])
        if person not in APPEARANCES:
            raise ConfigError(f"{here}.pedestrian must be one of {sorted(APPEARANCES)}, got {person!r}")
        out.append(_walk(item["walk"], f"{here}.walk")(1.0, person))
    return tuple(out)


def load_scenario_text(text: str, file_name: str) -> Scenario:
    """A scenario from its YAML text, read as the file ``file_name`` would be (errors name that file)."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / file_name
        path.write_text(text)
        return load_scenario(path)


def load_scenario(path: Path) -> Scenario:
    """Read a custom scenario from a YAML file (schema in the README).

    Raises
    ------
    ConfigError
        Naming the file and the key for unknown keys, missing fields and
        impossible values.
    """
    where = str(path)
    doc = schema.mapping(schema.read_yaml(path, "scenario file"), where, required={"name", "duration_s", "walk"},
                         optional={"version", "description", "start", "pedestrian", "success", "sensors",
                                   "vehicle", "conditions", "clutter", "suite", "walk_info", "others"})
    name = schema.name(doc["name"], f"{where}: name")
    version = schema.integer(doc.get("version", 1), f"{where}: version", minimum=1)
    walk = _walk(doc["walk"], f"{where}: walk")
    start = schema.mapping(doc.get("start", {}), f"{where}: start", optional={"x", "y", "yaw", "speed"})
    pose = Pose(**{k: schema.number(v, f"{where}: start.{k}", non_negative=(k == "speed"))
                   for k, v in start.items()})
    conditions = schema.mapping(doc.get("conditions", {}), f"{where}: conditions",
                                optional={"pedestrian_speed_scale"})
    speed_scale = schema.number(conditions.get("pedestrian_speed_scale", 1.0),
                                f"{where}: conditions.pedestrian_speed_scale", positive=True)
    clutter = _clutter(doc.get("clutter", []), f"{where}: clutter")
    sensors = doc.get("sensors", {}) or {}
    vehicle = doc.get("vehicle", {}) or {}
    replace_strict(SensorParams(), sensors, f"{where}: sensors")
    replace_strict(VehicleParams(), vehicle, f"{where}: vehicle")

    def build(rng: np.random.Generator, scale: float, pedestrian_id: str) -> WalkPlan:
        return walk(scale, pedestrian_id)

    others = _others(doc.get("others", []), f"{where}: others")
    leader = str(doc.get("pedestrian", "A"))
    if others and leader in APPEARANCES:
        problems = start_overlaps(walk(1.0, leader), others, pose.x, pose.y, pose.yaw,
                                  replace_strict(VehicleParams(), vehicle, f"{where}: vehicle"))
        if problems:
            raise ConfigError(f"{where}: {problems[0]}")
    duration = schema.number(doc["duration_s"], f"{where}: duration_s", positive=True)
    suite = schema.name(doc["suite"], f"{where}: suite") if "suite" in doc else ""
    info = schema.mapping(doc.get("walk_info", {}), f"{where}: walk_info",
                          optional={"family", "generation_seed", "split", "features"})
    return Scenario(name, version, str(doc.get("description", "")), duration, build, pose,
                    leader, str(doc.get("success", "follow")),
                    sensors, vehicle, speed_scale, clutter, where, suite, info, others)
