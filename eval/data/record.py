"""Recording drive logs: one drive of a follower through a scenario, the paper's protocol and the extended one.

The paper's data (DESIGN.md, "Data protocol"), reproduced by
:func:`paper_protocol` at a chosen scale:

- Classifier set: the pedestrian stands at 12, 3, 6 and 9 o'clock; the last
  fifth of each drive shows no pedestrian (it has left), so every log holds
  both classes.  Training: the four positions x pedestrians A and B x clear
  and hazy light = 16 logs of 852 frames (13,632 frames; the paper: 13,639
  from 16 logs).  Held out: four more logs (20%), one per position,
  alternating pedestrian and haze.
- Regression set: the pedestrian walks circular laps from the four clock
  positions while the expert drives.  Training: per pedestrian, four laps
  clockwise and four counter-clockwise (one log per start position) = 16
  logs, plus one drive of repeated lateral exits per pedestrian
  (:func:`exit_drills`) so the set, like the paper's, holds 18 logs and
  teaches recovery when the pedestrian leaves the view sideways; 1,747
  frames each (31,446; the paper: 31,440 from 18 logs).
  Held out: two laps per direction per pedestrian (starting at 12 and at 6
  o'clock) = 8 logs.

The paper does not give its frame rate; here a log's length in frames at
15 Hz sets how many laps the pedestrian walks.  ``scale`` multiplies every
log's frame count (at least 8 frames).

:func:`extended_protocol` (``ftl record --protocol extended``) documents the
extended protocol, driven by ``expert-v2`` for a learned follower that drives.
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
from eval.data import BOTH, DATASETS, PROTOCOLS, SPLITS
from eval.data.detector_data import DATASET as DETECTOR_DATASET
from eval.data.detector_data import HAZE_LEVELS, record_detector_log, visible_label
from eval.data.drive_log import DriveLogError, DriveLogMeta, DriveLogWriter, log_info
from eval.episode.scenarios import DEFAULT_CLUTTER, Scenario
from eval.episode.walks import lap_walk, meander, stand_walk
from eval.threads import limit_threads, share_of_cores
from vehicle_model.actuators import Command, saturate
from vehicle_model.atomic import atomic_write_text
from vehicle_model.errors import ConfigError
from vehicle_model.pedestrian import Leg, Pause, WalkPlan, Waypoint
from vehicle_model.render import FrameSpec, RenderSettings
from vehicle_model.sensors import Sensor
from vehicle_model.validation import require_non_negative, require_positive
from vehicle_model.world import World

PAPER_COUNTS = {"regression_train_frames": 31_440, "regression_train_logs": 18,
                "classifier_train_frames": 13_639, "classifier_train_logs": 16}
CLASSIFIER_FRAMES, REGRESSION_FRAMES = 852, 1747
HAZE_PER_M = 0.15
CONTROL_RATE_HZ = 15.0
RENDER_BATCH = 256


@dataclass(frozen=True)
class LogPlan:
    """One log of a protocol.

    Attributes
    ----------
    name
        File stem.
    split
        ``"train"`` or ``"test"``.
    dataset
        ``"classifier"`` or ``"regression"``.
    pedestrian_id
        ``"A"`` or ``"B"``.
    direction
        ``"cw"``, ``"ccw"``, ``"stand"`` or ``"lateral-exit"``.
    clock
        Start or standing clock position (0 for lateral-exit).
    haze_per_m
        Haze extinction, 1/m (a detector-protocol log mixes levels per frame: the highest).
    frames
        Frames to record.
    seed
        Episode seed.
    driver
        The follower that drives and labels (``expert-v1``: the paper's protocol).
    explore
        Drive with :class:`Exploration` noise on the executed commands (the labels stay clean).
    """

    name: str
    split: str
    dataset: str
    pedestrian_id: str
    direction: str
    clock: int
    haze_per_m: float
    frames: int
    seed: int
    driver: str = "expert-v1"
    explore: bool = False

    def scenario(self) -> Scenario:
        """The scenario this log drives through."""
        duration = self.frames / CONTROL_RATE_HZ
        sensors = {"haze_extinction_per_m": self.haze_per_m}
        if self.dataset == "classifier":
            standing = stand_walk(self.clock)

            def walk(rng, speed_scale, pedestrian_id):
                plan = standing(rng, speed_scale, pedestrian_id)
                return dataclasses.replace(plan, vanish_at_s=0.8 * duration)
            kind = "no_collision"
        elif self.direction == "lateral-exit":
            walk, kind = exit_drills(duration), "follow"
        elif self.direction in EXTENDED_WALKS:
            walk, kind = EXTENDED_WALKS[self.direction](duration), "follow"
        elif self.direction.startswith("lap-stop-"):
            # laps for three quarters of the log, then the pedestrian stands: the lap ends in a stop
            lap_s = 2 * math.pi * 3.0 / 1.2
            walk, kind = lap_walk(self.clock, self.direction == "lap-stop-cw",
                                  laps=0.75 * (duration - 2.0) / lap_s), "follow"
        else:
            lap_s = 2 * math.pi * 3.0 / 1.2
            walk, kind = lap_walk(self.clock, self.direction == "cw", laps=int(duration / lap_s) + 2), "follow"
        return Scenario(f"record-{self.dataset}-{self.direction}-{self.clock}", 1, f"protocol log {self.name}",
                        duration, walk, pedestrian_id=self.pedestrian_id, success=kind, sensor_overrides=sensors,
                        clutter=DEFAULT_CLUTTER)


def exit_drills(duration_s: float):
    """A walk of repeated quick sidesteps out of view, back and forth, lasting ``duration_s``.

    Walks ahead 5-7 m, steps 3 m aside at 2.2 m/s, walks on, turns round and
    does the same on the way back, so a long log keeps teaching recovery
    instead of ending with a pedestrian who stands still.
    """
    def build(rng: np.random.Generator, speed_scale: float, pedestrian_id: str) -> WalkPlan:
        x, y, direction, legs, t = 2.5, 0.0, 1.0, [], 0.0
        while t < duration_s:
            ahead = float(rng.uniform(5.0, 7.0))
            side = 3.0 if rng.random() < 0.5 else -3.0
            target_y = side if abs(y - side) > 1.0 else -side
            stops = [(x + direction * ahead, y, 1.2), (x + direction * (ahead + 0.5), target_y, 2.2),
                     (x + direction * (ahead + 4.0), target_y, 1.2)]
            for px, py, speed in stops:
                t += math.hypot(px - x, py - y) / (speed * speed_scale)
                legs.append(Waypoint(px, py, speed))
                x, y = px, py
            direction = -direction
        return WalkPlan.from_legs((2.5, 0.0), legs, start_delay_s=1.0, speed_scale=speed_scale,
                                  pedestrian_id=pedestrian_id)
    return build


def approach_drills(duration_s: float):
    """Short gaps: the pedestrian walks 4-6 m ahead, turns and walks back towards the car, again and again."""
    def build(rng: np.random.Generator, speed_scale: float, pedestrian_id: str) -> WalkPlan:
        x, y, t, heading = 2.5, 0.0, 0.0, 0.0
        legs: list[Leg] = []
        while t < duration_s:
            heading += float(rng.uniform(-0.6, 0.6))
            out = float(rng.uniform(4.0, 6.0))
            for sign, speed in ((1.0, float(rng.uniform(1.0, 1.5))), (-0.7, float(rng.uniform(0.8, 1.2)))):
                nx, ny = x + sign * out * math.cos(heading), y + sign * out * math.sin(heading)
                t += math.hypot(nx - x, ny - y) / (speed * speed_scale)
                legs.append(Waypoint(nx, ny, speed))
                x, y = nx, ny
            legs.append(Pause(float(rng.uniform(0.5, 2.0))))
        return WalkPlan.from_legs((2.5, 0.0), legs, start_delay_s=1.0, speed_scale=speed_scale,
                                  pedestrian_id=pedestrian_id)
    return build


def stop_go_drills(duration_s: float):
    """Straight legs of 2-4 m with turns up to 45 degrees, a pause of 1.5-4 s after most of them."""
    def build(rng: np.random.Generator, speed_scale: float, pedestrian_id: str) -> WalkPlan:
        legs_count = max(2, int(duration_s / 4.0))
        return meander(legs_count, 45.0, (2.0, 4.0), (0.9, 1.6), 0.7, (1.5, 4.0), (2.5, 0.0))(
            rng, speed_scale, pedestrian_id)
    return build


def leave_drills(duration_s: float):
    """Walks 6-9 m ahead, turns to a drawn side and leaves the scene at 60% of the log: empty views after."""
    def build(rng: np.random.Generator, speed_scale: float, pedestrian_id: str) -> WalkPlan:
        ahead, side = 2.5 + float(rng.uniform(6.0, 9.0)), (1.0 if rng.random() < 0.5 else -1.0)
        legs = [Waypoint(ahead, 0.0, 1.2), Waypoint(ahead, side * 6.0, 1.3)]
        return WalkPlan.from_legs((2.5, 0.0), legs, start_delay_s=1.0, speed_scale=speed_scale,
                                  vanish_at_s=0.6 * duration_s, pedestrian_id=pedestrian_id)
    return build


#: Walks of the extended protocol by their log's ``direction`` (each a function of the log's duration, s).
EXTENDED_WALKS = {"stop-and-go": stop_go_drills, "approach": approach_drills, "leave": leave_drills}
EXTENDED_FRAMES = 900


def paper_protocol(scale: float = 1.0, split: str = "all", dataset: str = "all") -> list[LogPlan]:
    """The logs of the paper's protocol at ``scale``, optionally only one split's or one data set's.

    Parameters
    ----------
    scale
        Factor on every log's frame count (1: the paper's).
    split
        One of :data:`SPLITS`.
    dataset
        One of :data:`DATASETS`.
    """
    if not (math.isfinite(scale) and scale > 0):
        raise ConfigError(f"scale must be > 0, got {scale!r}")
    return _select(_paper_logs(scale), split, dataset)


def extended_protocol(scale: float = 1.0, split: str = "all", dataset: str = "all") -> list[LogPlan]:
    """The extended protocol for a learned follower that drives, at ``scale``, driven by ``expert-v2``.

    What the paper's logs lack (measured: brake labels 3.8% of its regression
    frames, gaps under 1.2 m 1.8%, no lap that ends in a stop):

    - the paper's classifier logs (standing pedestrians, clear and hazy, 20%
      empty), as in :func:`paper_protocol`;
    - walks that serve both networks (``dataset`` ``both``: commands to
      imitate and a walking pedestrian, often at the edge of the view, for
      the MCN): per pedestrian, laps from the four clock positions in both
      directions that end with the pedestrian standing (``lap-stop-*``),
      stop-and-go legs, approach drills (short gaps, a pedestrian walking
      towards the car), lateral exits and a pedestrian who leaves the
      scene (empty cluttered views after); half of the walks are driven with
      :class:`Exploration` noise (DART) so the logs hold recoveries;
    - held out: the paper's eight test laps, driven by ``expert-v2``, and its
      four classifier test logs.

    Every walk is ``EXTENDED_FRAMES`` x ``scale`` frames; classifier and test logs are as long as the
    paper's.
    """
    if not (math.isfinite(scale) and scale > 0):
        raise ConfigError(f"scale must be > 0, got {scale!r}")
    frames = max(8, round(EXTENDED_FRAMES * scale))
    plans = [dataclasses.replace(p, driver="expert-v2", name=p.name.replace("-classifier-", "-classifier-x-"))
             for p in _paper_logs(scale) if p.dataset == "classifier"]
    seed = 1000
    for ped in "AB":
        walks = [(f"lap-stop-{d}", clock) for d in ("cw", "ccw") for clock in (12, 3, 6, 9)]
        walks += [("stop-and-go", 0), ("stop-and-go", 1), ("approach", 0), ("lateral-exit", 0), ("leave", 0)]
        for k, (direction, clock) in enumerate(walks):
            plans.append(LogPlan(f"train-both-{direction}-{clock}-{ped}", "train", BOTH, ped, direction, clock,
                                 0.0, frames, seed, "expert-v2", explore=k % 2 == 1))
            seed += 1
    for ped in "AB":
        for direction in ("cw", "ccw"):
            for clock in (12, 6):
                plans.append(LogPlan(f"test-regression-x-{direction}-{clock}-{ped}", "test", "regression", ped,
                                     direction, clock, 0.0, max(8, round(REGRESSION_FRAMES * scale)), seed,
                                     "expert-v2"))
                seed += 1
    return _select(plans, split, dataset)


def protocol_logs(protocol: str, scale: float = 1.0, split: str = "all", dataset: str = "all") -> list[LogPlan]:
    """The logs of a named protocol (:data:`eval.data.PROTOCOLS`)."""
    if protocol not in PROTOCOLS:
        raise ConfigError(f"unknown protocol {protocol!r} (known: {', '.join(PROTOCOLS)})")
    return {"paper": paper_protocol, "extended": extended_protocol, "detector": detector_protocol}[protocol](
        scale, split, dataset)


#: Frames of one detector-protocol log at scale 1, and logs per pedestrian and split.
DETECTOR_LOG_FRAMES, DETECTOR_LOGS = {"train": 2000, "test": 500}, 8


def detector_protocol(scale: float = 1.0, split: str = "all", dataset: str = "all") -> list[LogPlan]:
    """The stereo detector's logs (:mod:`eval.data.detector_data`): random poses, both pedestrians.

    At scale 1: 8 logs of 2000 frames per pedestrian for training, 8 of 500
    for testing, seeds 1000+ (train) and 2000+ (test), none shared with the
    closed-loop protocols.
    """
    plans = []
    for split_name, base in (("train", 1000), ("test", 2000)):
        frames = max(16, round(DETECTOR_LOG_FRAMES[split_name] * scale))
        for p, ped in enumerate("AB"):
            for k in range(DETECTOR_LOGS):
                plans.append(LogPlan(f"det-{split_name}-{ped}-{k:02d}", split_name, DETECTOR_DATASET, ped,
                                     "random-poses", 0, max(HAZE_LEVELS), frames, base + 100 * p + k,
                                     driver="none"))
    if dataset not in ("all", DETECTOR_DATASET):
        return []
    return [p for p in plans if split in ("all", p.split)]


def _select(plans: list[LogPlan], split: str, dataset: str) -> list[LogPlan]:
    if split not in SPLITS or dataset not in DATASETS:
        raise ConfigError(f"split must be one of {SPLITS} and dataset one of {DATASETS}, got {split!r}, {dataset!r}")
    return [p for p in plans if split in ("all", p.split) and dataset in ("all", p.dataset, BOTH)]


def _paper_logs(scale: float) -> list[LogPlan]:
    cls, reg = max(8, round(CLASSIFIER_FRAMES * scale)), max(8, round(REGRESSION_FRAMES * scale))
    plans, seed = [], 0

    def add(split: str, dataset: str, ped: str, direction: str, clock: int, haze: float, frames: int) -> None:
        nonlocal seed
        hazy = "-haze" if haze > 0 else ""
        name = f"{split}-{dataset}-{direction}-{clock}-{ped}{hazy}"
        plans.append(LogPlan(name, split, dataset, ped, direction, clock, haze, frames, seed))
        seed += 1

    for ped in "AB":
        for clock in (12, 3, 6, 9):
            for haze in (0.0, HAZE_PER_M):
                add("train", "classifier", ped, "stand", clock, haze, cls)
    for i, clock in enumerate((12, 3, 6, 9)):
        add("test", "classifier", "AB"[i % 2], "stand", clock, HAZE_PER_M if i in (1, 2) else 0.0, cls)
    for ped in "AB":
        for direction in ("cw", "ccw"):
            for clock in (12, 3, 6, 9):
                add("train", "regression", ped, direction, clock, 0.0, reg)
        add("train", "regression", ped, "lateral-exit", 0, 0.0, reg)
    for ped in "AB":
        for direction in ("cw", "ccw"):
            for clock in (12, 6):
                add("test", "regression", ped, direction, clock, 0.0, reg)
    return plans


def log_row(world: World, label: Command) -> tuple:
    """One drive-log row of the world now (after :meth:`DriveLogWriter.append`'s frame): the label and the truth.

    The pedestrian counts as visible (the MCN's class) when present and inside
    the camera's fields of view and depth range at its detection height.
    """
    car, ped = world.vehicle_truth(), world.pedestrian
    visible = visible_label(world.config.sensors.camera, car.x, car.y, car.yaw, ped, world.plan.pedestrian_id)
    return (label.steering, label.throttle, visible, world.t_s, (car.x, car.y, car.yaw), car.speed,
            (ped.x, ped.y, ped.heading), ped.present)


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
    meta = DriveLogMeta(scenario.id, seed, scenario.pedestrian_id, who, world.config.control_rate_hz)
    with DriveLogWriter(path, renderer.camera, settings, meta) as writer:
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
    for split in ("train", "test"):
        if t.get(f"{DETECTOR_DATASET}_{split}_logs"):
            rows.append([f"detector {split}", str(t[f"detector_{split}_logs"]), f"{t[f'detector_{split}_frames']:,}",
                         "", ""])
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
    for dataset in ("classifier", "regression", DETECTOR_DATASET):
        for split in ("train", "test"):
            kinds = (dataset,) if dataset == DETECTOR_DATASET else (dataset, BOTH)
            chosen = [log for log in logs if log["dataset"] in kinds and log["split"] == split]
            totals[f"{dataset}_{split}_logs"] = len(chosen)
            totals[f"{dataset}_{split}_frames"] = sum(log["frames"] for log in chosen)
    manifest = {"protocol": protocol, "renderer": dataclasses.asdict(settings), "logs": logs, "totals": totals,
                "paper": PAPER_COUNTS}
    atomic_write_text(out / "manifest.json", json.dumps(manifest, indent=2) + "\n")
    return manifest
