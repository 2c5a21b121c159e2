"""expert-v3: the leader kept in view first, nobody driven into, the leader met standing when it steps back."""

from __future__ import annotations

import glob
import math
import tempfile
from pathlib import Path

import pytest

import followers
from eval.episode.metrics import collisions, collisions_others, in_view_fraction, success
from eval.episode.runner import run_episode
from eval.episode.scenarios import SCENARIOS, get_scenario
from eval.learning.protocols import suite_walk_scenario
from vehicle_model.geometry import body_clearance
from vehicle_model.pedestrian import Pause, WalkPlan, Waypoint
from vehicle_model.world import World, WorldConfig

MOUNT = WorldConfig().sensors.camera.forward_offset_m
ROOT = Path(__file__).resolve().parents[2]


def _drive(follower_id: str, world: World, steps: int, seed: int = 0) -> list[dict]:
    follower = followers.make(follower_id)
    obs = world.reset(seed, follower.sensors)
    follower.reset(seed)
    rows = []
    for _ in range(steps):
        command = follower.act(obs)
        car = world.vehicle_truth()
        rows.append({"mode": follower.mode, "speed": car.speed, "leader": (world.pedestrian.x, world.pedestrian.y),
                     "car": (car.x, car.y, car.yaw),
                     "others": [(p.x, p.y) for p in world.others]})
        obs = world.step(command, follower.sensors)
    return rows


def test_a_u_turn_that_takes_the_leader_out_of_expert_v2s_view_stays_in_expert_v3s():
    # a tight U-turn of tune-v2/train: expert-v2 steers along the path and loses the leader for a quarter of
    # the episode; expert-v3 asks for the line of sight's rate and keeps rolling so the car can turn
    scenario = suite_walk_scenario("tune-v2/train/u-turn-3095")
    before = run_episode(followers.make("expert-v2"), scenario, 11)
    after = run_episode(followers.make("expert-v3"), scenario, 11)
    assert in_view_fraction(before) < 0.8 and not success(before)
    assert in_view_fraction(after) > 0.9 and success(after)


def test_it_yields_to_someone_crossing_its_way_and_follows_on():
    # the leader walks at 0.8 m/s; a bystander crosses midway between it and the car, 7.5 s in
    leader = WalkPlan.from_legs((MOUNT + 2.5, 0.0), [Waypoint(MOUNT + 16.0, 0.0, 0.8)])
    crosser = WalkPlan.from_legs((MOUNT + 7.75, 2.5), [Waypoint(MOUNT + 7.75, -6.0, 1.0)], start_delay_s=5.0,
                                 pedestrian_id="C")
    world = World(WorldConfig(), leader, others=[crosser])
    rows = _drive("expert-v3", world, 200, seed=1)
    clearance = [body_clearance(*r["car"], *r["others"][0], 0.25, world.config.vehicle) for r in rows]
    assert "yield" in {r["mode"] for r in rows} and rows[-1]["mode"] == "track"
    assert min(clearance) > 0.1
    assert min(r["speed"] for r in rows) >= -1e-9  # it never reverses
    end = rows[-1]
    assert end["leader"][0] - end["car"][0] < 3.0  # it followed on afterwards


def test_a_leader_stepping_back_toward_the_car_is_met_standing():
    # the leader walks 4 m, stops, then steps 0.8 m back toward the car
    leader = WalkPlan.from_legs((MOUNT + 2.5, 0.0), [Waypoint(MOUNT + 6.5, 0.0, 1.0), Pause(1.0),
                                                     Waypoint(MOUNT + 5.7, 0.0, 0.5), Pause(6.0)])
    world = World(WorldConfig(), leader)
    rows = _drive("expert-v3", world, 180)
    clearance = [body_clearance(*r["car"], *r["leader"], 0.25, world.config.vehicle) for r in rows]
    assert min(clearance) > 0.1
    assert min(r["speed"] for r in rows) >= -1e-9
    assert abs(rows[-1]["speed"]) < 0.05  # standing behind the leader at the end


@pytest.mark.slow
def test_expert_v3_succeeds_on_tune_v2_the_built_ins_and_the_held_out_examples_without_a_collision():
    """The demonstrator's target: >= 99% success and no collision with anyone (870 episodes)."""
    from eval.sweep.execution import read_results, run_sweep
    from eval.sweep.spec import parse_spec

    sets = {"tune-v2/train": {"suite": "tune-v2/train"}, "tune-v2/val": {"suite": "tune-v2/val"},
            "built-in": {"scenarios": sorted(SCENARIOS), "seeds": list(range(10))},
            "examples/heldout": {"scenarios": sorted(glob.glob(str(ROOT / "examples" / "heldout" / "*.yaml"))),
                                 "seeds": list(range(10))}}
    for name, what in sets.items():
        out = Path(tempfile.mkdtemp())
        run_sweep(parse_spec({"name": "expert-v3", "followers": ["expert-v3"], **what}, name), out, workers=2)
        rows = read_results(out).to_pylist()
        assert rows and all(r["status"] == "ok" for r in rows), name
        assert sum(r["success"] for r in rows) >= math.ceil(0.99 * len(rows)), name
        assert sum(r["collisions"] + r["collisions_others"] for r in rows) == 0, name


def test_it_reads_the_true_state_and_is_not_tuned():
    expert = followers.make("expert-v3")
    assert "PRIVILEGED_TRUTH" in {s.name for s in expert.sensors}
    assert set(expert.modes) == {"track", "turn", "yield", "stop"}
    traj = run_episode(expert, get_scenario("stop-and-go"), 0)
    assert success(traj) and collisions(traj) == 0 and collisions_others(traj) == 0
