"""One simulated world: vehicle, actuators, the leader, other people and sensors.

``World.reset(seed)`` -> ``World.observe(sensors)`` -> ``World.step(command)``,
at the control rate; the physics sub-steps with RK4 inside each period.  The
single-world path uses plain floats (no tiny numpy arrays), so a control
period costs tens of microseconds; :mod:`vehicle_model.batch` runs the same
equations on arrays for many worlds.

The leader walks its plan by the world's clock; other people (optional)
walk theirs on clocks of their own and wait for a stopped car
(:mod:`vehicle_model.crowd`).  Every draw for the others comes from child
streams of the episode's seed after the plan's and the sensors', so a scene
without others is bit for bit what it was before others existed.
"""

from __future__ import annotations

import collections
import math
from dataclasses import dataclass, field
from typing import Callable, Collection, Sequence

import numpy as np

from vehicle_model.actuators import (
    Command,
    check_command,
    esc_acceleration,
    esc_drive_and_brake,
    esc_lag_step,
    servo_step,
    steering_angle_from_rc,
)
from vehicle_model.backend import MATH
from vehicle_model.crowd import OtherWalker, start_overlaps
from vehicle_model.dynamics import dynamics_for, initial_state, yaw_rate_of
from vehicle_model.errors import ConfigError
from vehicle_model.integrators import rk4_step, substeps
from vehicle_model.params import ActuatorParams, VehicleParams
from vehicle_model.pedestrian import PedestrianState, Walker, WalkPlan
from vehicle_model.scene import Clutter
from vehicle_model.sensors import (
    Detection,
    Observation,
    Sensor,
    SensorParams,
    Truth,
    VehicleTruth,
    in_detector_view,
    measure_descriptor,
    measure_detection,
    measure_odometry,
)
from vehicle_model.validation import require_finite, require_positive
from vehicle_model.visibility import visible, visible_fractions

PlanSource = WalkPlan | Callable[[np.random.Generator], WalkPlan]
Renderer = Callable[["World"], np.ndarray]


@dataclass(frozen=True)
class Pose:
    """A planar pose and forward speed: x, y (m), yaw (rad), speed (m/s)."""

    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0
    speed: float = 0.0

    def __post_init__(self) -> None:
        require_finite(self, "x", "y", "yaw", "speed")
        if self.speed < 0:
            raise ConfigError(f"Pose.speed must be >= 0 (the car drives forward only), got {self.speed!r}")


@dataclass(frozen=True)
class WorldConfig:
    """Everything about a world except the pedestrian's walk.

    Attributes
    ----------
    vehicle, actuators, sensors
        Parameter sets of the chassis, the servo/ESC and the sensors.
    start
        Vehicle start pose.
    control_rate_hz
        Rate of observe/act/step (the camera rate), Hz.
    physics_max_step_s
        Longest RK4 sub-step, s.
    """

    vehicle: VehicleParams = field(default_factory=VehicleParams)
    actuators: ActuatorParams = field(default_factory=ActuatorParams)
    sensors: SensorParams = field(default_factory=SensorParams)
    start: Pose = field(default_factory=Pose)
    control_rate_hz: float = 15.0
    physics_max_step_s: float = 0.02

    def __post_init__(self) -> None:
        require_positive(self, "control_rate_hz", "physics_max_step_s")

    @property
    def control_period_s(self) -> float:
        """Length of one control period, s."""
        return 1.0 / self.control_rate_hz


def seed_streams(seed: int, count: int) -> list[np.random.Generator]:
    """Independent generators derived from one seed (plan, sensors, ...)."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ConfigError(f"seed must be a non-negative integer, got {seed!r}")
    return [np.random.Generator(np.random.PCG64(s)) for s in np.random.SeedSequence(int(seed)).spawn(count)]


def _plan_of(source: PlanSource, rng: np.random.Generator, what: str) -> WalkPlan:
    plan = source(rng) if callable(source) else source
    if not isinstance(plan, WalkPlan):
        raise ConfigError(f"{what} must give a WalkPlan, got {type(plan).__name__}")
    return plan


class World:
    """A single simulated world.

    Parameters
    ----------
    config
        Vehicle, actuator and sensor parameters, start pose and rates.
    plan
        The pedestrian's walk, or a function building it from a generator
        (for walks that differ per seed).
    renderer
        Function producing the ``(6, H, W)`` stereo frame of the current
        state; needed only by followers that declare the stereo camera.
    others
        The other people's walks (plans or functions of a generator), each
        plan's ``pedestrian_id`` its appearance.
    clutter
        The scene's static objects: they hide people from the detector when
        the sensors' ``occlusion`` is on (and are ignored otherwise).
    """

    def __init__(self, config: WorldConfig, plan: PlanSource,
                 renderer: Renderer | None = None, others: Sequence[PlanSource] = (),
                 clutter: Sequence[Clutter] = ()) -> None:
        self.config = config
        self.clutter = tuple(clutter)
        self._plan_source = plan
        self._other_sources = tuple(others)
        self.renderer = renderer
        self._dynamics = dynamics_for(config.vehicle)
        self._substeps, self._dt = substeps(config.control_period_s, config.physics_max_step_s)
        self._latency_steps = config.sensors.latency_steps(config.control_period_s)
        vp, ap = config.vehicle, config.actuators
        dynamics = self._dynamics

        def rhs(state: tuple, inputs: tuple) -> tuple:
            delta, drive, brake = inputs
            accel = esc_acceleration(drive, brake, state[3], ap, MATH)
            return dynamics(state, (delta, accel), vp, MATH)

        self._rhs = rhs
        self._seeded = False

    # -- episode ---------------------------------------------------------
    def reset(self, seed: int,
              sensors: Collection[Sensor] = (Sensor.ODOMETRY, Sensor.DETECTOR)) -> Observation:
        """Start a new episode; the same seed gives the same episode, bit for bit.

        Returns the first observation, holding the given ``sensors``.
        """
        plan_rng, self._sensor_rng, others_rng, self._others_sensor_rng, self._descriptor_rng = seed_streams(seed, 5)
        self.seed = int(seed)
        self.plan = _plan_of(self._plan_source, plan_rng, "the plan source")
        self._walker = Walker(self.plan)
        s = self.config.start
        self.other_plans = tuple(_plan_of(source, others_rng, f"others[{i}]")
                                 for i, source in enumerate(self._other_sources))
        if self.other_plans:
            problems = start_overlaps(self.plan, self.other_plans, s.x, s.y, s.yaw, self.config.vehicle)
            if problems:
                raise ConfigError(f"people's start positions: {problems[0]}")
        self._other_walkers = [OtherWalker(p) for p in self.other_plans]
        self._looks = [self.plan.appearance, *(p.appearance for p in self.other_plans)]
        self.others: tuple[PedestrianState, ...] = tuple(w.state for w in self._other_walkers)
        self.state = initial_state(s.x, s.y, s.yaw, s.speed, self.config.vehicle)
        self.steer_rad = 0.0
        self.drive = 0.0
        self.accel_mps2 = 0.0
        self.t_s = 0.0
        self.steps = 0
        self._pending: collections.deque = collections.deque(maxlen=self._latency_steps + 1)
        self._seeded = True
        self._sense()
        self._designated_bearing_rad = None
        if self.config.sensors.designate_leader:  # the operator's tap on the leader, from where the car starts
            fwd, left = self.config.sensors.camera.relative(s.x, s.y, s.yaw, self.pedestrian.x, self.pedestrian.y)
            self._designated_bearing_rad = math.atan2(left, fwd)
        return self.observe(sensors)

    def step(self, command: Command,
             sensors: Collection[Sensor] = (Sensor.ODOMETRY, Sensor.DETECTOR)) -> Observation:
        """Apply one command for one control period and return the next observation.

        ``sensors`` says what the returned observation holds (see ``observe``).

        Raises
        ------
        CommandError
            If the command is not finite or out of range.
        """
        if not self._seeded:
            raise ConfigError("World.step called before World.reset(seed)")
        check_command(command)
        ap, dt = self.config.actuators, self._dt
        target = steering_angle_from_rc(command.steering, ap)
        drive_target, brake = esc_drive_and_brake(command.throttle, command.emergency_stop, ap)
        state, delta, drive, rhs = self.state, self.steer_rad, self.drive, self._rhs
        for _ in range(self._substeps):
            delta = servo_step(delta, target, dt, ap, MATH)
            drive = esc_lag_step(drive, drive_target, dt, ap)
            state = rk4_step(rhs, state, (delta, drive, brake), dt)
            if state[3] < 0.0:
                state = state[:3] + (0.0,) + state[4:]
        self.state, self.steer_rad, self.drive = state, delta, drive
        self.accel_mps2 = esc_acceleration(drive, brake, state[3], ap, MATH)
        if self._other_walkers:
            period, vp = self.config.control_period_s, self.config.vehicle
            self.others = tuple(w.advance(period, state[0], state[1], state[2], state[3], vp)
                                for w in self._other_walkers)
        self.steps += 1
        self.t_s = self.steps * self.config.control_period_s
        self._sense()
        return self.observe(sensors)

    # -- sensing ---------------------------------------------------------
    def _sense(self) -> None:
        """Odometry and every person's detection now (queued for the latency), nearest first.

        The leader's draws come from the sensor stream exactly as before
        others existed; the others' from a stream of their own, descriptors
        from a third.
        """
        self.pedestrian = self._walker.at(self.t_s)
        sp = self.config.sensors
        truth = self.vehicle_truth()
        self._odometry = measure_odometry(sp, truth.speed, truth.yaw_rate, self._sensor_rng)
        looks, people = self._looks, [self.pedestrian, *self.others]
        seen: list[bool | None] = [None] * len(people)
        if sp.occlusion:
            seen = [bool(v) for v in visible(sp.camera, truth.x, truth.y, truth.yaw, list(zip(people, looks)),
                                              self.clutter)]
        self._leader_seen = seen[0]
        streams = [self._sensor_rng] + [self._others_sensor_rng] * len(self.others)
        found = []
        for person, look, is_seen, rng in zip(people, looks, seen, streams):
            descriptor = measure_descriptor(sp, look, self._descriptor_rng)
            det = measure_detection(sp, truth, person, look.detection_height_m, self.t_s, rng, seen=is_seen,
                                    descriptor=descriptor)
            if det is not None:
                found.append(det)
        self._pending.append(tuple(sorted(found, key=lambda d: d.range_m)))

    def leader_seen(self) -> bool:
        """Whether the detector could see the leader now, before dropouts and haze (the recorders' label).

        With the sensors' ``occlusion`` on, the ray-cast visibility; otherwise
        the leader is present with the detection point inside the view.
        """
        if self._leader_seen is not None:
            return self._leader_seen
        car = self.vehicle_truth()
        return in_detector_view(self.config.sensors.camera, car.x, car.y, car.yaw, self.pedestrian,
                                self.plan.appearance.detection_height_m)

    def visible_fractions(self) -> np.ndarray:
        """Share of each person's body the camera sees now, ray-cast among people and clutter (the leader first).

        Whatever the sensors' ``occlusion`` setting (the recorders' label of
        every person; :func:`vehicle_model.visibility.visible_fractions`).
        """
        car = self.vehicle_truth()
        return visible_fractions(self.config.sensors.camera, car.x, car.y, car.yaw,
                                 list(zip([self.pedestrian, *self.others], self._looks)), self.clutter)

    def vehicle_truth(self) -> VehicleTruth:
        """True vehicle state (privileged)."""
        s = self.state
        return VehicleTruth(s[0], s[1], s[2], s[3],
                            yaw_rate_of(s, self.steer_rad, self.config.vehicle, MATH), self.steer_rad)

    def truth(self) -> Truth:
        """True vehicle, leader and other people's states (privileged)."""
        return Truth(self.vehicle_truth(), self.pedestrian, self.others)

    def observe(self, sensors: Collection[Sensor] = (Sensor.ODOMETRY, Sensor.DETECTOR)) -> Observation:
        """The observation of the current instant, holding only the declared sensors."""
        if not self._seeded:
            raise ConfigError("World.observe called before World.reset(seed)")
        detections: tuple[Detection, ...] = ()
        if Sensor.DETECTOR in sensors and len(self._pending) == self._pending.maxlen:
            detections = self._pending[0]
        frame = None
        if Sensor.STEREO_CAMERA in sensors:
            if self.renderer is None:
                raise ConfigError("a follower asked for the stereo camera but this World "
                                  "was built without a renderer")
            frame = self.renderer(self)
        truth = self.truth() if Sensor.PRIVILEGED_TRUTH in sensors else None
        return Observation(self.t_s, self._odometry, detections[0] if detections else None, frame, truth, detections,
                           self._designated_bearing_rad)
