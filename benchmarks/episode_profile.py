"""Where an episode's time goes, by follower kind: the profile that the benchmark's throughput work starts from.

One episode of one follower of each kind (a classical law, the Kalman
pursuit, an MPC iteration-capped, the DNN, a camera follower) on one walk
of ``tune-v1/val`` (a ``curve`` walk), and the DNN and the camera follower
as a sweep runs them (12 walks stepped together), one process, profiled with cProfile;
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
from vehicle_model.threads import limit_threads

#: Kinds a sweep steps in batches (their frames rendered together, their networks run once per step).
BATCHED = ("dnn-hierarchy-v2", "pursuit-kf-vision-v1")
KINDS = {"classical law": "pid-gap-v1", "Kalman pursuit": "pursuit-kf-v1", "MPC (iteration-capped)": "mpc-v2",
         "DNN hierarchy": "dnn-hierarchy-v2", "camera pursuit": "pursuit-kf-vision-v1"}
#: (file suffix, function) whose cumulative time makes up each part; the world's step includes the renderer,
#: which is taken out of it.  A batch renders through ``render`` (``eval.episode.batch``), one episode through
#: ``__call__``; the last two columns are parts of the first two: the compiled ray-casting kernel inside the
#: renderer and onnxruntime's inference inside the follower's act (the floor of a camera or DNN cell).
PARTS = {"follower act": ("followers/", "act"), "renderer": ("vehicle_model/render.py", "__call__"),
         "world step": ("vehicle_model/world.py", "step"), "metrics": ("eval/episode/metrics.py", "compute_metrics")}
BATCH_PARTS = {"follower act": ("followers/", "act_batch"), "renderer": ("eval/episode/batch.py", "_attach_frames")}
FLOOR = {"of which kernel": ("vehicle_model/render_kernel.py", "render_kernel"),
         "of which onnxruntime": ("onnxruntime_inference_collection.py", "run")}
BATCH = 12


def _cells(follower_id: str, count: int = 1) -> list[dict]:
    """The first ``count`` curve walks of ``tune-v1/val``, seed 0, as cells of the follower (benchmark mode)."""
    from ftl import main

    folder = Path(tempfile.mkdtemp())
    main(["suite", "export", "tune-v1/val", str(folder)])
    walks = sorted((folder / "val").glob("*.yaml"))
    walks = (sorted(w for w in walks if w.name.startswith("curve-")) + walks)[:count]
    spec = parse_spec({"name": "profile", "followers": [{"id": follower_id, "params": benchmark_params(follower_id)}],
                       "scenarios": [str(w) for w in walks], "seeds": [0]}, "profile")
    return spec.cells()


def _episode(cells: list[dict]) -> float:
    """Seconds per episode: one alone (run_episode), or several stepped together as a sweep batches them."""
    import followers
    from eval.episode.batch import run_batch
    from eval.episode.metrics import compute_metrics
    from eval.episode.runner import run_episode

    start = time.perf_counter()
    if len(cells) == 1:
        follower = followers.make(cells[0]["follower"], **cells[0]["params"])
        compute_metrics(run_episode(follower, cell_scenario(cells[0]), cells[0]["seed"]))
    else:
        for trajectory in run_batch(lambda: followers.make(cells[0]["follower"], **cells[0]["params"]),
                                    [(cell_scenario(c), c["seed"]) for c in cells], batch_size=len(cells)):
            compute_metrics(trajectory)
    return (time.perf_counter() - start) / len(cells)


def shares(cells: list[dict]) -> dict[str, float]:
    """Share of the profiled time in each part (and of the kernel and the networks in it)."""
    profiler = cProfile.Profile()
    profiler.enable()
    _episode(cells)
    profiler.disable()
    stats = pstats.Stats(profiler)
    total = max(stats.total_tt, 1e-9)  # type: ignore[attr-defined]
    parts = dict(PARTS, **(BATCH_PARTS if len(cells) > 1 else {}), **FLOOR)
    found = {part: 0.0 for part in parts}
    for (file, _, name), (_, _, _, cumulative, callers) in stats.stats.items():  # type: ignore[attr-defined]
        for part, (where, function) in parts.items():
            outermost = not any(caller[2] == function and where in caller[0] for caller in callers)
            if name == function and where in file and outermost:
                found[part] += cumulative
    if len(cells) == 1:
        found["world step"] -= found["renderer"]
    found = {k: max(0.0, v / total) for k, v in found.items()}
    found["rest"] = max(0.0, 1.0 - sum(v for k, v in found.items() if k not in FLOOR))
    return found


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    limit_threads(1)  # as in a sweep worker: one thread for numba's kernel, onnxruntime and numpy
    columns = [*PARTS, "rest", *FLOOR]
    rows = [["kind", "follower", "episodes stepped together", "s per episode (median)",
             *[f"{p} [%]" for p in columns]]]
    runs = [(kind, follower_id, 1) for kind, follower_id in KINDS.items()]
    runs += [(kind, follower_id, BATCH) for kind, follower_id in KINDS.items() if follower_id in BATCHED]
    for kind, follower_id, count in runs:
        cells = _cells(follower_id, count)
        _episode(cells)  # warm up: numba, casadi, onnxruntime sessions
        seconds = statistics.median(_episode(cells) for _ in range(args.repeats))
        split = shares(cells)
        rows.append([kind, follower_id, str(count), f"{seconds:.2f}", *[f"{100 * split[p]:.0f}" for p in columns]])
        print(" | ".join(rows[-1]), flush=True)
    table = "\n".join("| " + " | ".join(r) + " |" for r in [rows[0], ["---"] * len(rows[0]), *rows[1:]])
    write_section("Episode profile by follower kind", f"python -m benchmarks.episode_profile --repeats {args.repeats}",
                  "One episode (a tune-v1/val curve walk, seed 0) per follower kind, one process with one thread, "
                  "and the batched "
                  f"kinds as a sweep steps them ({BATCH} tune-v1/val walks together). Shares of the profiled time "
                  "(cProfile); the last two columns are the compiled renderer kernel and onnxruntime's inference, "
                  "parts of the renderer and act columns: what the Python around them cannot speed up.\n\n" + table)
    print(table)


if __name__ == "__main__":
    main()
