"""The simulated world: bicycle models, actuators, the pedestrian and the sensors.

Knows nothing of followers.  Everything here is numpy-only; casadi is
imported only when the dynamics are evaluated on casadi symbols.
"""

from vehicle_model.actuators import Command, check_command, throttle_for_speed
from vehicle_model.camera import StereoCamera
from vehicle_model.errors import (
    CommandError,
    ConfigError,
    FollowerCheckError,
    FollowerError,
    FtlError,
)
from vehicle_model.params import ActuatorParams, VehicleParams
from vehicle_model.pedestrian import APPEARANCES, Pause, PedestrianState, WalkPlan, Waypoint
from vehicle_model.sensors import (
    Detection,
    Observation,
    Odometry,
    Sensor,
    SensorParams,
    Truth,
    VehicleTruth,
)
from vehicle_model.world import Pose, World, WorldConfig

__all__ = [
    "APPEARANCES", "ActuatorParams", "Command", "CommandError", "ConfigError", "Detection",
    "FollowerCheckError", "FollowerError", "FtlError", "Observation", "Odometry", "Pause",
    "PedestrianState", "Pose", "Sensor", "SensorParams", "StereoCamera", "Truth", "VehicleParams",
    "VehicleTruth", "WalkPlan", "Waypoint", "World", "WorldConfig", "check_command",
    "throttle_for_speed",
]
