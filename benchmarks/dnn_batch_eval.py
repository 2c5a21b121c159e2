"""Closed-loop episodes per second of the DNN follower: one at a time vs. stepped together in a batch.

The same jobs (scenarios x seeds, each cut to ``--seconds``) run
one at a time with :func:`eval.episode.runner.run_episode` (how a sweep
worker ran them: one torch thread) and together with
:func:`eval.episode.batch.run_batch` (one render call per scene and one
network call per step for the whole batch, both cores).  Target (issue 11):
the batch >= 5x the episodes per second of one-at-a-time runs, measured in the same run.

Run: ``python -m benchmarks.dnn_batch_eval [--episodes 24] [--seconds 20] [--repeats 3]``
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import statistics
import time

import followers
from benchmarks.results import write_section
from eval.episode.batch import run_batch
from eval.episode.runner import run_episode
from eval.episode.scenarios import get_scenario

SCENARIOS = ("lap-ccw-12", "lap-cw-6", "random-walk", "stop-and-go")


def jobs(episodes: int, seconds: float) -> list:
    """``episodes`` (scenario, seed) pairs, scenarios cut to ``seconds``."""
    return [(dataclasses.replace(get_scenario(SCENARIOS[k % len(SCENARIOS)]), duration_s=seconds), k // 4)
            for k in range(episodes)]


def one_at_a_time(work: list, follower_id: str, threads: int) -> float:
    """Seconds for all episodes, each run alone."""
    started = time.perf_counter()
    for scenario, seed in work:
        run_episode(followers.make(follower_id, threads=threads), scenario, seed)
    return time.perf_counter() - started


def batched(work: list, follower_id: str, threads: int, batch_size: int) -> float:
    """Seconds for all episodes stepped together ``batch_size`` at a time."""
    started = time.perf_counter()
    run_batch(lambda: followers.make(follower_id, threads=threads), work, batch_size=batch_size)
    return time.perf_counter() - started


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=24)
    parser.add_argument("--seconds", type=float, default=20.0)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--follower", default="dnn-hierarchy-v1")
    args = parser.parse_args()
    work = jobs(args.episodes, args.seconds)
    cases = [("one at a time", 1, None), ("one at a time", 2, None), ("batch of 8", 2, 8),
             (f"batch of {args.episodes}", 2, args.episodes)]
    timings: dict[int, list[float]] = {i: [] for i in range(len(cases))}
    for _ in range(args.repeats):  # interleaved, so load changes hit every case alike
        for i, (_, threads, size) in enumerate(cases):
            seconds = one_at_a_time(work, args.follower, threads) if size is None else \
                batched(work, args.follower, threads, size)
            timings[i].append(seconds)
    base = args.episodes / statistics.median(timings[0])
    lines = ["| execution | torch threads | episodes / s | vs. one at a time (1 thread) |", "|---|---:|---:|---:|"]
    for i, (label, threads, _) in enumerate(cases):
        rate = args.episodes / statistics.median(timings[i])
        lines.append(f"| {label} | {threads} | {rate:.2f} | {rate / base:.2f}x |")
        print(lines[-1], flush=True)
    body = (f"{args.episodes} episodes of {args.follower} ({', '.join(SCENARIOS)}), {args.seconds:g} s each "
            f"({int(args.seconds * 15)} steps); median of {args.repeats} interleaved runs; numba threads "
            f"{os.environ.get('NUMBA_NUM_THREADS', 'default')}.\n\n" + "\n".join(lines))
    write_section("DNN batched closed-loop evaluation",
                  f"python -m benchmarks.dnn_batch_eval --episodes {args.episodes} --seconds {args.seconds:g} "
                  f"--repeats {args.repeats}", body)


if __name__ == "__main__":
    main()
