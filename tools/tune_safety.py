"""Choose the TTC brake's thresholds on a tuning split: record followers' episodes once, replay the brake on them.

    python -m tools.tune_safety record tune-v2/train pursuit-kf-v2 klancar-v1 --out /tmp/ttc-rec
    python -m tools.tune_safety replay /tmp/ttc-rec --set history_s=0.7 --set near_m=0.9

``record`` runs each follower alone (no filter) on every walk and seed of the split and keeps, per control
step, what the brake would be fed (time, odometry, every detection, the follower's command) and the truth: the
car body's clearance to anyone and whether it touched someone while moving.  ``replay`` feeds those steps to
:class:`followers.safety.ttc.TTCBrake` with the given settings and reports, per follower and pooled:

* interventions per minute on the episodes that were collision-free (how often it would overrule a follower
  that needed no help; counted until the first one changes the episode, so a close proxy of the closed loop);
* of the episodes with a collision, how many it acted on before the first contact;
* the reasons of the interventions.

The replay is exact up to the first intervention (the brake reads the follower's episode and changes nothing
until it acts); after it, a closed loop would differ.  Confirm a choice in closed loop with
``ftl benchmark ... --safety ttc --suite tune-v2/val``.  Held-out test suites are refused: the thresholds are
chosen on tuning walks only.  Recordings are this tool's own cache (pickled, read back only from the folder
it wrote); a follower already recorded in the folder is skipped, so an interrupted ``record`` resumes.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import pickle
import sys
from collections import Counter
from multiprocessing import Pool
from pathlib import Path
from typing import Any

import numpy as np

from vehicle_model.errors import ConfigError

#: One recorded step: time (s), odometry speed (m/s) and yaw rate (rad/s), detections (range m, bearing rad,
#: frame time s), the follower's throttle and emergency stop.
Step = tuple[float, float, float, tuple[tuple[float, float, float], ...], float, bool]


class StepRecorder:
    """Stands where the safety filter stands and keeps what the filter would be fed; changes nothing."""

    mode = "none"

    def __init__(self) -> None:
        self.steps: list[Step] = []

    def reset(self, world: Any) -> None:
        """A new episode."""
        self.steps = []

    def __call__(self, world: Any, command: Any) -> tuple[Any, None]:
        """Keep the step's detections, odometry and command; pass the command on."""
        from vehicle_model.sensors import Sensor

        seen = world.observe((Sensor.DETECTOR,))
        self.steps.append((seen.t_s, seen.odometry.speed_mps, seen.odometry.yaw_rate_radps,
                           tuple((d.range_m, d.bearing_rad, d.stamp_s) for d in seen.detections),
                           float(command.throttle), bool(command.emergency_stop)))
        return command, None


def _record_one(job: tuple[str, str, str, int]) -> dict[str, Any]:
    """One episode of one follower, alone, with the brake's inputs and the truth per step."""
    import followers
    from eval.episode import metrics
    from eval.episode.runner import run_episode
    from eval.episode.scenarios import load_scenario_text
    from vehicle_model.threads import limit_threads

    limit_threads(1)
    follower_id, name, text, seed = job
    scenario = dataclasses.replace(load_scenario_text(text, Path(name).name), source=name)
    recorder = StepRecorder()
    traj = run_episode(followers.make(follower_id), scenario, seed, safety=recorder)
    clearance = np.where(traj.ped_present, metrics.clearance_m(traj), np.inf)
    if traj.other_ids:
        others = np.where(traj.others["present"], metrics.others_clearance_m(traj), np.inf)
        clearance = np.minimum(clearance, others.min(axis=1))
    touching = metrics.touching_leader(traj) | metrics.touching_others(traj).any(axis=1)
    return {"follower": follower_id, "walk": name, "seed": seed, "steps": recorder.steps,
            "clearance_m": clearance, "touching": touching, "duration_s": float(traj.t_s[-1]),
            "collisions": metrics.collisions(traj) + metrics.collisions_others(traj)}


def record(split: str, follower_ids: list[str], out: Path, workers: int = 2,
           walks: list[str] | None = None) -> list[Path]:
    """Record every follower on every walk (or the ``walks`` named) and seed of a tuning split: ``out/<follower>.pkl``.

    Raises
    ------
    ConfigError
        For a held-out test suite (the thresholds are chosen on tuning walks only) or an unknown follower.
    """
    from tqdm import tqdm

    import followers
    from eval.episode.suites import get_suite, refuse_held_out, suite_scenarios

    suite, _ = get_suite(split)
    if suite.kind == "test":
        raise ConfigError(f"{split} is a held-out test suite: the brake's thresholds are chosen on tuning walks")
    texts, seeds = suite_scenarios(split)
    refuse_held_out("tools.tune_safety", seeds=seeds)
    if walks:
        unknown = [w for w in walks if not any(name.endswith("/" + w) for name in texts)]
        if unknown:
            raise ConfigError(f"{split} has no walk {unknown[0]!r}")
        texts = {name: text for name, text in texts.items() if name.rsplit("/", 1)[-1] in walks}
    for follower_id in follower_ids:
        followers.spec(follower_id)  # an unknown id is refused by name before anything runs
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for follower_id in follower_ids:
        path = out / f"{follower_id}.pkl"
        if path.exists():
            written.append(path)
            continue
        jobs = [(follower_id, name, text, seed) for name, text in texts.items() for seed in seeds]
        with Pool(workers) as pool:
            episodes = list(tqdm(pool.imap_unordered(_record_one, jobs, chunksize=4), total=len(jobs),
                                 desc=follower_id, unit="episode"))
        partial = path.with_suffix(".partial")
        partial.write_bytes(pickle.dumps(sorted(episodes, key=lambda e: (e["walk"], e["seed"]))))
        os.replace(partial, path)
        written.append(path)
    return written


def replay_episode(episode: dict[str, Any], settings: Any) -> tuple[np.ndarray, list[str]]:
    """Per step of a recorded episode: the brake's action index (0 none, 1 limit, 2 brake) and its reason."""
    from followers.safety.ttc import ACTIONS, TTCBrake, overrule
    from vehicle_model.actuators import Command
    from vehicle_model.sensors import Detection

    brake, acts, reasons = TTCBrake(settings), [], []
    for t, speed, yaw_rate, detections, throttle, estop in episode["steps"]:
        seen = tuple(Detection(r, b, stamp) for r, b, stamp in detections)
        _, why = overrule(brake.danger(t, speed, seen, yaw_rate), Command(0.0, throttle, estop))
        acts.append(0 if why is None else ACTIONS.index(why.action))
        reasons.append("" if why is None else why.reason)
    return np.asarray(acts, dtype=int), reasons


def summarise(episodes: list[dict[str, Any]], settings: Any) -> dict[str, Any]:
    """Interventions per minute on collision-free episodes, collisions acted on before contact, the reasons."""
    onsets, minutes, hit, acted = 0, 0.0, 0, 0
    why: Counter[str] = Counter()
    for episode in episodes:
        acts, reasons = replay_episode(episode, settings)
        active = acts > 0
        starts = np.flatnonzero(active & ~np.r_[False, active[:-1]])
        if episode["collisions"] == 0:
            onsets += len(starts)
            minutes += episode["duration_s"] / 60.0
            why.update(reasons[k] for k in starts)
        else:
            hit += 1
            touching = np.asarray(episode["touching"])[:len(acts)]
            first = int(np.argmax(touching)) if touching.any() else len(acts)
            acted += bool(active[:first + 1].any())
    return {"onsets": onsets, "minutes": minutes, "per_min": onsets / minutes if minutes else math.nan,
            "collided": hit, "acted": acted, "reasons": dict(why.most_common())}


def _summarise_file(job: tuple[Path, Any]) -> tuple[str, dict[str, Any]]:
    path, settings = job
    return path.stem, summarise(pickle.loads(path.read_bytes()), settings)


def _parse_sets(pairs: list[str]) -> dict[str, float]:
    from followers.safety.ttc import TTCSettings

    known = {f.name: f.type for f in dataclasses.fields(TTCSettings)}
    out: dict[str, float] = {}
    for pair in pairs:
        name, sep, value = pair.partition("=")
        if not sep or name not in known:
            raise ConfigError(f"--set {pair!r}: expected NAME=VALUE with NAME one of {', '.join(known)}")
        try:
            out[name] = int(value) if name == "min_points" else float(value)
        except ValueError:
            raise ConfigError(f"--set {pair!r}: {value!r} is not a number") from None
    return out


def main(argv: list[str] | None = None) -> int:
    """The command line: ``record`` or ``replay`` (see the module)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    rec = sub.add_parser("record", help="record followers alone on a tuning split")
    rec.add_argument("split", help="a tuning split, e.g. tune-v2/train")
    rec.add_argument("followers", nargs="+")
    rec.add_argument("--out", type=Path, required=True)
    rec.add_argument("--workers", type=int, default=2)
    rec.add_argument("--walks", default="", help="comma-separated walk names of the split (default: all)")
    rep = sub.add_parser("replay", help="replay the brake on recorded episodes")
    rep.add_argument("folder", type=Path)
    rep.add_argument("--set", action="append", default=[], metavar="NAME=VALUE", help="a TTCSettings field")
    rep.add_argument("--workers", type=int, default=2)
    args = parser.parse_args(argv)
    try:
        if args.command == "record":
            walks = [w for w in args.walks.split(",") if w]
            for path in record(args.split, args.followers, args.out, args.workers, walks):
                print(path)
            return 0
        from followers.safety.ttc import TTCSettings

        settings = TTCSettings(**_parse_sets(args.set))
        files = sorted(args.folder.glob("*.pkl"))
        if not files:
            raise ConfigError(f"{args.folder}: no recordings (run 'record' first)")
        with Pool(args.workers) as pool:
            results = pool.map(_summarise_file, [(f, settings) for f in files])
    except (ConfigError, ValueError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    print(f"{'follower':<16} {'per min':>8} {'minutes':>8} {'collided':>8} {'acted':>6}  reasons")
    for name, r in results:
        print(f"{name:<16} {r['per_min']:>8.2f} {r['minutes']:>8.1f} {r['collided']:>8} {r['acted']:>6}  "
              + ", ".join(f"{k} {v}" for k, v in r["reasons"].items()))
    onsets, minutes = sum(r["onsets"] for _, r in results), sum(r["minutes"] for _, r in results)
    print(f"{'pooled':<16} {onsets / minutes:>8.2f} {minutes:>8.1f} {sum(r['collided'] for _, r in results):>8} "
          f"{sum(r['acted'] for _, r in results):>6}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
