"""The multi-person tracker against the released single-target one, on the simulator's own detector."""

from __future__ import annotations

import math

import numpy as np
import pytest

import followers
from followers.leader_tracking import LeaderTracker
from followers.tracking import PedestrianTracker
from vehicle_model.actuators import Command
from vehicle_model.errors import ConfigError
from vehicle_model.geometry import body_clearance
from vehicle_model.pedestrian import Pause, WalkPlan, Waypoint
from vehicle_model.sensors import SensorParams
from vehicle_model.world import World, WorldConfig

STILL = Command(0.0, 0.0)
MOUNT = WorldConfig().sensors.camera.forward_offset_m


def _run(world: World, trackers: list, steps: int, seed: int = 0) -> list[dict]:
    """Step a standing car; per step the truth and each tracker's estimate (odometry frame = world frame here)."""
    obs = world.reset(seed)
    rows = []
    for _ in range(steps):
        for tracker in trackers:
            tracker.update(obs)
        rows.append({"t": obs.t_s, "leader": (world.pedestrian.x, world.pedestrian.y), "seen": world.leader_seen(),
                     "others": [(p.x, p.y) for p in world.others],
                     "tracks": [None if tr.kf is None else (float(tr.kf.x[0]), float(tr.kf.x[1])) for tr in trackers]})
        obs = world.step(STILL)
    return rows


def _distance(a, b) -> float:
    return math.inf if a is None or b is None else math.hypot(a[0] - b[0], a[1] - b[1])


def test_a_crossing_switches_the_released_tracker_onto_the_crosser_but_not_the_new_one():
    # the leader stands 4 m ahead; a bystander crosses between, 2 m ahead, at 1 m/s
    leader = WalkPlan.from_legs((MOUNT + 4.0, 0.0), [Pause(30.0)])
    crosser = WalkPlan.from_legs((MOUNT + 2.0, 2.5), [Waypoint(MOUNT + 2.0, -4.0, 1.0)], start_delay_s=1.0,
                                 pedestrian_id="C")
    world = World(WorldConfig(), leader, others=[crosser])
    released, new = PedestrianTracker(), LeaderTracker()
    rows = _run(world, [released, new], 150)
    released_on_crosser = [_distance(r["tracks"][0], r["others"][0]) < 0.5 for r in rows]
    assert any(released_on_crosser), "the released tracker should take the nearer crosser for the leader"
    # the new one holds the leader from the moment it is picked (within the first frames) to the end
    picked = [r for r in rows if r["tracks"][1] is not None]
    assert len(picked) >= 140
    assert max(_distance(r["tracks"][1], r["leader"]) for r in picked) < 0.5
    # ... and it tracked the crosser as somebody else meanwhile
    assert new.people_stats.tracks_started >= 2 and new.people_stats.reidentifications == 0


def test_after_an_occlusion_the_leader_is_found_again_and_the_one_in_front_is_not_taken_for_it():
    # with ray-cast occlusion: the leader starts straight ahead, C stands nearer at 24 deg; the leader walks
    # behind C (4 m ahead, 1.8 m left: on the line of sight over C), waits there 3 s, walks out the far side
    leader = WalkPlan.from_legs((MOUNT + 4.0, 0.0), [Waypoint(MOUNT + 4.0, 1.8, 0.7), Pause(3.0),
                                                     Waypoint(MOUNT + 4.0, 3.2, 0.7), Pause(10.0)])
    blocker = WalkPlan.from_legs((MOUNT + 2.0, 0.9), [Pause(30.0)], pedestrian_id="C")
    sensors = SensorParams(occlusion=True)
    world = World(WorldConfig(sensors=sensors), leader, others=[blocker])
    released, new = PedestrianTracker(), LeaderTracker()
    rows = _run(world, [released, new], 150)
    # the leader really was hidden (ray-cast) for more than 2 s, and seen before and after
    seen = [r["seen"] for r in rows]
    assert sum(not s for s in seen) > 30 and seen[0] and seen[-1]
    end = rows[-1]
    assert _distance(end["tracks"][1], end["leader"]) < 0.5
    assert new.people_stats.hidden_steps > 15
    # the released tracker ends on whoever was nearest: the person in front
    assert _distance(end["tracks"][0], end["others"][0]) < 0.5


def test_new_followers_hold_for_someone_in_their_way_instead_of_driving_into_them():
    # the leader walks at 0.8 m/s; 7.5 s in, a bystander crosses midway between it and a car 1.5 m behind
    leader = WalkPlan.from_legs((MOUNT + 2.5, 0.0), [Waypoint(MOUNT + 16.0, 0.0, 0.8)])
    crosser = WalkPlan.from_legs((MOUNT + 7.75, 2.5), [Waypoint(MOUNT + 7.75, -6.0, 1.0)], start_delay_s=5.0,
                                 pedestrian_id="C")
    for follower_id in ("pursuit-kf-v2", "l-psi-v2"):
        follower = followers.make(follower_id)
        world = World(WorldConfig(), leader, others=[crosser])
        obs = world.reset(1)
        follower.reset(1)
        modes, clearance = [], []
        for _ in range(200):
            command = follower.act(obs)
            modes.append(follower.mode)
            car = world.vehicle_truth()
            p = world.others[0]
            clearance.append(body_clearance(car.x, car.y, car.yaw, p.x, p.y, 0.25, world.config.vehicle))
            obs = world.step(command)
        assert "hold" in modes and modes[-1] == "track"
        assert min(clearance) > 0.2, follower_id
        assert world.pedestrian.x - world.vehicle_truth().x < 3.0  # it followed on afterwards


def test_the_new_ids_add_their_modes_and_keep_the_released_ones_as_they_were():
    for new, old in (("pursuit-kf-v2", "pursuit-kf-v1"), ("mpc-v3", "mpc-v2"), ("klancar-v2", "klancar-v1")):
        new_f, old_f = followers.make(new), followers.make(old)
        assert new_f.modes == old_f.modes + ("hidden", "hold") and isinstance(new_f.tracker, LeaderTracker)
        assert type(old_f.tracker) is PedestrianTracker
    assert followers.make("mpc-v3").settings.problem.timing == "iterations"
    assert np.isclose(followers.make("pid-gap-v2").target_gap_m, 1.0)


def test_newest_takes_the_highest_version_of_each_family_and_the_demo_runs_it():
    from eval.sweep.spec import parse_spec

    ids = [e.id for e in followers.newest()]
    assert {"pursuit-kf-v2", "mpc-v3", "mpc-st-v1", "dnn-hierarchy-v3", "expert-v3"} <= set(ids)
    assert not {"pursuit-kf-v1", "mpc-v1", "mpc-v2", "dnn-hierarchy-v1", "dnn-hierarchy-v2", "expert-v1",
                "expert-v2"} & set(ids)
    spec = parse_spec({"name": "n", "followers": "newest", "scenarios": ["lap-cw-12"], "seeds": [0]}, "spec.yaml")
    assert [f.id for f in spec.followers] == ids


def test_the_leader_is_the_person_in_front_unless_the_operator_points_at_another():
    # C stands straight ahead, 2 m; the leader stands 3 m ahead and 1.6 m to the left (in view, 28 deg)
    leader = WalkPlan.from_legs((MOUNT + 3.0, 1.6), [Pause(30.0)])
    bystander = WalkPlan.from_legs((MOUNT + 2.0, 0.0), [Pause(30.0)], pedestrian_id="C")
    for designate, expected in ((False, "bystander"), (True, "leader")):
        world = World(WorldConfig(sensors=SensorParams(designate_leader=designate)), leader, others=[bystander])
        obs = world.reset(0)
        if designate:  # the bearing of the leader from the camera at the start, by hand: atan2(1.6, 3.0)
            assert obs.designated_bearing_rad == pytest.approx(math.atan2(1.6, 3.0), abs=1e-12)
        else:
            assert obs.designated_bearing_rad is None
        tracker = LeaderTracker()
        end = _run(world, [tracker], 30)[-1]
        on = {"leader": end["leader"], "bystander": end["others"][0]}
        assert _distance(end["tracks"][0], on[expected]) < 0.5, (designate, expected)
    with pytest.raises(ConfigError, match="SensorParams.designate_leader must be true or false, got 1"):
        SensorParams(designate_leader=1)
