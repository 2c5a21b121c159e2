"""Where an episode's time goes, by follower kind: the profile that the benchmark's throughput work starts from.

One episode of one follower of each kind (a classical law, the Kalman
pursuit, an MPC iteration-capped, the DNN, a camera follower) on one walk
of ``tune-v1/val`` (a ``curve`` walk), one process, profiled with cProfile;
each row splits the episode's wall time into the follower's ``act``, the
stereo renderer, the world's step (dynamics, sensors), the metrics and
what is left (the runner's bookkeeping and the trajectory).  The shares
are of one run (cProfile's overhead inflates small calls, so read them as
shares, not as timings; the episode times are medians over ``--repeats``
runs without the profiler).

Run: ``python -m benchmarks.episode_profile [--repeats 3]``
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import statistics
import tempfile
import time
from pathlib import Path

from benchmarks.results import write_section
from eval.sweep.execution import cell_scenario
from eval.sweep.spec import parse_spec
from eval.sweep.tuning import benchmark_params

KINDS = {"classical law": "pid-gap-v1", "Kalman pursuit": "pursuit-kf-v1", "MPC (iteration-capped)": "mpc-v2",
         "DNN hierarchy": "dnn-hierarchy-v2", "camera pursuit": "pursuit-kf-vision-v1"}
#: (file suffix, function) whose cumulative time makes up each part; the world's step includes the renderer,
#: which is taken out of it.
PARTS = {"follower act": ("followers/", "act"), "renderer": ("vehicle_model/render.py", "__call__"),
         "world step": ("vehicle_model/world.py", "step"), "metrics": ("eval/episode/metrics.py", "compute_metrics")}


def _cell(follower_id: str):
    from ftl import main

    folder = Path(tempfile.mkdtemp())
    main(["suite", "export", "tune-v1/val", str(folder)])
    walk = sorted((folder / "val").glob("curve-*.yaml"))[0]
    spec = parse_spec({"name": "profile", "followers": [{"id": follower_id, "params": benchmark_params(follower_id)}],
                       "scenarios": [str(walk)], "seeds": [0]}, "profile")
    return spec.cells()[0]


def _episode(cell) -> float:
    import followers
    from eval.episode.metrics import compute_metrics
    from eval.episode.runner import run_episode

    start = time.perf_counter()
    follower = followers.make(cell["follower"], **cell["params"])
    compute_metrics(run_episode(follower, cell_scenario(cell), cell["seed"]))
    return time.perf_counter() - start


def shares(cell) -> dict[str, float]:
    """Share of the episode's profiled time in each part."""
    profiler = cProfile.Profile()
    profiler.enable()
    _episode(cell)
    profiler.disable()
    stats = pstats.Stats(profiler)
    total = max(stats.total_tt, 1e-9)  # type: ignore[attr-defined]
    found = {part: 0.0 for part in PARTS}
    for (file, _, name), (_, _, _, cumulative, callers) in stats.stats.items():  # type: ignore[attr-defined]
        for part, (where, function) in PARTS.items():
            outermost = not any(caller[2] == function and where in caller[0] for caller in callers)
            if name == function and where in file and outermost:
                found[part] += cumulative
    found["world step"] -= found["renderer"]
    found = {k: max(0.0, v / total) for k, v in found.items()}
    found["rest"] = max(0.0, 1.0 - sum(found.values()))
    return found


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    rows = [["kind", "follower", "episode [s] (median)", *[f"{p} [%]" for p in PARTS], "rest [%]"]]
    for kind, follower_id in KINDS.items():
        cell = _cell(follower_id)
        _episode(cell)  # warm up: numba, casadi, onnxruntime sessions
        seconds = statistics.median(_episode(cell) for _ in range(args.repeats))
        split = shares(cell)
        rows.append([kind, follower_id, f"{seconds:.2f}", *[f"{100 * split[p]:.0f}" for p in [*PARTS, "rest"]]])
        print(" | ".join(rows[-1]), flush=True)
    table = "\n".join("| " + " | ".join(r) + " |" for r in [rows[0], ["---"] * len(rows[0]), *rows[1:]])
    write_section("Episode profile by follower kind", f"python -m benchmarks.episode_profile --repeats {args.repeats}",
                  "One episode (a tune-v1/val curve walk, seed 0) per follower kind, one process. Shares of the "
                  "profiled time (cProfile).\n\n" + table)
    print(table)


if __name__ == "__main__":
    main()
