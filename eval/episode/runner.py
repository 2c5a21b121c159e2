"""The closed-loop runner: one follower, one scenario, one seed -> a Trajectory."""

from __future__ import annotations

import math
import time
from typing import Callable

import numpy as np

from eval.episode.scenarios import Scenario
from eval.episode.trajectory import COLUMNS, Trajectory
from followers.contract import Follower
from vehicle_model.errors import ConfigError
from vehicle_model.sensors import Sensor
from vehicle_model.world import Renderer, WorldConfig


def run_episode(follower: Follower, scenario: Scenario, seed: int, *,
                base_config: WorldConfig | None = None, renderer: Renderer | None = None,
                on_step: Callable[[int, int], None] | None = None) -> Trajectory:
    """Run one episode at the control rate and record it.

    Parameters
    ----------
    follower
        Any :class:`~followers.contract.Follower`; reset with ``seed``.
    scenario
        The scenario; its world is reset with ``seed``.
    seed
        Seeds both the world and the follower.
    base_config
        World parameters the scenario's overrides apply to.
    renderer
        Stereo frame renderer, for followers that declare the camera; by
        default the scenario's renderer at the follower's ``render_settings``
        (its networks' input resolution) or the default resolution.
    on_step
        Called as ``on_step(k, n_steps)`` after each step (progress bars).
    """
    if renderer is None and Sensor.STEREO_CAMERA in frozenset(follower.sensors):
        renderer = scenario.renderer(follower.render_settings, base_config)
    world = scenario.make_world(base_config, renderer)
    config = world.config
    follower_rate = follower.control_rate_hz
    if not math.isclose(follower_rate, config.control_rate_hz):
        raise ConfigError(f"{follower.id} runs at {follower_rate} Hz but the world at "
                          f"{config.control_rate_hz} Hz")
    sensors = frozenset(follower.sensors)
    n_steps = int(round(scenario.duration_s * config.control_rate_hz))
    rows = {name: np.zeros(n_steps, dtype=dtype) for name, (dtype, _) in COLUMNS.items()}
    mode_index = {name: i for i, name in enumerate(follower.modes)}
    follower.reset(seed)
    obs = world.reset(seed, sensors)
    for k in range(n_steps):
        car, ped = world.vehicle_truth(), world.pedestrian
        started = time.perf_counter()
        command = follower.act(obs)
        elapsed = time.perf_counter() - started
        det = obs.detection
        for name, value in (
            ("t_s", world.t_s), ("vehicle_x", car.x), ("vehicle_y", car.y), ("vehicle_yaw", car.yaw),
            ("vehicle_speed", car.speed), ("vehicle_yaw_rate", car.yaw_rate),
            ("steer_rad", car.steer_rad), ("accel_mps2", world.accel_mps2),
            ("ped_x", ped.x), ("ped_y", ped.y), ("ped_heading", ped.heading), ("ped_speed", ped.speed),
            ("ped_present", ped.present), ("detected", det is not None),
            ("det_range_m", det.range_m if det else math.nan),
            ("det_bearing_rad", det.bearing_rad if det else math.nan),
            ("odom_speed", obs.odometry.speed_mps), ("odom_yaw_rate", obs.odometry.yaw_rate_radps),
            ("cmd_steering", command.steering), ("cmd_throttle", command.throttle),
            ("cmd_estop", command.emergency_stop), ("compute_s", elapsed),
            ("mode", mode_index[follower.mode]),
        ):
            rows[name][k] = value
        obs = world.step(command, sensors)
        if on_step is not None:
            on_step(k + 1, n_steps)
    return Trajectory(rows, follower.id, scenario.id, seed, tuple(follower.modes),
                      float(follower.target_gap_m), scenario.success, world.plan.pedestrian_id, config)
