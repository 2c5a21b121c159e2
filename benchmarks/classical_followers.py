"""The classical followers compared: per-step compute time and the spine's metrics over 10 seeds.

Every classical follower drives the eight lap scenarios, random-walk,
lateral-exit, stop-and-go and vanish, ten seeds each, on local worker
processes.  Prints and writes two tables to benchmarks/RESULTS.md: compute
time per control step (median and p99 of each follower's ``act``) and the
comparison (means over episodes; collisions summed; success as a rate).

Run: ``python -m benchmarks.classical_followers [--seeds 10] [--workers 2]``
"""

from __future__ import annotations

import argparse
import multiprocessing
from collections import defaultdict

import numpy as np
from rich.progress import track

import followers
from benchmarks.results import write_section
from eval.episode.metrics import compute_metrics
from eval.episode.runner import run_episode
from eval.episode.scenarios import get_scenario

FOLLOWERS = ["pursuit-kf-v1", "mpc-v1", "klancar-v1", "l-psi-v1", "pid-gap-v1"]
LAPS = [f"lap-{d}-{c}" for d in ("cw", "ccw") for c in (12, 3, 6, 9)]
GROUPS = {"laps (8)": LAPS, "random-walk": ["random-walk"], "lateral-exit": ["lateral-exit"],
          "stop-and-go": ["stop-and-go"], "vanish": ["vanish"]}


def episode(job: tuple[str, str, int]) -> tuple[str, str, int, dict, np.ndarray]:
    follower_id, scenario_id, seed = job
    traj = run_episode(followers.make(follower_id), get_scenario(scenario_id), seed)
    return follower_id, scenario_id, seed, compute_metrics(traj), traj.compute_s


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    jobs = [(f, s, seed) for f in FOLLOWERS for group in GROUPS.values() for s in group
            for seed in range(args.seeds)]
    results = []
    with multiprocessing.get_context("spawn").Pool(args.workers) as pool:
        for row in track(pool.imap_unordered(episode, jobs), total=len(jobs), description="episodes"):
            results.append(row)
    compute = defaultdict(list)
    table = defaultdict(list)
    group_of = {s: g for g, members in GROUPS.items() for s in members}
    for follower_id, scenario_id, _, metrics, compute_s in results:
        compute[follower_id].append(compute_s)
        table[(follower_id, group_of[scenario_id])].append(metrics)

    lines = ["| follower | median [ms] | p99 [ms] | max [ms] | steps |", "|---|---:|---:|---:|---:|"]
    for f in FOLLOWERS:
        t = np.concatenate(compute[f]) * 1e3
        lines.append(f"| {f} | {np.median(t):.3f} | {np.percentile(t, 99):.3f} | {t.max():.2f} | {len(t):,} |")
    compute_body = ("Wall time of `follower.act` per control step over every episode of the comparison "
                    f"({args.workers} worker processes, so the two cores are shared).\n\n" + "\n".join(lines))

    keys = [("success", "success", "{:.0%}", np.mean),
            ("distance_error_rms_m", "gap err RMS [m]", "{:.2f}", np.nanmean),
            ("bearing_error_rms_rad", "bearing RMS [rad]", "{:.2f}", np.nanmean),
            ("in_view_fraction", "in view", "{:.2f}", np.nanmean), ("loss_events", "losses", "{:.1f}", np.mean),
            ("reacquire_time_max_s", "reacquire max [s]", "{:.1f}", np.mean),
            ("min_distance_m", "min dist [m]", "{:.2f}", np.nanmin), ("collisions", "collisions", "{:.0f}", np.sum),
            ("emergency_stop", "e-stops", "{:.0%}", np.mean),
            ("steering_rate_rms", "steer rate [RC/s]", "{:.0f}", np.mean),
            ("jerk_rms", "jerk [m/s^3]", "{:.1f}", np.mean), ("path_length_m", "path [m]", "{:.1f}", np.mean)]
    header = "| scenario | follower | episodes | " + " | ".join(k[1] for k in keys) + " |"
    rows = [header, "|" + "---|" * 3 + "---:|" * len(keys)]
    for group in GROUPS:
        for f in FOLLOWERS:
            ms = table[(f, group)]
            cells = [fmt.format(agg(np.array([float(m[k]) for m in ms]))) for k, _, fmt, agg in keys]
            rows.append(f"| {group} | {f} | {len(ms)} | " + " | ".join(cells) + " |")
    comparison_body = (f"{args.seeds} seeds per scenario. Means over episodes, except min dist (the smallest), "
                       "collisions (the total) and success and e-stops (rates). Gap errors count from the first "
                       "time the gap came within 0.25 m of the target; the target is 1.5 m, except pid-gap-v1's "
                       "1 m (plus its 0.3 s headway). On vanish, success is a controlled stop, and the e-stop is "
                       "the expected end.\n\n" + "\n".join(rows))
    print(compute_body + "\n\n" + comparison_body)
    command = f"python -m benchmarks.classical_followers --seeds {args.seeds} --workers {args.workers}"
    write_section("Classical followers: compute per step", command, compute_body)
    write_section("Classical followers: comparison", command, comparison_body)


if __name__ == "__main__":
    main()
