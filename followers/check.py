"""``check_follower``: the public conformance check (Gymnasium's ``check_env``).

Every registered follower passes it in the test suite; a user's own follower
should pass it before it is compared with the others or put on a car.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Iterable, Iterator

import numpy as np

from followers.contract import BaseFollower, Follower, is_batched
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
        vx, vy = (float(v) for v in rng.uniform(-20, 20, 2))
        vehicle = VehicleTruth(vx, vy, float(rng.uniform(-math.pi, math.pi)),
                               float(rng.uniform(0, 3)), float(rng.uniform(-2, 2)),
                               float(rng.uniform(-0.5, 0.5)))
        px, py = (float(v) for v in rng.uniform(-20, 20, 2))
        pedestrian = PedestrianState(px, py, float(rng.uniform(-math.pi, math.pi)),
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
        raise FollowerCheckError(f"{follower.id}: returned {type(command).__name__}, not a Command ({where})")
    for name, (low, high) in (("steering", STEERING_RANGE_RC), ("throttle", THROTTLE_RANGE_RC)):
        value = getattr(command, name)
        if not (isinstance(value, (int, float)) and math.isfinite(value) and low <= value <= high):
            raise FollowerCheckError(f"{follower.id}: {name} {value!r} is not finite in "
                                     f"[{low:g}, {high:g}] ({where})")
    if follower.mode not in follower.modes:
        raise FollowerCheckError(f"{follower.id}: mode {follower.mode!r} not in {follower.modes} ({where})")
    return command


def _own_command(follower: Follower, obs: Observation) -> Any:
    """The follower's command before any clipping.

    For a :class:`BaseFollower` (whose ``act`` clips) the ``_act`` output that
    ``act`` kept in ``raw_command``; ``act``'s otherwise.
    """
    command = follower.act(obs)
    return follower.raw_command if isinstance(follower, BaseFollower) else command


def _camera_for(follower: Follower, camera: StereoCamera | None) -> StereoCamera:
    camera = camera or StereoCamera()
    settings = follower.render_settings
    return camera.scaled(settings.width_px, settings.height_px) if settings is not None else camera


def _run(follower: Follower, phase_seed: int, steps: int, detection: bool | None,
         camera: StereoCamera) -> list[tuple[float, float, bool, str]]:
    follower.reset(phase_seed)
    period = 1.0 / follower.control_rate_hz
    out = []
    for k, obs in enumerate(_observations(phase_seed, steps, frozenset(follower.sensors), camera, period,
                                          detection)):
        where = f"phase seed {phase_seed}, step {k}, detection {detection}"
        cmd = _check_command(follower, _own_command(follower, obs), where)
        out.append((cmd.steering, cmd.throttle, cmd.emergency_stop, follower.mode))
    return out


def command_trace(follower: Follower, *, seed: int = 0, steps: int = 45,
                  camera: StereoCamera | None = None) -> list[tuple[float, float, bool, str]]:
    """The follower's commands and modes on the check's random observations: a fingerprint of its behaviour.

    ``(steering, throttle, emergency_stop, mode)`` per step, from ``reset(seed)``
    on observations drawn from ``seed`` (detections forced on and off at
    random); the released-settings snapshot pins it for every released id.
    """
    return _run(follower, seed, steps, None, _camera_for(follower, camera))


def check_attributes(follower: Follower, *, seed: int = 0, steps: int = 150,
                     camera: StereoCamera | None = None) -> None:
    """The :class:`~followers.contract.Follower` attributes are there and sensible.

    Raises
    ------
    FollowerCheckError
        Naming the attribute.
    """
    if not isinstance(follower, Follower):
        raise FollowerCheckError(f"{follower!r} does not satisfy the Follower protocol "
                                 "(id, sensors, modes, mode, target_gap_m, control_rate_hz, render_settings, "
                                 "deterministic, reset, act)")
    sensors = frozenset(follower.sensors)
    if not sensors or not all(isinstance(s, Sensor) for s in sensors):
        raise FollowerCheckError(f"{follower.id}: sensors must be a non-empty set of Sensor, got {sensors}")
    for name in ("target_gap_m", "control_rate_hz"):
        value = getattr(follower, name)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
            raise FollowerCheckError(f"{follower.id}: {name} must be > 0, got {value!r}")
    if not follower.modes:
        raise FollowerCheckError(f"{follower.id}: modes must name at least one mode")
    if not isinstance(follower.deterministic, bool):
        raise FollowerCheckError(f"{follower.id}: deterministic must be a bool, got {follower.deterministic!r}")


def check_command_range(follower: Follower, *, seed: int = 0, steps: int = 150,
                        camera: StereoCamera | None = None) -> None:
    """Every command the strategy itself computes is a finite :class:`Command` within the RC ranges.

    The strategy's own output is checked, before ``act``'s last clip, for
    random and extreme observations.

    Raises
    ------
    FollowerCheckError
        Naming the value and the step.
    """
    _run(follower, seed, steps, None, _camera_for(follower, camera))


def check_missing_detections(follower: Follower, *, seed: int = 0, steps: int = 150,
                             camera: StereoCamera | None = None) -> None:
    """The follower survives a long run without detections, then a long run with one every step.

    Raises
    ------
    FollowerCheckError
        Naming the value and the step.
    """
    cam = _camera_for(follower, camera)
    _run(follower, seed + 1, steps, False, cam)
    _run(follower, seed + 2, steps, True, cam)


def check_determinism(follower: Follower, *, seed: int = 0, steps: int = 150,
                      camera: StereoCamera | None = None) -> None:
    """The same seed and observations give the same commands (skipped for ``deterministic = False``).

    Raises
    ------
    FollowerCheckError
        If two runs differ.
    """
    if not follower.deterministic:
        return
    cam = _camera_for(follower, camera)
    if _run(follower, seed, steps, None, cam) != _run(follower, seed, steps, None, cam):
        raise FollowerCheckError(f"{follower.id}: the same seed and observations gave different commands "
                                 "(set deterministic = False if it is random by design)")


def check_batch(follower: Follower, *, seed: int = 0, steps: int = 150,
                camera: StereoCamera | None = None) -> None:
    """A batched follower's ``act_batch`` gives what ``act`` gives (skipped for a follower that is not batched).

    The same seed and observations run once through ``act`` and once, as a
    batch of one, through the class's ``act_batch``; commands must agree
    within 1e-6 RC units and modes exactly.

    Raises
    ------
    FollowerCheckError
        If ``act_batch`` fails, returns the wrong count, or gives other commands.
    """
    if not is_batched(follower) or not follower.deterministic:
        return
    cam = _camera_for(follower, camera)
    batched: Any = type(follower)  # is_batched: its class has act_batch
    act_batch = batched.act_batch
    alone = _run(follower, seed, steps, None, cam)
    follower.reset(seed)
    period = 1.0 / follower.control_rate_hz
    for k, obs in enumerate(_observations(seed, steps, frozenset(follower.sensors), cam, period, None)):
        try:
            out = list(act_batch([follower], [obs]))
        except Exception as err:
            raise FollowerCheckError(f"{follower.id}: act_batch raised {type(err).__name__}: {err}") from err
        if len(out) != 1:
            raise FollowerCheckError(f"{follower.id}: act_batch of one follower returned {len(out)} commands")
        cmd = _check_command(follower, out[0], f"act_batch, step {k}")
        steering, throttle, estop, mode = alone[k]
        if (abs(cmd.steering - steering) > 1e-6 or abs(cmd.throttle - throttle) > 1e-6
                or cmd.emergency_stop != estop or follower.mode != mode):
            raise FollowerCheckError(f"{follower.id}: act_batch gave {cmd} ({follower.mode}) at step {k} where act "
                                     f"gave ({steering}, {throttle}, {estop}) ({mode})")


#: The named checks, in the order :func:`check_follower` runs them.
CHECKS: dict[str, Callable[..., None]] = {
    "attributes": check_attributes,
    "command_range": check_command_range,
    "missing_detections": check_missing_detections,
    "determinism": check_determinism,
    "batch": check_batch,
}


def check_follower(follower: Follower, *, seed: int = 0, steps: int = 150,
                   camera: StereoCamera | None = None, checks: Iterable[str] | None = None) -> None:
    """Check that a follower honours the contract; raise on the first breach.

    Runs the named :data:`CHECKS` (all by default): the attributes, the range
    of the strategy's own commands, long runs with and without detections,
    determinism, and a batched follower's ``act_batch`` against ``act``.
    Each can also be called alone.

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
    checks
        Names from :data:`CHECKS` to run (default: all, in order).

    Raises
    ------
    FollowerCheckError
        Describing the first breach found.
    """
    names = list(CHECKS) if checks is None else list(checks)
    unknown = [n for n in names if n not in CHECKS]
    if unknown:
        raise FollowerCheckError(f"unknown check {unknown[0]!r} (checks: {', '.join(CHECKS)})")
    check_attributes(follower)  # always first: the other checks read these attributes
    for name in names:
        if name != "attributes":
            CHECKS[name](follower, seed=seed, steps=steps, camera=camera)
