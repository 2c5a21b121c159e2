"""Built-in scenarios and custom YAML scenarios with their error messages."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from eval.episode.scenarios import SCENARIOS, get_scenario, load_scenario
from eval.episode.walks import CIRCLE_NEAR_M, CIRCLE_RADIUS_M
from vehicle_model.actuators import Command
from vehicle_model.errors import ConfigError
from vehicle_model.pedestrian import Walker

REQUIRED_NAMES = ([f"lap-{d}-{c}" for d in ("cw", "ccw") for c in (12, 3, 6, 9)]
                  + [f"stand-{c}" for c in (12, 3, 6, 9)]
                  + ["empty", "random-walk", "lateral-exit", "stop-and-go", "vanish"])


@pytest.mark.parametrize("name", REQUIRED_NAMES)
def test_every_named_scenario_exists_versioned_and_runs(name):
    scenario = get_scenario(name)
    assert scenario.id == f"{name}-v1" and get_scenario(scenario.id) is scenario
    world = scenario.make_world()
    world.reset(3)
    for _ in range(30):
        world.step(Command(0.0, 20.0))


@pytest.mark.parametrize("clock, expected", [
    (6, (CIRCLE_NEAR_M, 0.0)), (12, (CIRCLE_NEAR_M + 2 * CIRCLE_RADIUS_M, 0.0)),
    (3, (CIRCLE_NEAR_M + CIRCLE_RADIUS_M, -CIRCLE_RADIUS_M)), (9, (CIRCLE_NEAR_M + CIRCLE_RADIUS_M, CIRCLE_RADIUS_M)),
])
def test_clock_positions_sit_on_the_circle_in_front_of_the_car(clock, expected):
    world = get_scenario(f"stand-{clock}").make_world()
    world.reset(0)
    assert (world.pedestrian.x, world.pedestrian.y) == pytest.approx(expected)


@pytest.mark.parametrize("direction, sign", [("cw", -1), ("ccw", 1)])
def test_laps_turn_the_stated_way(direction, sign):
    world = get_scenario(f"lap-{direction}-6").make_world()
    world.reset(0)
    walker, centre = Walker(world.plan), (CIRCLE_NEAR_M + CIRCLE_RADIUS_M, 0.0)
    angles = []
    for t in range(2, 30):
        p = walker.at(float(t))
        angles.append(math.atan2(p.y - centre[1], p.x - centre[0]))
    turned = np.unwrap(angles)[-1] - np.unwrap(angles)[0]
    assert sign * turned > 2 * math.pi  # more than a lap, the right way round


def test_vanish_removes_the_pedestrian_and_empty_has_none():
    world = get_scenario("vanish").make_world()
    world.reset(0)
    assert world.plan.vanish_at_s < get_scenario("vanish").duration_s
    empty = get_scenario("empty").make_world()
    empty.reset(0)
    assert not empty.pedestrian.present


GOOD = """\
name: corridor
version: 2
description: walk down a corridor and back
duration_s: 30
pedestrian: B
success: follow
start: {x: -1.0, y: 0.5, yaw: 0.1}
walk:
  start: [2.0, 0.0]
  start_delay_s: 1.0
  legs:
    - {to: [8.0, 0.0], speed: 1.2}
    - {pause: 2.0}
    - {to: [8.0, 3.0], speed: 0.9}
sensors: {dropout_prob: 0.2}
vehicle: {model: single_track}
conditions: {pedestrian_speed_scale: 1.5}
clutter:
  - {kind: pole, at: [4.0, 2.0], height: 2.0, radius: 0.06, rgb: [230, 210, 40]}
  - {kind: wall, at: [12.0, -5.0], to: [12.0, 5.0], height: 2.5}
"""


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "scenario.yaml"
    path.write_text(text)
    return path


def test_a_custom_scenario_file_builds_the_world_it_describes(tmp_path):
    scenario = get_scenario(str(write(tmp_path, GOOD)))
    assert scenario.id == "corridor-v2" and scenario.pedestrian_id == "B"
    world = scenario.make_world()
    world.reset(0)
    assert world.config.sensors.dropout_prob == 0.2
    assert world.config.vehicle.model == "single_track"
    assert (world.config.start.x, world.config.start.y, world.config.start.yaw) == (-1.0, 0.5, 0.1)
    # 6 m at 1.2 * 1.5 m/s after a 1 s delay
    assert world.plan.times_s[2] == pytest.approx(1.0 + 6.0 / 1.8)
    assert [c.kind for c in scenario.clutter] == ["pole", "wall"]
    assert scenario.clutter[1].x1 == 12.0 and scenario.clutter[1].y1 == 5.0
    assert scenario.renderer().clutter == scenario.clutter


@pytest.mark.parametrize("change, message", [
    (("duration_s: 30", "duraton_s: 30"), r"scenario.yaml: unknown key 'duraton_s'"),
    (("walk:\n", "walk:\n  speeed: 3\n"), r"scenario.yaml: walk: unknown key 'speeed'"),
    (("name: corridor\n", ""), r"scenario.yaml: missing required key 'name'"),
    (("speed: 1.2", "speed: -1.2"), r"scenario.yaml: walk.legs\[0\].speed must be > 0, got -1.2"),
    (("speed: 0.9", "speed: .nan"), r"scenario.yaml: walk.legs\[2\].speed must be a finite number, got nan"),
    (("{pause: 2.0}", "{pause: -2.0}"), r"walk.legs\[1\].pause must be >= 0"),
    (("{dropout_prob: 0.2}", "{dropout_prob: 1.5}"), r"scenario.yaml: sensors: SensorParams.dropout_prob"),
    (("{dropout_prob: 0.2}", "{drop_prob: 0.2}"), r"scenario.yaml: sensors: unknown key 'drop_prob'"),
    (("{model: single_track}", "{model: tricycle}"), r"VehicleParams.model must be one of"),
    (("success: follow", "success: win"), r"success must be one of"),
    (("pedestrian: B", "pedestrian: Z"), r"pedestrian must be one of \['A', 'A-lookalike', 'B', "),
    (("[2.0, 0.0]", "[2.0]"), r"walk.start must be a pair"),
    (("yaw: 0.1", "yaw: .inf"), r"start.yaw must be a finite number"),
    (("{kind: pole,", "{kind: tree,"), r"clutter\[0\]: Clutter.kind must be one of"),
    (("to: [12.0, 5.0], ", ""), r"clutter\[1\]: a wall needs 'to'"),
    (("height: 2.5}", "height: -2.5}"), r"clutter\[1\].height must be > 0"),
])
def test_bad_scenario_files_name_the_key_and_the_file(tmp_path, change, message):
    old, new = change
    assert old in GOOD
    with pytest.raises(ConfigError, match=message):
        load_scenario(write(tmp_path, GOOD.replace(old, new, 1)))


def test_unreadable_and_unknown_scenarios(tmp_path):
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_scenario(write(tmp_path, "name: [unclosed"))
    with pytest.raises(ConfigError, match="no such scenario file"):
        get_scenario(str(tmp_path / "missing.yaml"))
    with pytest.raises(ConfigError, match=r"unknown scenario 'lap-sideways'"):
        get_scenario("lap-sideways")


def test_builtin_ids_are_unique_and_versioned():
    assert all(s.id.endswith(f"-v{s.version}") for s in SCENARIOS.values())
    assert len(SCENARIOS) == len(REQUIRED_NAMES)


WITH_OTHERS = GOOD + """others:
  - pedestrian: A-lookalike
    walk:
      start: [6.0, 3.0]
      start_delay_s: 0.5
      legs:
        - {to: [6.0, -3.0], speed: 1.1}
  - pedestrian: D
    walk:
      start: [9.0, 1.0]
      legs: [{pause: 3.0}, {to: [2.0, 1.0], speed: 0.8}]
"""


def test_others_in_a_scenario_file_walk_in_its_world(tmp_path):
    scenario = load_scenario(write(tmp_path, WITH_OTHERS))
    world = scenario.make_world()
    world.reset(0)
    assert [p.pedestrian_id for p in world.other_plans] == ["A-lookalike", "D"]
    assert [(p.x, p.y) for p in world.others] == [(6.0, 3.0), (9.0, 1.0)]
    for _ in range(30):  # 2 s: the first has walked 1.5 s at 1.1 m/s, the second still pauses
        world.step(Command(0.0, 30.0))
    assert world.others[0].y == pytest.approx(3.0 - 1.5 * 1.1)
    assert (world.others[1].x, world.others[1].speed) == (9.0, 0.0)


@pytest.mark.parametrize("change, message", [
    (("  - pedestrian: D\n", "  - pedestrian: D\n    hat: red\n"), r"scenario.yaml: others\[1\]: unknown key 'hat'"),
    (("pedestrian: D", "pedestrian: Q"), r"scenario.yaml: others\[1\].pedestrian must be one of \['A', "),
    (("start: [9.0, 1.0]", "start: [9.0]"), r"scenario.yaml: others\[1\].walk.start must be a pair"),
    (("speed: 1.1", "speed: 0"), r"scenario.yaml: others\[0\].walk.legs\[0\].speed must be > 0"),
    (("start: [9.0, 1.0]", "start: [6.1, 3.1]"),
     r"^[^\n]*scenario.yaml: others\[1\] starts overlapping others\[0\] \(at 6.1, 3.1; bodies overlap by 0.36 m\)$"),
    (("start: [6.0, 3.0]", "start: [-0.9, 0.6]"), r"scenario.yaml: others\[0\] starts on the car \(at -0.9, 0.6\)$"),
])
def test_bad_others_are_one_line_errors_naming_the_person(tmp_path, change, message):
    old, new = change
    assert old in WITH_OTHERS
    with pytest.raises(ConfigError, match=message):
        load_scenario(write(tmp_path, WITH_OTHERS.replace(old, new, 1)))
    text = WITH_OTHERS.replace("others:\n", "others: {pedestrian: C}\n").split("  - pedestrian")[0]
    with pytest.raises(ConfigError, match=r"scenario.yaml: others must be a list"):
        load_scenario(write(tmp_path, text))
