""""A Random Walk" (the paper's final drive test, a video there) and, beyond the paper, the closed-loop comparison.

* random walk: ``dnn-hierarchy-v2`` and ``pursuit-kf-v1`` (the demo's best
  classical follower) on ``random-walk``, seed 0, as animated GIFs with the
  camera view, and their metrics;
* comparison: every registered follower on the paper's eight laps and the
  random walk (success, gap error, collisions) as one table and one figure,
  from a sweep run into ``out/_closed-loop`` (resumable: finished cells are
  kept).  ``--quick``: two laps and the random walk, one seed.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from paper_figs.common import Context, Result, md_table

LAPS = [f"lap-{d}-{c}" for d in ("cw", "ccw") for c in (12, 3, 6, 9)]
WALKERS = ("dnn-hierarchy-v2", "pursuit-kf-v1")
QUICK_SECONDS = 20.0


class RandomWalk:
    """The random walk of two followers, as GIFs and metrics."""

    NAME = "random-walk"
    TITLE = "A Random Walk (the paper's final drive test)"

    def build(self, ctx: Context) -> Result:
        """Build the item."""
        import followers
        from eval.episode.metrics import compute_metrics
        from eval.episode.runner import run_episode
        from eval.episode.scenarios import get_scenario
        from eval.sweep.plots import trajectory_gif

        scenario = get_scenario("random-walk")
        if ctx.quick:
            scenario = dataclasses.replace(scenario, duration_s=QUICK_SECONDS)
        rows = [["follower", "success", "gap error RMS [m]", "in view", "collisions", "min distance [m]"]]
        files, numbers = [], {}
        for follower_id in WALKERS:
            trajectory = run_episode(followers.make(follower_id), scenario, 0)
            metrics = compute_metrics(trajectory)
            numbers[follower_id] = metrics
            files.append(trajectory_gif(trajectory, scenario, ctx.out / f"random-walk-{follower_id}.gif",
                                        max_frames=60 if ctx.quick else 100))
            rows.append([follower_id, str(metrics["success"]), f"{metrics['distance_error_rms_m']:.2f}",
                         f"{metrics['in_view_fraction']:.2f}", str(metrics["collisions"]),
                         f"{metrics['min_distance_m']:.2f}"])
        gifs = "\n\n".join(f"![{f.stem}]({f.name})" for f in files)
        return Result(files, f"{gifs}\n\nrandom-walk, seed 0, {scenario.duration_s:g} s:\n\n{md_table(rows)}",
                      "A video of the car following a pedestrian on a random walk (no figures given).",
                      "Ours is simulated and scored; the paper shows its real car in one drive.", numbers)


class Comparison:
    """Every registered follower on the laps and the random walk."""

    NAME = "closed-loop"
    TITLE = "Beyond the paper: every registered follower in closed loop"

    def build(self, ctx: Context) -> Result:
        """Build the item."""
        from eval.sweep.execution import run_sweep
        from eval.sweep.plots import plot_success_heatmap
        from eval.sweep.report import load_rows, mean_ci
        from eval.sweep.spec import parse_spec

        scenarios = (LAPS[:1] + LAPS[5:6] if ctx.quick else LAPS) + ["random-walk"]
        seeds = list(ctx.seeds[:1] if ctx.quick else ctx.seeds)
        spec = parse_spec({"name": "paper-closed-loop", "followers": "all", "scenarios": scenarios,
                           "seeds": seeds}, "paper_figs")
        folder = ctx.out / "_closed-loop"
        run_sweep(spec, folder, workers=2)
        rows = [r for r in load_rows(folder) if r["status"] == "ok"]
        table = [["follower", "episodes", "laps success", "random-walk success", "gap error RMS [m]",
                  "collisions / episode"]]
        numbers = {}
        for follower in sorted({r["follower"] for r in rows}):
            mine = [r for r in rows if r["follower"] == follower]
            laps = [r["success"] for r in mine if r["scenario"].startswith("lap-")]
            walk = [r["success"] for r in mine if r["scenario"].startswith("random-walk")]
            gap = mean_ci([r["distance_error_rms_m"] for r in mine])
            numbers[follower] = {"laps_success": float(np.mean(laps)), "random_walk_success": float(np.mean(walk)),
                                 "gap_error_rms_m": gap[0], "collisions": float(np.mean([r["collisions"]
                                                                                           for r in mine]))}
            table.append([follower, str(len(mine)), f"{100 * np.mean(laps):.0f}%", f"{100 * np.mean(walk):.0f}%",
                          f"{gap[0]:.2f}", f"{numbers[follower]['collisions']:.2f}"])
        figure = plot_success_heatmap(rows, ctx.out / "closed-loop-success.png")
        return Result([figure], f"![closed loop](closed-loop-success.png)\n\n{len(scenarios)} scenarios x seeds "
                                f"{seeds}:\n\n{md_table(table)}",
                      "Not in the paper (it compares no baselines).",
                      "Every follower on the same simulator, scenarios and seeds; the DNN rows are ours (v1: the "
                      "paper's recipe, v2: retrained to drive).", numbers)


RANDOM_WALK, COMPARISON = RandomWalk(), Comparison()
