"""What is recorded: the paper's protocol, the extended one, the detectors' and tune-v2's, as :class:`LogPlan` lists.

How a plan becomes a drive log is :mod:`eval.learning.recorder`'s job.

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
extended protocol, driven by ``expert-v2`` for a learned follower that drives;
:func:`tune_v2_protocol` (``--protocol tune-v2``) drives ``expert-v3`` through
every walk of ``tune-v2/train``; :func:`people_protocol` (``--protocol people``)
renders detector v2's views of several people (:mod:`eval.learning.people_data`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from eval.episode.scenarios import DEFAULT_CLUTTER, Scenario
from eval.episode.walks import lap_walk, meander, stand_walk
from eval.learning import BOTH, DATASETS, PROTOCOLS, SPLITS
from eval.learning.detector_data import DATASET as DETECTOR_DATASET
from eval.learning.detector_data import HAZE_LEVELS
from eval.learning.people_data import DATASET as PEOPLE_DATASET
from vehicle_model.errors import ConfigError
from vehicle_model.pedestrian import Leg, Pause, WalkPlan, Waypoint

PAPER_COUNTS = {"regression_train_frames": 31_440, "regression_train_logs": 18,
                "classifier_train_frames": 13_639, "classifier_train_logs": 16}
CLASSIFIER_FRAMES, REGRESSION_FRAMES = 852, 1747
HAZE_PER_M = 0.15
CONTROL_RATE_HZ = 15.0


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
        Drive with :class:`~eval.learning.recorder.Exploration` noise on the executed commands (the labels stay clean).
    walk
        A suite walk to drive through (``tune-v2/train/crossing-3009``) instead of the protocol's own scenes;
        ``direction`` is then ``"suite"``.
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
    walk: str = ""

    def scenario(self) -> Scenario:
        """The scenario this log drives through."""
        if self.walk:
            return suite_walk_scenario(self.walk)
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
      :class:`~eval.learning.recorder.Exploration` noise (DART) so the logs hold recoveries;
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


def suite_walk_scenario(ref: str) -> Scenario:
    """The scenario of one suite walk (``tune-v2/train/crossing-3009``); a held-out suite's is refused."""
    from eval.episode.scenarios import load_scenario_text
    from eval.episode.suites import refuse_held_out, suite_scenarios

    suite_ref, _, name = ref.rpartition("/")
    text = suite_scenarios(suite_ref)[0].get(ref)
    if text is None:
        raise ConfigError(f"suite {suite_ref} has no walk {name!r}")
    scenario = load_scenario_text(text, f"{name}.yaml")
    refuse_held_out("recording training data", [scenario])
    return dataclasses.replace(scenario, source=ref)


def tune_v2_protocol(scale: float = 1.0, split: str = "all", dataset: str = "all") -> list[LogPlan]:
    """``expert-v3`` on every walk of ``tune-v2/train``, the paper's classifier logs and its test laps.

    Data that hold what the built-in scenes lack (issue "Perception that generalises"): other people --
    crossing, alongside, overtaking, standing, a look-alike at a fork -- with ray-cast occlusion on,
    person-like clutter, every family and sensing condition of the suite; ``expert-v3`` keeps the leader
    in view first and yields to anyone in its way.  Each walk is one log serving both networks (its whole
    duration at 15 Hz times ``scale``, at least 8 frames), every second one driven with exploration noise
    (DART; the labels stay clean), its episode seed the split's seeds in turn.  The classifier logs (train
    and test) are the paper's, driven by ``expert-v3``; the held-out regression logs are the paper's eight
    test laps, driven by ``expert-v3``.  Nothing here reads a test suite (``tune-v2/val`` stays for
    selection).
    """
    if not (math.isfinite(scale) and scale > 0):
        raise ConfigError(f"scale must be > 0, got {scale!r}")
    from eval.episode.suites import get_suite

    suite, _ = get_suite("tune-v2/train")
    train = suite.split("train")
    plans = [dataclasses.replace(p, driver="expert-v3", name=p.name.replace("-classifier-", "-classifier-v3-"))
             for p in _paper_logs(scale) if p.dataset == "classifier"]
    for k, doc in enumerate(suite.documents("train")):
        frames = max(8, round(doc["duration_s"] * CONTROL_RATE_HZ * scale))
        plans.append(LogPlan(f"train-both-{doc['name']}", "train", BOTH, str(doc.get("pedestrian", "A")), "suite",
                             0, 0.0, frames, train.seeds[k % len(train.seeds)], "expert-v3", explore=k % 2 == 1,
                             walk=f"tune-v2/train/{doc['name']}"))
    plans += [dataclasses.replace(p, driver="expert-v3", name=p.name.replace("-regression-", "-regression-v3-"))
              for p in _paper_logs(scale) if p.split == "test" and p.dataset == "regression"]
    return _select(plans, split, dataset)


def protocol_logs(protocol: str, scale: float = 1.0, split: str = "all", dataset: str = "all") -> list[LogPlan]:
    """The logs of a named protocol (:data:`eval.learning.PROTOCOLS`)."""
    if protocol not in PROTOCOLS:
        raise ConfigError(f"unknown protocol {protocol!r} (known: {', '.join(PROTOCOLS)})")
    return {"paper": paper_protocol, "extended": extended_protocol, "detector": detector_protocol,
            "tune-v2": tune_v2_protocol, "people": people_protocol}[protocol](scale, split, dataset)


#: Frames of one detector-protocol log at scale 1, and logs per pedestrian and split.
DETECTOR_LOG_FRAMES, DETECTOR_LOGS = {"train": 2000, "test": 500}, 8


def detector_protocol(scale: float = 1.0, split: str = "all", dataset: str = "all") -> list[LogPlan]:
    """The stereo detector's logs (:mod:`eval.learning.detector_data`): random poses, both pedestrians.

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


#: Frames of one people-protocol log, and logs per split at scale 1 (``scale`` multiplies the logs).
PEOPLE_LOG_FRAMES, PEOPLE_LOGS = 512, {"train": 64, "test": 16}


def people_protocol(scale: float = 1.0, split: str = "all", dataset: str = "all") -> list[LogPlan]:
    """Detector v2's logs (:mod:`eval.learning.people_data`): one scene of several people per log.

    At scale 1: 64 logs of 512 frames for training (seeds 5000+), 16 for
    testing (seeds 6000+, their generated people from a seed range the
    train split never draws from); ``scale`` multiplies the number of logs.
    """
    plans = []
    for split_name, base in (("train", 5000), ("test", 6000)):
        for k in range(max(1, round(PEOPLE_LOGS[split_name] * scale))):
            plans.append(LogPlan(f"people-{split_name}-{k:03d}", split_name, PEOPLE_DATASET, "various", "random-poses",
                                 0, max(HAZE_LEVELS), PEOPLE_LOG_FRAMES, base + k, driver="none"))
    if dataset not in ("all", PEOPLE_DATASET):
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
