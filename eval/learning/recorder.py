"""How a drive log is recorded: one drive of a follower (or a DAgger learner, labelled by an expert) through a scenario.

:func:`record_drive` drives and writes one HDF5 log; :func:`record_protocol`
records every log of a protocol (:mod:`eval.learning.protocols`: what is
recorded), in parallel and resumably, and writes its manifest.
"""

from __future__ import annotations

import dataclasses
import json
import math
import multiprocessing
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable, cast

import numpy as np

import followers
from eval.episode.scenarios import Scenario
from eval.learning import BOTH
from eval.learning.detector_data import DATASET as DETECTOR_DATASET
from eval.learning.detector_data import record_detector_log
from eval.learning.drive_log import DriveLogError, DriveLogMeta, DriveLogWriter, log_info
from eval.learning.people_data import DATASET as PEOPLE_DATASET
from eval.learning.people_data import record_people_log
from eval.learning.protocols import PAPER_COUNTS, LogPlan
from vehicle_model.actuators import Command, saturate
from vehicle_model.atomic import atomic_write_text
from vehicle_model.errors import ConfigError
from vehicle_model.render import FrameSpec, RenderSettings
from vehicle_model.sensors import Sensor
from vehicle_model.threads import limit_threads, share_of_cores
from vehicle_model.validation import require_non_negative, require_positive
from vehicle_model.world import World

RENDER_BATCH = 256


def log_row(world: World, label: Command) -> tuple:
    """One drive-log row of the world now (after :meth:`DriveLogWriter.append`'s frame): the label and the truth.

    The leader counts as visible (the MCN's class) when the detector could see
    it (:meth:`~vehicle_model.world.World.leader_seen`): present and inside the
    camera's fields of view and depth range at its detection height, or, with
    the sensors' ray-cast ``occlusion`` on, enough of its body unoccluded.
    The row ends with every person's ray-cast seen share
    (:meth:`~vehicle_model.world.World.visible_fractions`, the log's
    ``visible_fraction``: detector v2's labels), whatever that setting.
    """
    car, ped = world.vehicle_truth(), world.pedestrian
    visible = world.leader_seen()
    return (label.steering, label.throttle, visible, world.t_s, (car.x, car.y, car.yaw), car.speed,
            (ped.x, ped.y, ped.heading), ped.present, tuple((p.x, p.y, p.heading, p.present) for p in world.others),
            tuple(float(v) for v in world.visible_fractions()))


@dataclass(frozen=True)
class Exploration:
    """Noise on the executed command while the label stays the driver's clean one (DART, Laskey et al. 2017).

    The logs then hold the states a slightly wrong command leads to and the
    expert's correction from them: recoveries a learner needs.

    Attributes
    ----------
    steering_std_rc
        Stationary standard deviation of the steering noise (Ornstein-Uhlenbeck), RC units.
    steering_time_s
        Its correlation time, s.
    throttle_std_rc
        Standard deviation of the throttle noise (Ornstein-Uhlenbeck, same time), RC units.
    """

    steering_std_rc: float = 15.0
    steering_time_s: float = 0.8
    throttle_std_rc: float = 6.0

    def __post_init__(self) -> None:
        require_non_negative(self, "steering_std_rc", "throttle_std_rc")
        require_positive(self, "steering_time_s")

    def noise(self, rng: np.random.Generator, dt_s: float) -> Callable[[Command], Command]:
        """A perturbation of successive commands (stateful), drawing from ``rng``."""
        decay = math.exp(-dt_s / self.steering_time_s)
        spread = math.sqrt(1.0 - decay * decay)
        state = [0.0, 0.0]

        def perturb(command: Command) -> Command:
            draws = rng.standard_normal(2)
            state[0] = decay * state[0] + self.steering_std_rc * spread * float(draws[0])
            state[1] = decay * state[1] + self.throttle_std_rc * spread * float(draws[1])
            return saturate(Command(command.steering + state[0], command.throttle + state[1],
                                    command.emergency_stop))
        return perturb


def record_drive(path: Path, scenario: Scenario, seed: int, frames: int, settings: RenderSettings,
                 follower_id: str = "expert-v1", driver_id: str | None = None,
                 exploration: Exploration | None = None) -> Path:
    """Drive through ``scenario`` for ``frames`` steps and log every frame with ``follower_id``'s commands.

    With ``driver_id`` (DAgger: Ross et al. 2011) that follower drives the
    car while ``follower_id`` (the expert) labels every visited state with
    the command it would have given; the log's ``follower_id`` attribute then
    reads ``"<driver>/<labeller>"``.  With ``exploration`` the executed
    command is perturbed and the label is not.  A driver that reads the
    camera at the log's resolution has its own frames logged (rendered once);
    otherwise the drive runs first and its frames are rendered in batches.
    """
    labeller = followers.make(follower_id)
    driver = followers.make(driver_id) if driver_id else labeller
    renderer = scenario.renderer(settings)
    sensors = frozenset(labeller.sensors) | frozenset(driver.sensors)
    live = None
    if Sensor.STEREO_CAMERA in driver.sensors:
        live = renderer if driver.render_settings in (None, settings) else \
            scenario.renderer(driver.render_settings)
    world = scenario.make_world(renderer=live)
    labeller.reset(seed)
    if driver is not labeller:
        driver.reset(seed)
    perturb = exploration.noise(np.random.default_rng([seed, 7]), world.config.control_period_s) \
        if exploration else None
    obs = world.reset(seed, sensors)
    rows: list[tuple] = []
    images: list[np.ndarray] = []
    specs: list[FrameSpec] = []
    for _ in range(frames):
        label = labeller.act(obs)
        command = label if driver is labeller else driver.act(obs)
        if perturb is not None:
            command = perturb(command)
        if live is renderer:
            images.append(cast(np.ndarray, obs.stereo_frame))  # the driver declared the camera
        else:
            specs.append(renderer.frame_of(world))
        rows.append(log_row(world, label))
        obs = world.step(command, sensors)
    who = follower_id if driver is labeller else f"{driver_id}/{follower_id}"
    meta = DriveLogMeta(scenario.id, seed, scenario.pedestrian_id, who, world.config.control_rate_hz,
                        tuple(p.pedestrian_id for p in world.other_plans))
    with DriveLogWriter(path, renderer.camera, settings, meta, visibility=True) as writer:
        for start in range(0, frames, RENDER_BATCH):
            batch = images[start:start + RENDER_BATCH] if images else renderer.render(specs[start:start + RENDER_BATCH])
            for image, row in zip(batch, rows[start:start + RENDER_BATCH]):
                writer.append(image, *row)
    return path


def _is_done(path: Path, frames: int) -> bool:
    try:
        info = log_info(path)
    except DriveLogError:
        return False
    return info["complete"] and info["frames"] == frames


def _record_one(job: tuple[LogPlan, str, RenderSettings, str | None]) -> str:
    plan, out, settings, driver_id = job
    if plan.dataset == DETECTOR_DATASET:
        record_detector_log(Path(out) / f"{plan.name}.h5", plan.pedestrian_id, plan.seed, plan.frames, settings)
        return plan.name
    if plan.dataset == PEOPLE_DATASET:
        record_people_log(Path(out) / f"{plan.name}.h5", plan.split, plan.seed, plan.frames, settings)
        return plan.name
    record_drive(Path(out) / f"{plan.name}.h5", plan.scenario(), plan.seed, plan.frames, settings,
                 follower_id=plan.driver, driver_id=driver_id, exploration=Exploration() if plan.explore else None)
    return plan.name


def record_protocol(out: Path, plans: list[LogPlan], settings: RenderSettings, workers: int = 1,
                    on_done: Callable[[str, bool], None] | None = None, driver_id: str | None = None,
                    protocol: str = "paper") -> dict:
    """Record every log not already complete, then write and return the manifest.

    Parameters
    ----------
    out
        Output folder.
    plans
        The logs (e.g. :func:`paper_protocol`).
    settings
        Renderer settings of every log.
    workers
        Worker processes (logs run in parallel).
    on_done
        Called as ``on_done(name, skipped)`` for every log as it is finished.
    driver_id
        A follower that drives while each log's expert labels (DAgger); None: the expert drives.
    """
    if workers < 1:
        raise ConfigError(f"workers must be >= 1, got {workers}")
    if driver_id is not None:
        followers.spec(driver_id)
    out.mkdir(parents=True, exist_ok=True)
    todo = []
    for plan in plans:
        if _is_done(out / f"{plan.name}.h5", plan.frames):
            if on_done:
                on_done(plan.name, True)
        else:
            todo.append((plan, str(out), settings, driver_id))
    if workers > 1 and len(todo) > 1:
        with multiprocessing.get_context("spawn").Pool(workers, limit_threads, (share_of_cores(workers),)) as pool:
            for name in pool.imap_unordered(_record_one, todo):
                if on_done:
                    on_done(name, False)
    else:
        for job in todo:
            name = _record_one(job)
            if on_done:
                on_done(name, False)
    return write_manifest(out, plans, settings, protocol)


def counts_table(manifest: dict) -> list[list[str]]:
    """The manifest's log and frame counts per set beside the paper's, as string rows (header first)."""
    t, paper = manifest["totals"], PAPER_COUNTS
    rows = [["set", "logs", "frames", "paper logs", "paper frames"]]
    for dataset in ("regression", "classifier"):
        rows.append([f"{dataset} train", str(t[f"{dataset}_train_logs"]), f"{t[f'{dataset}_train_frames']:,}",
                     str(paper[f"{dataset}_train_logs"]), f"{paper[f'{dataset}_train_frames']:,}"])
    for dataset in ("regression", "classifier"):
        rows.append([f"{dataset} test", str(t[f"{dataset}_test_logs"]), f"{t[f'{dataset}_test_frames']:,}", "", ""])
    for dataset in (DETECTOR_DATASET, PEOPLE_DATASET):
        for split in ("train", "test"):
            if t.get(f"{dataset}_{split}_logs"):
                rows.append([f"{dataset} {split}", str(t[f"{dataset}_{split}_logs"]),
                             f"{t[f'{dataset}_{split}_frames']:,}", "", ""])
    return rows


def write_manifest(out: Path, plans: Iterable[LogPlan], settings: RenderSettings, protocol: str = "paper") -> dict:
    """Describe every log (split, pedestrian, direction, frame counts) in ``out/manifest.json``.

    Totals count a ``both`` log in either data set.
    """
    logs = []
    for plan in plans:
        info = log_info(out / f"{plan.name}.h5")
        logs.append({"file": f"{plan.name}.h5", "split": plan.split, "dataset": plan.dataset, "driver": plan.driver,
                     "explore": plan.explore,
                     "pedestrian": plan.pedestrian_id, "direction": plan.direction, "clock": plan.clock,
                     "haze_per_m": plan.haze_per_m, "seed": plan.seed, "frames": info["frames"],
                     "visible_frames": info["visible"]})
    totals = {}
    for dataset in ("classifier", "regression", DETECTOR_DATASET, PEOPLE_DATASET):
        for split in ("train", "test"):
            kinds = (dataset,) if dataset in (DETECTOR_DATASET, PEOPLE_DATASET) else (dataset, BOTH)
            chosen = [log for log in logs if log["dataset"] in kinds and log["split"] == split]
            totals[f"{dataset}_{split}_logs"] = len(chosen)
            totals[f"{dataset}_{split}_frames"] = sum(log["frames"] for log in chosen)
    manifest = {"protocol": protocol, "renderer": dataclasses.asdict(settings), "logs": logs, "totals": totals,
                "paper": PAPER_COUNTS}
    atomic_write_text(out / "manifest.json", json.dumps(manifest, indent=2) + "\n")
    return manifest
