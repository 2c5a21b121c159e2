"""Other people in the world: they wait for a stopped car, draw from their own streams, and are drawn depth-correct."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vehicle_model.actuators import Command
from vehicle_model.backend import MATH
from vehicle_model.crowd import WAIT_MARGIN_M, start_overlaps
from vehicle_model.errors import ConfigError
from vehicle_model.geometry import body_clearance
from vehicle_model.params import VehicleParams
from vehicle_model.pedestrian import PedestrianState, WalkPlan, Waypoint, appearance
from vehicle_model.render import FrameSpec, RenderSettings, StereoRenderer
from vehicle_model.sensors import Sensor
from vehicle_model.world import World, WorldConfig

STOP = Command(0.0, 0.0)
GO = Command(0.0, 40.0)
LEADER = WalkPlan.from_legs((4.0, 0.0), [Waypoint(12.0, 0.0, 1.0)])
#: walks across the car's path, 1 m in front of its centre, through its footprint + margin
CROSSER = WalkPlan.from_legs((1.0, 3.0), [Waypoint(1.0, -3.0, 1.0)], pedestrian_id="C")


def _clearance(world: World, person: PedestrianState, pedestrian_id: str) -> float:
    s = world.state
    return body_clearance(s[0], s[1], s[2], person.x, person.y, appearance(pedestrian_id).body_radius_m,
                          world.config.vehicle, MATH)


def test_a_person_crossing_waits_for_a_stopped_car_and_walks_on_when_it_moves():
    world = World(WorldConfig(), LEADER, others=[CROSSER])
    world.reset(0)
    clearances, ys = [], []
    for _ in range(90):  # 6 s standing still: walking on would cross the car's footprint after ~2 s
        world.step(STOP)
        clearances.append(_clearance(world, world.others[0], "C"))
        ys.append(world.others[0].y)
    assert min(clearances) >= WAIT_MARGIN_M
    assert world.others[0].speed == 0.0 and ys[-1] == ys[-30] > 0.0  # waiting, on the near side
    # the leader keeps the world's clock: 6 s in, it has walked 6 m
    assert world.pedestrian.x == pytest.approx(10.0)
    for _ in range(11):
        world.step(GO)
    assert world.vehicle_truth().speed > 0.05 and world.others[0].y < ys[-1]


def test_others_draw_from_their_own_streams_so_the_leader_and_sensors_are_unchanged():
    def random_crosser(rng: np.random.Generator) -> WalkPlan:
        return WalkPlan.from_legs((float(rng.uniform(6, 8)), 3.0), [Waypoint(7.0, -3.0, 1.0)], pedestrian_id="D")

    def detections(others) -> tuple[list, float]:
        world = World(WorldConfig(), lambda rng: WalkPlan.from_legs((3.0, float(rng.uniform(-1, 1))),
                                                                   [Waypoint(10.0, 0.0, 1.0)]), others=others)
        out = [world.reset(7).detections]
        out += [world.step(GO).detections for _ in range(40)]
        return [{(d.range_m, d.bearing_rad) for d in step} for step in out], float(world.plan.ys_m[0])

    alone, start = detections(())
    crowded, crowded_start = detections([random_crosser])
    # every reading of the leader is there, bit for bit, beside the crosser's
    assert crowded_start == start and all(a <= c for a, c in zip(alone, crowded))
    assert sum(len(c - a) for a, c in zip(alone, crowded)) > 20
    # and the others' draw is a function of the episode's seed
    first, second = (World(WorldConfig(), LEADER, others=[random_crosser]) for _ in range(2))
    first.reset(3), second.reset(3)
    assert first.other_plans[0].xs_m[0] == second.other_plans[0].xs_m[0]
    second.reset(4)
    assert first.other_plans[0].xs_m[0] != second.other_plans[0].xs_m[0]


def test_overlapping_starts_are_refused_by_name():
    near_leader = WalkPlan.from_legs((4.2, 0.1), [Waypoint(4.2, 3.0, 1.0)], pedestrian_id="B")
    problems = start_overlaps(LEADER, [CROSSER, near_leader], 0.0, 0.0, 0.0, VehicleParams())
    # the two radii are 0.25 m each and the starts 0.224 m apart
    assert problems == [f"others[1] starts overlapping leader (at 4.2, 0.1; bodies overlap by "
                        f"{0.5 - math.hypot(0.2, 0.1):.2f} m)"]
    on_car = WalkPlan.from_legs((0.1, 0.0), [Waypoint(0.1, 3.0, 1.0)], pedestrian_id="C")
    on_car_problems = start_overlaps(LEADER, [on_car], 0.0, 0.0, 0.0, VehicleParams())
    assert on_car_problems == ["others[0] starts on the car (at 0.1, 0)"]
    with pytest.raises(ConfigError, match=r"^people's start positions: others\[0\] starts on the car"):
        World(WorldConfig(), LEADER, others=[on_car]).reset(0)


def test_truth_and_observation_carry_the_others():
    world = World(WorldConfig(), LEADER, others=[CROSSER])
    obs = world.reset(0, {Sensor.PRIVILEGED_TRUTH})
    assert obs.truth.others == (world.others[0],) and obs.truth.others[0].y == 3.0


def _people_frame(leader: PedestrianState | None, other: PedestrianState | None, seed: int = 5) -> FrameSpec:
    hidden = PedestrianState(0.0, 0.0, 0.0, 0.0, False)
    others = ((other, "C"),) if other is not None else ()
    return FrameSpec(0.0, 0.0, 0.0, leader or hidden, "A", 0.0, seed, others)


def test_a_nearer_person_hides_the_leader_pixel_for_pixel():
    renderer = StereoRenderer(settings=RenderSettings(noise_std_dn=2.0))
    leader = PedestrianState(5.0, 0.0, math.pi, 0.0, True)
    blocker = PedestrianState(2.5, 0.2, 0.0, 0.0, True)
    empty, leader_only, other_only, both = renderer.render(
        [_people_frame(None, None), _people_frame(leader, None), _people_frame(None, blocker),
         _people_frame(leader, blocker)])
    covered = other_only != empty
    assert covered.sum() > 500 and (leader_only != empty).sum() > 200
    assert np.array_equal(both, np.where(covered, other_only, leader_only))
    # the leader's figure is partly hidden: fewer of its pixels show than alone
    assert ((both == leader_only) & (leader_only != empty)).sum() < (leader_only != empty).sum()


def test_a_frame_renders_the_same_alone_and_in_a_batch_with_more_people():
    renderer = StereoRenderer()
    leader = PedestrianState(4.0, 0.3, 0.0, 1.0, True, 2.0)
    crowd = FrameSpec(0.5, 0.0, 0.1, leader, "B", 0.0, 9,
                      ((PedestrianState(3.0, -0.5, 1.0, 1.0, True, 1.0), "D"),
                       (PedestrianState(6.0, 1.0, 2.0, 1.0, True, 0.5), "A-lookalike")))
    alone = _people_frame(leader, None, seed=11)
    batch = renderer.render([alone, crowd])
    assert np.array_equal(batch[0], renderer.render([alone])[0])
    assert np.array_equal(batch[1], renderer.render([crowd])[0])
