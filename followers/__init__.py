"""Follower strategies: the contract, the registry and the conformance check.

Importing this package imports no torch and no casadi; a strategy that
needs them loads them when it is made.
"""

from followers.check import check_follower
from followers.contract import DEFAULT_TARGET_GAP_M, BaseFollower, Follower
from followers.registry import FollowerSpec, make, register, registered, spec
from vehicle_model.actuators import Command
from vehicle_model.errors import ConfigError, FollowerCheckError, FollowerError, FtlError
from vehicle_model.sensors import Detection, Observation, Odometry, Sensor, Truth

__all__ = [
    "DEFAULT_TARGET_GAP_M", "BaseFollower", "Command", "ConfigError", "Detection", "Follower",
    "FollowerCheckError", "FollowerError", "FollowerSpec", "FtlError", "Observation", "Odometry",
    "Sensor", "Truth", "check_follower", "make", "register", "registered", "spec",
]
