"""Episodes per second on the demo's mix, before and after: a baseline commit and the working tree in one run.

The cells are the demo's (every registered follower with its demo
settings) on ``--scenarios`` x ``--seeds``, grouped into tasks exactly as
a sweep groups them (``batch_tasks``: the DNN's cells stepped together)
and run by the sweep's own ``run_cells`` with one thread, in one worker
process per code tree: the baseline commit (checked out into a temporary
git worktree) and the working tree, taking turns repeat by repeat so a
change of machine load hits both.  Each process runs every follower once
untimed first (numba's compiled kernels, onnxruntime sessions, casadi's
code generation), so the figures are a running sweep worker's.

For every follower the table gives the median seconds per cell of each
tree, their ratio, and whether the result rows are identical (every metric
but ``compute_ms_*`` and ``deadline_misses``, compared exactly; followers
that do not claim determinism, the MPCs in their demo deadline mode, are
not compared).  The mix's ratio is the sum of the baseline's seconds over
the non-MPC cells by the sum of the tree's; the MPC share is the MPC
cells' part of the whole mix's time, which bounds what speeding up the
rest can give a demo.

Run: ``python -m benchmarks.episode_throughput [--baseline REV] [--scenarios lap-ccw-12,stop-and-go] [--seeds 0]
[--repeats 3]``
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
#: Result columns that may differ between runs of the same cell (wall-clock measurements).
CLOCK_COLUMNS = ("wall_s", "deadline_misses")
#: Columns that name the code rather than describe the episode (they differ between two trees by design).
CODE_COLUMNS = ("follower_hash", "package_version")


def _worker(tree: str) -> None:
    """Run the cells given on stdin with the code of ``tree`` (on sys.path first); print timings and rows."""
    sys.path.insert(0, tree)
    from eval.sweep.execution import batch_tasks, run_cells

    request = json.loads(sys.stdin.read())
    cells, repeats = request["cells"], request["repeats"]
    tasks = batch_tasks(cells, 12)
    warmed: set[str] = set()
    for task in tasks:  # compile and load everything once, as a sweep worker has after its first cell
        if task[0]["follower"] not in warmed:
            run_cells(task[:2] if len(task) > 1 else task, 1)
            warmed.add(task[0]["follower"])
    seconds: dict[str, list[float]] = {}
    rows: dict[str, dict[str, Any]] = {}
    for _ in range(repeats):
        for task in tasks:
            start = time.perf_counter()
            results = run_cells(task, 1)
            seconds.setdefault(task[0]["follower"], []).append((time.perf_counter() - start) / len(task))
            for row, _blob in results:
                rows[row["cell_id"]] = {k: v for k, v in row.items() if isinstance(v, (int, float, str, bool))
                                        or v is None}
    print(json.dumps({"seconds": seconds, "rows": rows}))


def _run_tree(tree: Path, cells: list[dict[str, Any]], repeats: int) -> dict[str, Any]:
    env = dict(os.environ, PYTHONPATH=str(tree), OMP_NUM_THREADS="1", NUMBA_NUM_THREADS="1")
    done = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--worker", str(tree)],
                          input=json.dumps({"cells": cells, "repeats": repeats}), capture_output=True, text=True,
                          env=env, cwd=tree, check=False)
    if done.returncode != 0:
        raise RuntimeError(f"the worker on {tree} failed:\n{done.stderr[-3000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def rows_identical(first: dict[str, Any], second: dict[str, Any]) -> bool:
    """Whether two result rows agree on every column but the wall-clock ones and those naming the code."""
    keys = (set(first) | set(second)) - set(CLOCK_COLUMNS) - set(CODE_COLUMNS)
    return all(_same(first.get(k), second.get(k)) for k in keys if not k.startswith("compute_ms"))


def _kind(follower_id: str) -> str:
    if follower_id.startswith("mpc"):
        return "MPC (demo settings)"
    if follower_id.startswith("dnn"):
        return "DNN hierarchy"
    if "vision" in follower_id:
        return "camera"
    if follower_id.startswith("expert"):
        return "privileged expert"
    return "classical"


def demo_cells(scenarios: list[str], seeds: list[int]) -> list[dict[str, Any]]:
    """The demo spec's cells on the given scenarios and seeds."""
    from eval.sweep.spec import demo_spec

    return [c for c in demo_spec().cells() if c["scenario"] in scenarios and c["seed"] in seeds]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", default="43b65f3", help="commit to compare with (default: before the work)")
    parser.add_argument("--scenarios", default="lap-ccw-12,stop-and-go")
    parser.add_argument("--seeds", default="0")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--followers", default="", help="comma-separated follower ids (default: the demo's all)")
    parser.add_argument("--worker", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        _worker(args.worker)
        return
    from benchmarks.results import write_section
    from eval.tables import markdown_table

    cells = demo_cells(args.scenarios.split(","), [int(s) for s in args.seeds.split(",")])
    if args.followers:
        cells = [c for c in cells if c["follower"] in args.followers.split(",")]
    base = Path(tempfile.mkdtemp(prefix="ftl-baseline-")) / "tree"
    subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(base), args.baseline],
                   check=True, capture_output=True)
    try:
        runs: dict[str, list[dict[str, Any]]] = {"baseline": [], "now": []}
        for repeat in range(args.repeats):  # take turns, so drifting load hits both trees
            order = [("baseline", base), ("now", ROOT)] if repeat % 2 == 0 else [("now", ROOT), ("baseline", base)]
            for name, tree in order:
                runs[name].append(_run_tree(tree, cells, 1))
                print(f"repeat {repeat + 1}/{args.repeats}: {name} done", flush=True)
    finally:
        subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(base)], check=False,
                       capture_output=True)
    followers = list(dict.fromkeys(c["follower"] for c in cells))
    per_cell = {name: {f: statistics.median(statistics.mean(r["seconds"][f]) for r in runs[name]) for f in followers}
                for name in runs}
    counts = {f: sum(c["follower"] == f for c in cells) for f in followers}
    header = ["kind", "follower", "cells", "baseline [s/cell]", "now [s/cell]", "speed-up", "rows identical"]
    table = []
    for f in followers:
        before, now = runs["baseline"][0]["rows"], runs["now"][0]["rows"]
        ids = [c["cell_id"] for c in cells if c["follower"] == f]
        deterministic = all(before[i].get("deterministic", True) for i in ids)
        differing = sorted({k for i in ids for k in set(before[i]) | set(now[i])
                            if not rows_identical({k: before[i].get(k)}, {k: now[i].get(k)})})
        same = (("yes" if not differing else "NO: " + ", ".join(differing)) if deterministic
                else "not compared (not deterministic)")
        table.append([_kind(f), f, str(counts[f]), f"{per_cell['baseline'][f]:.2f}", f"{per_cell['now'][f]:.2f}",
                      f"{per_cell['baseline'][f] / per_cell['now'][f]:.2f}x", same])

    def total(name: str, mpc: bool | None) -> float:
        return sum(per_cell[name][f] * counts[f] for f in followers if mpc is None or f.startswith("mpc") == mpc)

    summary = (f"Non-MPC cells of the mix: {total('baseline', False):.1f} s -> {total('now', False):.1f} s, "
               f"**{total('baseline', False) / total('now', False):.2f}x**. Whole mix (MPC included): "
               f"{total('baseline', None) / total('now', None):.2f}x; the MPC cells' share of the mix's time: "
               f"{100 * total('baseline', True) / total('baseline', None):.0f}% before, "
               f"{100 * total('now', True) / total('now', None):.0f}% now.")
    print(markdown_table([header, *table]))
    print(summary)
    command = (f"python -m benchmarks.episode_throughput --baseline {args.baseline} --scenarios {args.scenarios} "
               f"--seeds {args.seeds} --repeats {args.repeats}" + (f" --followers {args.followers}" if args.followers
                                                                   else ""))
    write_section("Episode throughput on the demo's mix", command,
                  f"The demo's cells on {args.scenarios} (seeds {args.seeds}), one worker process per code tree "
                  f"with one thread, the baseline commit {args.baseline} and the working tree taking turns, "
                  f"medians of {args.repeats} repeats.  What a camera or DNN cell keeps is the numba ray-casting "
                  f"kernel and onnxruntime's inference (see the episode profile above), which this comparison "
                  f"does not change.\n\n" + markdown_table([header, *table]) + "\n\n" + summary)


if __name__ == "__main__":
    main()
