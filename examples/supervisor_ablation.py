"""The supervisor's departures in dnn-hierarchy-v2, switched off one at a time, on the validation walks.

Run: ``python examples/supervisor_ablation.py --out docs/dnn-v2/supervisor-ablation.md``
(48 episodes per supervisor by default, about four minutes on two cores).  Writes (and
prints) one Markdown row per supervisor: success, collisions per episode, gap error RMS
(each with the half-width of its 95% interval, as the sweep report gives them) and the
closest approach over the episodes (4 validation walks x seeds 100..).  The validation
walks are not in the demo or the held-out set.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import followers
from eval.episode.batch import run_batch
from eval.episode.metrics import compute_metrics
from eval.episode.scenarios import get_scenario
from eval.learning.dagger import VALIDATION
from eval.sweep.report import mean_ci
from vehicle_model.atomic import atomic_write_text

CASES = {
    "v2 (brake bypass + hold)": {},
    "brake bypass, no hold": {"supervisor": {"brake_below_rc": 2.0, "hold_after_brake_s": None}},
    "the paper's (10-frame average, no hold)": {"supervisor": {"brake_below_rc": None, "hold_after_brake_s": None}},
}


def interval(values: list[float], scale: float = 1.0, digits: int = 2, unit: str = "") -> str:
    """``mean ± half-width`` of the 95% interval, times ``scale``."""
    mean, half = mean_ci(values)
    return f"{scale * mean:.{digits}f} ± {scale * half:.{digits}f}{unit}"


def main() -> None:
    """Run every supervisor on the same episodes and write the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=12, help="seeds per walk, from 100 (default 12)")
    parser.add_argument("--out", type=Path, default=None, help="also write the table to this Markdown file")
    args = parser.parse_args()
    jobs = [(get_scenario(path), seed) for path in VALIDATION for seed in range(100, 100 + args.seeds)]
    lines = [f"## Supervisor ablation ({len(VALIDATION)} validation walks x seeds 100-{99 + args.seeds}, "
             f"{len(jobs)} episodes each)", "",
             "| supervisor | episodes | success | collisions / episode | gap error RMS | closest |",
             "|---|---:|---:|---:|---:|---:|"]
    print("\n".join(lines), flush=True)
    for name, overrides in CASES.items():
        metrics = [compute_metrics(t) for t in run_batch(lambda o=overrides: followers.make(
            "dnn-hierarchy-v2", threads=2, **o), jobs, batch_size=len(jobs))]
        gaps = [m["distance_error_rms_m"] for m in metrics if math.isfinite(m["distance_error_rms_m"])]
        closest = min(m["min_distance_m"] for m in metrics)
        row = (f"| {name} | {len(metrics)} | {interval([float(m['success']) for m in metrics], 100, 0, '%')} | "
               f"{interval([float(m['collisions']) for m in metrics], digits=3)} | {interval(gaps, unit=' m')} | "
               f"{closest:.2f} m |")
        lines.append(row)
        print(row, flush=True)
    if args.out:
        atomic_write_text(args.out, "# dnn-hierarchy-v2: the supervisor's departures, switched off one at a time\n\n"
                          "Written by `python examples/supervisor_ablation.py --out " + str(args.out) + "`.\n\n"
                          + "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
