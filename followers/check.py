"""``check_follower``: the public conformance check (Gymnasium's ``check_env``).

Every registered follower passes it in the test suite; a user's own follower
should pass it before it is compared with the others or put on a car.
"""

from __future__ import annotations

import math
from typing import Any, Iterator

import numpy as np

from followers.contract import Follower
from vehicle_model.actuators import STEERING_RANGE_RC, THROTTLE_RANGE_RC, Command
from vehicle_model.camera import StereoCamera
from vehicle_model.errors import FollowerCheckError
from vehicle_model.pedestrian import PedestrianState
from vehicle_model.sensors import Detection, Observation, Odometry, Sensor, Truth, VehicleTruth


def random_observation(rng: np.random.Generator, t_s: float, sensors: frozenset[Sensor],
                       camera: StereoCamera, *, detection: bool | None = None) -> Observation:
    """A plausible-to-extreme observation for the declared sensors.

    Parameters
    ----------
    rng
        Source of randomness.
    t_s
        Observation time, s.
    sensors
        The follower's declared sensors.
    camera
        Geometry for the stereo frame's shape and the detection's range.
    detection
        Force a detection (True), none (False) or draw it (None).
    """
    odometry = Odometry(float(rng.uniform(-0.5, 5.0)), float(rng.uniform(-3.0, 3.0)))
    has_detection = bool(rng.random() < 0.7) if detection is None else detection
    det = None
    if has_detection and Sensor.DETECTOR in sensors:
        det = Detection(float(rng.uniform(0.05, 2 * camera.max_range_m)),
                        float(rng.uniform(-math.pi, math.pi)), t_s - float(rng.uniform(0.0, 0.2)))
    frame = None
    if Sensor.STEREO_CAMERA in sensors:
        frame = rng.integers(0, 256, (6, camera.height_px, camera.width_px), dtype=np.uint8)
    truth = None
    if Sensor.PRIVILEGED_TRUTH in sensors:
        vehicle = VehicleTruth(*rng.uniform(-20, 20, 2), float(rng.uniform(-math.pi, math.pi)),
                               float(rng.uniform(0, 3)), float(rng.uniform(-2, 2)),
                               float(rng.uniform(-0.5, 0.5)))
        pedestrian = PedestrianState(*rng.uniform(-20, 20, 2), float(rng.uniform(-math.pi, math.pi)),
                                     float(rng.uniform(0, 2)), bool(rng.random() < 0.8))
        truth = Truth(vehicle, pedestrian)
    return Observation(t_s, odometry, det, frame, truth)


def _observations(seed: int, steps: int, sensors: frozenset[Sensor], camera: StereoCamera,
                  period_s: float, detection: bool | None = None) -> Iterator[Observation]:
    rng = np.random.default_rng(seed)
    for k in range(steps):
        yield random_observation(rng, k * period_s, sensors, camera, detection=detection)


def _check_command(follower: Follower, command: Any, where: str) -> Command:
    if not isinstance(command, Command):
        raise FollowerCheckError(f"{follower.id}: act() returned {type(command).__name__}, "
                                 f"not a Command ({where})")
    for name, (low, high) in (("steering", STEERING_RANGE_RC), ("throttle", THROTTLE_RANGE_RC)):
        value = getattr(command, name)
        if not (isinstance(value, (int, float)) and math.isfinite(value) and low <= value <= high):
            raise FollowerCheckError(f"{follower.id}: {name} {value!r} is not finite in "
                                     f"[{low:g}, {high:g}] ({where})")
    if follower.mode not in follower.modes:
        raise FollowerCheckError(f"{follower.id}: mode {follower.mode!r} not in {follower.modes} ({where})")
    return command


def check_follower(follower: Follower, *, seed: int = 0, steps: int = 150,
                   camera: StereoCamera | None = None) -> None:
    """Check that a follower honours the contract; raise on the first breach.

    Checks: the :class:`~followers.contract.Follower` attributes are there and
    sensible; every command is a finite :class:`Command` within the RC ranges
    for random and extreme observations; the follower survives a long run of
    missing detections; and the same seed gives the same commands.

    Parameters
    ----------
    follower
        The follower under test.
    seed
        Seed of the random observations and of ``follower.reset``.
    steps
        Observations per phase.
    camera
        Camera geometry for frame shapes and ranges (defaults to the default
        camera, scaled to the follower's ``render_settings`` when it has them).

    Raises
    ------
    FollowerCheckError
        Describing the first breach found.
    """
    camera = camera or StereoCamera()
    settings = getattr(follower, "render_settings", None)
    if settings is not None:
        camera = camera.scaled(settings.width_px, settings.height_px)
    if not isinstance(follower, Follower):
        raise FollowerCheckError(f"{follower!r} does not satisfy the Follower protocol "
                                 "(id, sensors, modes, mode, target_gap_m, reset, act)")
    sensors = frozenset(follower.sensors)
    if not sensors or not all(isinstance(s, Sensor) for s in sensors):
        raise FollowerCheckError(f"{follower.id}: sensors must be a non-empty set of Sensor, got {sensors}")
    if not (isinstance(follower.target_gap_m, (int, float)) and follower.target_gap_m > 0):
        raise FollowerCheckError(f"{follower.id}: target_gap_m must be > 0, got {follower.target_gap_m!r}")
    if not follower.modes:
        raise FollowerCheckError(f"{follower.id}: modes must name at least one mode")
    period = 1.0 / getattr(follower, "control_rate_hz", 15.0)

    def run(phase_seed: int, detection: bool | None) -> list[tuple[float, float, bool, str]]:
        follower.reset(phase_seed)
        out = []
        for k, obs in enumerate(_observations(phase_seed, steps, sensors, camera, period, detection)):
            where = f"phase seed {phase_seed}, step {k}, detection {detection}"
            cmd = _check_command(follower, follower.act(obs), where)
            out.append((cmd.steering, cmd.throttle, cmd.emergency_stop, follower.mode))
        return out

    first = run(seed, None)
    run(seed + 1, False)
    run(seed + 2, True)
    if run(seed, None) != first:
        raise FollowerCheckError(f"{follower.id}: the same seed and observations gave different commands")
