"""Sweep throughput in episodes per minute: 1 and 2 local workers, and a Dask LocalCluster of 2 workers.

The same spec each time: ``pursuit-kf-v1`` on lap-ccw-12 and stop-and-go
(40 s and 45 s of simulated time) over ``--seeds`` seeds, into a fresh
folder, so every run executes every cell; the time includes starting the
worker processes (and, for Dask, the cluster's startup is excluded: it is
started once before the timed runs, as a user's cluster would be).
Median over ``--repeats`` runs.

Run: ``python -m benchmarks.sweep_throughput [--seeds 12] [--repeats 3]``
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from benchmarks.results import write_section
from eval.sweep.execution import run_sweep
from eval.sweep.spec import parse_spec


def timed(spec, **how) -> float:
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        counts = run_sweep(spec, Path(tmp) / "out", **how)
        elapsed = time.perf_counter() - start
    if counts.failed:
        raise RuntimeError(f"{counts.failed} cells failed")
    return counts.done / elapsed * 60.0


def main() -> None:
    from dask.distributed import LocalCluster

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=12)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    spec = parse_spec({"name": "throughput", "followers": ["pursuit-kf-v1"],
                       "scenarios": ["lap-ccw-12", "stop-and-go"], "seeds": {"count": args.seeds}}, "benchmark")
    cells = len(spec.cells())
    results = {}
    results["local, 1 worker"] = statistics.median(timed(spec, workers=1) for _ in range(args.repeats))
    results["local, 2 workers"] = statistics.median(timed(spec, workers=2) for _ in range(args.repeats))
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        results["Dask LocalCluster, 2 workers"] = statistics.median(
            timed(spec, scheduler=cluster.scheduler_address) for _ in range(args.repeats))
    base = results["local, 1 worker"]
    lines = [f"{cells} episodes of pursuit-kf-v1 per run (lap-ccw-12 and stop-and-go); median of {args.repeats} runs.",
             "", "| execution | episodes / min | vs. 1 worker |", "|---|---:|---:|"]
    for name, rate in results.items():
        lines.append(f"| {name} | {rate:,.0f} | {rate / base:.2f}x |")
    print("\n".join(lines))
    write_section("Sweep throughput", f"python -m benchmarks.sweep_throughput --seeds {args.seeds} "
                  f"--repeats {args.repeats}", "\n".join(lines))


if __name__ == "__main__":
    main()
