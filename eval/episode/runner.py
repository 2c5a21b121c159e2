"""The closed-loop runner: one follower, one scenario, one seed -> a Trajectory."""

from __future__ import annotations

import math
import time
from typing import Callable

import numpy as np

from eval.episode.safety import EpisodeSafety, make_safety
from eval.episode.scenarios import Scenario
from eval.episode.trajectory import COLUMNS, OTHER_COLUMNS, SAFETY_COLUMNS, Trajectory
from followers.contract import Follower
from vehicle_model.actuators import Command
from vehicle_model.errors import ConfigError
from vehicle_model.sensors import Observation, Sensor
from vehicle_model.world import Renderer, World, WorldConfig


def check_rate(follower: Follower, config: WorldConfig) -> None:
    """Refuse a follower whose control rate is not the world's."""
    if not math.isclose(follower.control_rate_hz, config.control_rate_hz):
        raise ConfigError(f"{follower.id} runs at {follower.control_rate_hz} Hz but the world at "
                          f"{config.control_rate_hz} Hz")


def episode_steps(scenario: Scenario, config: WorldConfig) -> int:
    """Control steps of one episode of ``scenario``."""
    return int(round(scenario.duration_s * config.control_rate_hz))


class EpisodeLog:
    """The rows of one episode as it runs; :meth:`trajectory` when it is over.

    Parameters
    ----------
    follower
        The follower being run (its id, modes and target gap go into the trajectory).
    scenario, seed
        What runs.
    world
        The episode's world (reset).
    safety_mode
        The safety filter under the follower (``none``: no safety arrays).
    """

    def __init__(self, follower: Follower, scenario: Scenario, seed: int, world: World,
                 safety_mode: str = "none") -> None:
        self.follower, self.scenario, self.seed, self.world = follower, scenario, seed, world
        self.safety_mode = safety_mode
        self.n_steps = episode_steps(scenario, world.config)
        self.rows = {name: np.zeros(self.n_steps, dtype=dtype) for name, (dtype, _) in COLUMNS.items()}
        m = len(world.other_plans)
        self.others = {name: np.zeros((self.n_steps, m), dtype=dtype) for name, (dtype, _) in OTHER_COLUMNS.items()}
        self.safety = {} if safety_mode == "none" else {
            name: np.zeros(self.n_steps, dtype=dtype) for name, (dtype, _) in SAFETY_COLUMNS.items()}
        self.mode_index = {name: i for i, name in enumerate(follower.modes)}
        self.k = 0

    @property
    def done(self) -> bool:
        """Every step recorded."""
        return self.k >= self.n_steps

    def append(self, obs: Observation, command: Command, compute_s: float,
               safety: dict[str, float | int | bool] | None = None) -> None:
        """Record step ``k``: the world now, what the follower saw, its command and its compute time, s.

        ``safety``: the safety filter's row of this step (what it did, what was executed), if one runs.
        """
        world, k = self.world, self.k
        # the world's detection, or a camera follower's own (its ``detection`` attribute, set by its act)
        det = obs.detection if obs.detection is not None else getattr(self.follower, "detection", None)
        car, ped = world.vehicle_truth(), world.pedestrian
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
            ("cmd_estop", command.emergency_stop), ("compute_s", compute_s),
            ("mode", self.mode_index[self.follower.mode]),
        ):
            self.rows[name][k] = value
        for j, person in enumerate(world.others):
            for name in OTHER_COLUMNS:
                self.others[name][k, j] = getattr(person, name)
        for name, value in (safety or {}).items():
            self.safety[name][k] = value
        self.k += 1

    def trajectory(self) -> Trajectory:
        """The finished episode."""
        f = self.follower
        return Trajectory(self.rows, f.id, self.scenario.id, self.seed, tuple(f.modes), float(f.target_gap_m),
                          self.scenario.success, self.world.plan.pedestrian_id, self.world.config,
                          tuple(self.scenario.clutter), tuple(p.pedestrian_id for p in self.world.other_plans),
                          self.others, self.safety_mode, self.safety)


def guarded(guard: EpisodeSafety | None, world: World, command: Command) -> tuple[Command, dict | None]:
    """The command to execute and the filter's row (the follower's command and None without a filter)."""
    return (command, None) if guard is None else guard(world, command)


def run_episode(follower: Follower, scenario: Scenario, seed: int, *,
                base_config: WorldConfig | None = None, renderer: Renderer | None = None,
                on_step: Callable[[int, int], None] | None = None,
                safety: str | EpisodeSafety = "none") -> Trajectory:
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
    safety
        The safety filter under the follower (:data:`eval.episode.safety.SAFETY_MODES`): ``ttc`` executes
        the TTC brake's command and records what it did; the trajectory's ``cmd_*`` stay the follower's own,
        ``compute_s`` holds the follower's and the filter's time (both are in the control step).  An object
        with :class:`~eval.episode.safety.EpisodeSafety`'s ``mode``, ``reset`` and call (e.g.
        ``tools.tune_safety``'s recorder, whose ``mode`` is ``none``) runs in its place.
    """
    guard = make_safety(safety) if isinstance(safety, str) else safety
    if renderer is None and Sensor.STEREO_CAMERA in frozenset(follower.sensors):
        renderer = scenario.renderer(follower.render_settings, base_config)
    world = scenario.make_world(base_config, renderer)
    check_rate(follower, world.config)
    sensors = frozenset(follower.sensors)
    follower.reset(seed)
    obs = world.reset(seed, sensors)
    log = EpisodeLog(follower, scenario, seed, world, "none" if guard is None else guard.mode)
    if guard is not None:
        guard.reset(world)
    while not log.done:
        started = time.perf_counter()
        command = follower.act(obs)
        executed, row = guarded(guard, world, command)
        log.append(obs, command, time.perf_counter() - started, row)
        obs = world.step(executed, sensors)
        if on_step is not None:
            on_step(log.k, log.n_steps)
    return log.trajectory()
