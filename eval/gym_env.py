"""A Gymnasium environment over the same world, for learning-based followers.

Importing this module registers ``ftl/FollowTheLeader-v0`` (Gymnasium's
convention); ``gymnasium.make("eval.gym_env:ftl/FollowTheLeader-v0")`` does
the import itself.

Observation (float32, shape (5,)): odometry speed (m/s), odometry yaw rate
(rad/s), detection flag (0/1), detected range (m, 0 without detection),
detected bearing (rad, 0 without detection), each clipped to its bounds.
Action (float32, shape (2,)): RC steering in [-100, 100] and RC throttle in
[0, 100]; actions outside are clipped.
Reward per step: ``-(|gap - target| + 0.5 |bearing|)`` from the true state
while the pedestrian is present, and ``-collision_penalty`` on contact,
which ends the episode.  Episodes are truncated at the scenario's length.
"""

from __future__ import annotations

import math
from typing import Any, cast

import gymnasium
import numpy as np
from gymnasium import spaces

from eval.episode.scenarios import get_scenario
from followers.contract import DEFAULT_TARGET_GAP_M
from vehicle_model.actuators import Command
from vehicle_model.geometry import body_clearance
from vehicle_model.sensors import Observation
from vehicle_model.world import WorldConfig

ENV_ID = "ftl/FollowTheLeader-v0"
_LOW = np.array([-1.0, -10.0, 0.0, 0.0, -math.pi], dtype=np.float32)
_HIGH = np.array([5.0, 10.0, 1.0, 25.0, math.pi], dtype=np.float32)


class FollowTheLeaderEnv(gymnasium.Env):
    """Follow the pedestrian of one scenario from odometry and detections.

    Parameters
    ----------
    scenario
        Scenario id or YAML file.
    config
        Base world parameters.
    target_gap_m
        Gap the reward asks for, m.
    collision_penalty
        Reward lost on contact with the pedestrian.
    """

    metadata = {"render_modes": []}

    def __init__(self, scenario: str = "lap-ccw-12", config: WorldConfig | None = None,
                 target_gap_m: float = DEFAULT_TARGET_GAP_M, collision_penalty: float = 10.0) -> None:
        self.scenario = get_scenario(scenario)
        self.world = self.scenario.make_world(config)
        self.target_gap_m = target_gap_m
        self.collision_penalty = collision_penalty
        self.max_steps = int(round(self.scenario.duration_s * self.world.config.control_rate_hz))
        self.observation_space = spaces.Box(_LOW, _HIGH, dtype=np.float32)
        self.action_space = spaces.Box(np.array([-100.0, 0.0], dtype=np.float32),
                                       np.array([100.0, 100.0], dtype=np.float32), dtype=np.float32)

    @staticmethod
    def _vector(obs: Observation) -> np.ndarray:
        det = obs.detection
        raw = [obs.odometry.speed_mps, obs.odometry.yaw_rate_radps, 0.0 if det is None else 1.0,
               0.0 if det is None else det.range_m, 0.0 if det is None else det.bearing_rad]
        return np.clip(np.array(raw, dtype=np.float32), _LOW, _HIGH)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Start an episode (seeded by ``seed``, else drawn from the env's generator)."""
        super().reset(seed=seed)
        episode_seed = int(self.np_random.integers(0, 2**31 - 1)) if seed is None else seed
        obs = self.world.reset(episode_seed)
        return self._vector(obs), {"seed": episode_seed}

    def step(self, action: np.ndarray):
        """Apply ``[steering, throttle]`` (RC) for one control period."""
        box = cast(spaces.Box, self.action_space)
        steering, throttle = np.clip(np.asarray(action, dtype=float), box.low, box.high)
        obs = self.world.step(Command(float(steering), float(throttle)))
        car, ped = self.world.vehicle_truth(), self.world.pedestrian
        reward, terminated = 0.0, False
        if ped.present:
            cam = self.world.config.sensors.camera
            gap, bearing = cam.range_bearing(*cam.relative(car.x, car.y, car.yaw, ped.x, ped.y))
            reward = -(abs(gap - self.target_gap_m) + 0.5 * abs(bearing))
            radius = self.world.plan.appearance.body_radius_m
            if body_clearance(car.x, car.y, car.yaw, ped.x, ped.y, radius, self.world.config.vehicle) <= 0:
                reward -= self.collision_penalty
                terminated = True
        truncated = self.world.steps >= self.max_steps
        return self._vector(obs), float(reward), terminated, truncated, {}


if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="eval.gym_env:FollowTheLeaderEnv")
