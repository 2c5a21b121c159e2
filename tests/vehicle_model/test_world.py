"""Walk plans, determinism, and the batched world against the single one."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from vehicle_model.actuators import Command
from vehicle_model.batch import BatchWorld
from vehicle_model.errors import CommandError, ConfigError
from vehicle_model.params import VehicleParams
from vehicle_model.pedestrian import BatchWalker, Pause, Walker, WalkPlan, Waypoint
from vehicle_model.sensors import Sensor, SensorParams
from vehicle_model.world import World, WorldConfig


def test_walk_plan_timing_and_pause(straight_plan):
    walker = Walker(straight_plan)
    # 6 m at 1.2 m/s = 5 s, pause 2 s, then 4 m north at 1 m/s
    assert walker.at(2.5).x == pytest.approx(6.0)
    at_pause = walker.at(6.0)
    assert (at_pause.x, at_pause.y, at_pause.speed) == (9.0, 0.0, 0.0)
    later = walker.at(9.0)
    assert (later.x, later.y, later.heading, later.speed) == pytest.approx((9.0, 2.0, math.pi / 2, 1.0))
    assert straight_plan.duration_s == pytest.approx(11.0)
    assert walker.at(50.0).y == pytest.approx(4.0)


def test_speed_scale_and_vanish():
    plan = WalkPlan.from_legs((0.0, 0.0), [Waypoint(4.0, 0.0, 1.0)], speed_scale=2.0, vanish_at_s=1.5)
    walker = Walker(plan)
    assert walker.at(1.0).x == pytest.approx(2.0) and walker.at(1.0).present
    assert not walker.at(1.5).present


def test_batch_walker_plays_every_plan_like_the_single_walker(straight_plan):
    other = WalkPlan.from_legs((1.0, 1.0), [Pause(1.0), Waypoint(1.0, 5.0, 0.8)], vanish_at_s=4.0)
    batch, singles = BatchWalker([straight_plan, other]), [Walker(straight_plan), Walker(other)]
    for t in np.arange(0.0, 14.0, 0.25):
        x, y, heading, speed, present = batch.at(t)
        for i, single in enumerate(singles):
            s = single.at(t)
            assert (x[i], y[i], heading[i], speed[i], present[i]) == pytest.approx(
                (s.x, s.y, s.heading, s.speed, s.present))


def test_negative_leg_speed_is_rejected():
    with pytest.raises(ConfigError, match=r"Waypoint.speed_mps must be > 0, got -1"):
        Waypoint(1.0, 2.0, -1.0)


def run(world: World, seed: int, steps: int = 120):
    obs = world.reset(seed, (Sensor.ODOMETRY, Sensor.DETECTOR))
    out = []
    for k in range(steps):
        cmd = Command(30.0 * math.sin(0.05 * k), 40.0)
        obs = world.step(cmd)
        det = obs.detection
        out.append((world.state, obs.odometry, None if det is None else (det.range_m, det.bearing_rad)))
    return out


@pytest.mark.parametrize("model", ["kinematic", "single_track"])
def test_same_seed_same_episode_bit_for_bit(straight_plan, model):
    config = WorldConfig(vehicle=VehicleParams(model=model))
    assert run(World(config, straight_plan), 7) == run(World(config, straight_plan), 7)


def test_different_seeds_differ(straight_plan):
    world = World(WorldConfig(), straight_plan)
    assert run(world, 1) != run(world, 2)


def test_random_plans_are_drawn_per_seed():
    def plan(rng):
        return WalkPlan.from_legs((3.0, 0.0), [Waypoint(3.0 + rng.uniform(1, 5), 0.0, 1.0)])

    world = World(WorldConfig(), plan)
    world.reset(1)
    first = world.plan.xs_m[-1]
    world.reset(1)
    assert world.plan.xs_m[-1] == first
    world.reset(2)
    assert world.plan.xs_m[-1] != first


def test_step_before_reset_and_bad_seed_are_clear_errors(straight_plan):
    world = World(WorldConfig(), straight_plan)
    with pytest.raises(ConfigError, match=r"before World.reset"):
        world.step(Command(0.0, 0.0))
    with pytest.raises(ConfigError, match=r"seed must be a non-negative integer, got -3"):
        world.reset(-3)


def test_stereo_camera_needs_a_renderer(straight_plan):
    world = World(WorldConfig(), straight_plan)
    world.reset(0)
    with pytest.raises(ConfigError, match="without a renderer"):
        world.observe((Sensor.STEREO_CAMERA,))


@pytest.mark.parametrize("model", ["kinematic", "single_track"])
def test_batched_worlds_integrate_exactly_like_single_worlds(straight_plan, model):
    noiseless = SensorParams(speed_noise_mps=0.0, yaw_rate_noise_radps=0.0, disparity_noise_px=0.0,
                             range_noise_floor_m=0.0, bearing_noise_rad=0.0, dropout_prob=0.0)
    config = WorldConfig(vehicle=VehicleParams(model=model), sensors=noiseless)
    other = dataclasses.replace(straight_plan, ys_m=straight_plan.ys_m + 1.0)
    plans = [straight_plan, other]
    batch = BatchWorld(config, plans)
    batch.reset(0)
    singles = [World(config, p) for p in plans]
    for w in singles:
        w.reset(0)
    for k in range(90):
        steering = np.array([40.0 * math.sin(0.07 * k), -25.0])
        throttle = np.array([60.0, 1.0 if k > 60 else 35.0])
        bobs = batch.step(steering, throttle)
        for i, w in enumerate(singles):
            obs = w.step(Command(float(steering[i]), float(throttle[i])))
            np.testing.assert_allclose([c[i] for c in batch.state], w.state, rtol=1e-12, atol=1e-12)
            assert bobs.detected[i] == (obs.detection is not None)
            if obs.detection is not None:
                assert bobs.range_m[i] == pytest.approx(obs.detection.range_m, abs=1e-12)
                assert bobs.bearing_rad[i] == pytest.approx(obs.detection.bearing_rad, abs=1e-12)


def test_batched_world_rejects_bad_commands_naming_the_index(straight_plan):
    batch = BatchWorld(WorldConfig(), [straight_plan] * 3)
    batch.reset(0)
    with pytest.raises(CommandError, match=r"throttle\[1\] must be finite"):
        batch.step(np.zeros(3), np.array([0.0, np.nan, 0.0]))
