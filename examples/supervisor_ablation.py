"""The supervisor's departures in dnn-hierarchy-v2, switched off one at a time, on the validation walks.

Run: ``python examples/supervisor_ablation.py [--seeds 6]`` (about a minute on two cores).
Prints one Markdown row per supervisor: success, collisions per episode, gap error RMS and
the closest approach over the episodes (4 validation walks x seeds 100..).
"""

from __future__ import annotations

import argparse
import math

import numpy as np

import followers
from eval.episode.batch import run_batch
from eval.episode.metrics import compute_metrics
from eval.episode.scenarios import get_scenario
from eval.learning.dagger import VALIDATION

CASES = {
    "v2 (brake bypass + hold)": {},
    "brake bypass, no hold": {"supervisor": {"brake_below_rc": 2.0, "hold_after_brake_s": None}},
    "the paper's (10-frame average, no hold)": {"supervisor": {"brake_below_rc": None, "hold_after_brake_s": None}},
}


def main() -> None:
    """Print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=6)
    args = parser.parse_args()
    jobs = [(get_scenario(path), seed) for path in VALIDATION for seed in range(100, 100 + args.seeds)]
    print("| supervisor | success | collisions / episode | gap error RMS | closest |\n|---|---:|---:|---:|---:|")
    for name, overrides in CASES.items():
        metrics = [compute_metrics(t) for t in run_batch(lambda o=overrides: followers.make(
            "dnn-hierarchy-v2", threads=2, **o), jobs, batch_size=len(jobs))]
        gaps = [m["distance_error_rms_m"] for m in metrics if math.isfinite(m["distance_error_rms_m"])]
        print(f"| {name} | {100 * np.mean([m['success'] for m in metrics]):.0f}% | "
              f"{np.mean([m['collisions'] for m in metrics]):.2f} | {np.mean(gaps):.2f} m | "
              f"{np.nanmin([m['min_distance_m'] for m in metrics]):.2f} m |", flush=True)


if __name__ == "__main__":
    main()
