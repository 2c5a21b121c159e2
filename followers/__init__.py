"""Follower strategies: the contract, the registry (with ``ftl.followers`` plugins) and the conformance check.

Importing this package imports no torch, no casadi and no numba; a strategy
that needs them loads them when it is made.
"""

from followers.check import CHECKS, check_follower
from followers.contract import DEFAULT_TARGET_GAP_M, BaseFollower, Follower, FollowerSettings
from followers.registry import FollowerSpec, check_params, make, newest, register, registered, spec
from vehicle_model.actuators import Command, saturate
from vehicle_model.errors import (
    ConfigError,
    DataFileError,
    FollowerCheckError,
    FollowerError,
    FtlError,
    ObservationError,
)
from vehicle_model.sensors import Detection, Observation, Odometry, Sensor, Truth

__all__ = [
    "CHECKS", "DEFAULT_TARGET_GAP_M", "BaseFollower", "Command", "ConfigError", "DataFileError", "Detection",
    "Follower", "FollowerCheckError", "FollowerError", "FollowerSettings", "FollowerSpec", "FtlError",
    "Observation", "ObservationError", "Odometry", "Sensor", "Truth", "check_follower", "check_params", "make",
    "newest", "register", "registered", "saturate", "spec",
]
