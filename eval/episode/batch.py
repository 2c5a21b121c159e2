"""Many episodes of one follower stepped together (batched closed-loop evaluation).

Each episode keeps its own :class:`~vehicle_model.world.World` (its noise is
that of a one-at-a-time run with the same seed) and its own follower, but
per control step the camera frames of all running episodes are rendered in
one call per scene, and a follower class with a batched ``act_batch`` (the
DNN hierarchy) runs its networks once for the whole batch.  The
trajectories equal :func:`~eval.episode.runner.run_episode`'s up to the
floating-point rounding of the batched networks; ``compute_s`` is the
batch's step time shared equally among its episodes.

When an episode ends, the next job takes its place, so the batch stays
full until the jobs run out.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from typing import Callable, Collection, Protocol, Sequence, cast

from eval.episode.runner import EpisodeLog, check_rate, guarded
from eval.episode.safety import EpisodeSafety, make_safety
from eval.episode.scenarios import Scenario
from eval.episode.trajectory import Trajectory
from followers.contract import BatchedFollower, Follower, is_batched
from vehicle_model.actuators import Command
from vehicle_model.errors import ConfigError
from vehicle_model.render import StereoRenderer
from vehicle_model.sensors import Observation, Sensor
from vehicle_model.world import World, WorldConfig


class StepHook(Protocol):
    """Sees every step of one episode and chooses the command executed (e.g. DAgger's mixing)."""

    def __call__(self, world: World, obs: Observation, command: Command) -> Command:
        """The command to execute, given the follower's ``command`` on ``obs`` in ``world``."""


@dataclass
class _Slot:
    index: int
    follower: Follower
    log: EpisodeLog
    obs: Observation
    hook: StepHook | None
    guard: EpisodeSafety | None = None


def run_batch(make_follower: Callable[[], Follower], jobs: Sequence[tuple[Scenario, int]], *,
              batch_size: int = 16, base_config: WorldConfig | None = None,
              extra_sensors: Collection[Sensor] = (), hook_for: Callable[[int], StepHook | None] | None = None,
              on_episode: Callable[[int, Trajectory], None] | None = None, safety: str = "none") -> list[Trajectory]:
    """Run ``jobs`` (scenario, seed) with up to ``batch_size`` episodes stepped together.

    Parameters
    ----------
    make_follower
        Builds one follower per episode (all of one configuration).
    jobs
        ``(scenario, seed)`` of every episode.
    batch_size
        Episodes stepped together.
    base_config
        World parameters the scenarios' overrides apply to.
    extra_sensors
        Sensors observed besides the follower's (e.g. the privileged truth a
        DAgger labeller reads).
    hook_for
        ``hook_for(job index)`` gives that episode's :class:`StepHook` (or None).
    on_episode
        Called as ``on_episode(job index, trajectory)`` as each episode ends.
    safety
        The safety filter under each episode's follower (as :func:`~eval.episode.runner.run_episode`'s);
        it sees the command a hook chose.

    Returns
    -------
    list of Trajectory
        One per job, in the jobs' order.
    """
    if batch_size < 1:
        raise ConfigError(f"batch_size must be >= 1, got {batch_size}")
    renderers: dict[tuple, StereoRenderer] = {}
    out: list[Trajectory | None] = [None] * len(jobs)
    queue = list(enumerate(jobs))[::-1]
    slots: list[_Slot] = []
    sensors: frozenset[Sensor] = frozenset()
    camera = False

    def start(index: int, scenario: Scenario, seed: int) -> _Slot:
        nonlocal sensors, camera
        follower = make_follower()
        camera = Sensor.STEREO_CAMERA in frozenset(follower.sensors)
        sensors = (frozenset(follower.sensors) | frozenset(extra_sensors)) - {Sensor.STEREO_CAMERA}
        world = scenario.make_world(base_config)
        check_rate(follower, world.config)
        if camera and _scene(scenario, world) not in renderers:
            renderers[_scene(scenario, world)] = scenario.renderer(follower.render_settings, base_config)
        follower.reset(seed)
        obs = world.reset(seed, sensors)
        guard = make_safety(safety)
        if guard is not None:
            guard.reset(world)
        return _Slot(index, follower, EpisodeLog(follower, scenario, seed, world, safety), obs,
                     hook_for(index) if hook_for else None, guard)

    while queue or slots:
        while queue and len(slots) < batch_size:
            index, (scenario, seed) = queue.pop()
            slots.append(start(index, scenario, seed))
        if camera:
            _attach_frames(slots, renderers)
        started = time.perf_counter()
        commands = _act_all([s.follower for s in slots], [s.obs for s in slots])
        share = (time.perf_counter() - started) / len(slots)
        for slot, command in zip(slots, commands):
            chosen = slot.hook(slot.log.world, slot.obs, command) if slot.hook else command
            executed, row = guarded(slot.guard, slot.log.world, chosen)
            slot.log.append(slot.obs, chosen, share, row)
            slot.obs = slot.log.world.step(executed, sensors)
        for slot in [s for s in slots if s.log.done]:
            trajectory = out[slot.index] = slot.log.trajectory()
            if on_episode:
                on_episode(slot.index, trajectory)
        slots = [s for s in slots if not s.log.done]
    return [t for t in out if t is not None]


def _scene(scenario: Scenario, world: World) -> tuple:
    """What a renderer depends on besides the frame: the scenario's clutter and the world's camera."""
    return scenario.clutter, world.config.sensors.camera


def _attach_frames(slots: list[_Slot], renderers: dict[tuple, StereoRenderer]) -> None:
    """Render every slot's current frame, one render call per scene, into its observation."""
    by_scene: dict[tuple, list[_Slot]] = {}
    for slot in slots:
        by_scene.setdefault(_scene(slot.log.scenario, slot.log.world), []).append(slot)
    for scene, group in by_scene.items():
        renderer = renderers[scene]
        frames = renderer.render([renderer.frame_of(s.log.world) for s in group])
        for slot, frame in zip(group, frames):
            slot.obs = dataclasses.replace(slot.obs, stereo_frame=frame)


def _act_all(followers: list[Follower], observations: list[Observation]) -> list[Command]:
    """The followers' commands, through their class's batched ``act_batch`` when it has one."""
    if is_batched(followers[0]):
        return list(cast(BatchedFollower, type(followers[0])).act_batch(followers, observations))
    return [f.act(o) for f, o in zip(followers, observations)]
