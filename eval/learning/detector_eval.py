"""Offline evaluation of the stereo detector (``ftl evaluate --detector``).

On every frame of a split (every log, its targets from the logged poses):
in-view accuracy, precision and recall at the follower's threshold; on the
true positives, the range and bearing errors by range bin (median and 90th
percentile), beside what the simulated detector's noise model gives at the
same ranges (a Gaussian of standard deviation sigma has median |error|
0.674 sigma and 90th percentile 1.645 sigma); and the calibration of the
predicted standard deviations: the share of errors within 1 sigma (68.3%
for a calibrated Gaussian) and within 2 sigma (95.4%).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Callable

import numpy as np

from eval.figures import save_figure, subplots
from eval.learning.samples import DETECTOR, StreamedWindows, gather, load_samples
from eval.tables import markdown_table
from followers.vision.config import DetectorConfig
from vehicle_model.atomic import atomic_write_text
from vehicle_model.sensors import SensorParams

#: Range bins of the report, m.
RANGE_BINS_M = (0.5, 1.0, 2.0, 3.0, 4.0, 6.0, 8.0, 12.0)
#: The issue's targets.
TARGETS: dict[str, Any] = {"median_range_error_pct_1_4m": 8.0, "median_bearing_error_rad": 0.03,
                           "in_view_accuracy": 0.99, "within_1sigma": (0.62, 0.74)}
GAUSS_MEDIAN, GAUSS_P90 = 0.6745, 1.6449
BATCH = 128

RawDetector = Callable[[np.ndarray], np.ndarray]


def raw_outputs(raw: RawDetector, data: str | Path | list, input_hw: tuple[int, int], split: str = "test"
                ) -> tuple[np.ndarray, np.ndarray]:
    """``(outputs (N, 5), targets (N, 3))`` of every frame of a split."""
    samples = load_samples(data, DETECTOR, split, input_hw)
    streamed = None if samples.in_memory else StreamedWindows(samples, np.arange(len(samples)), 1)
    outputs = []
    for start in range(0, len(samples), BATCH):
        index = np.arange(start, min(start + BATCH, len(samples)))
        if streamed is None:
            frames = gather(samples, index, 1).numpy()
        else:  # one reader for the whole split: its files are opened once
            frames = np.stack([streamed[int(k)].numpy() for k in index])
        outputs.append(np.asarray(raw(frames), dtype=np.float64))
    return np.concatenate(outputs), samples.detection.astype(np.float64)


def _stats(values: np.ndarray) -> dict[str, float]:
    if len(values) == 0:
        return {"median": float("nan"), "p90": float("nan")}
    return {"median": float(np.median(values)), "p90": float(np.percentile(values, 90))}


def score(outputs: np.ndarray, targets: np.ndarray, threshold: float = 0.5,
          sensors: SensorParams | None = None) -> dict:
    """Every figure of the evaluation from the network's outputs and the targets."""
    sensors = sensors or SensorParams()
    p = 1.0 / (1.0 + np.exp(-outputs[:, 0]))
    said, seen = p >= threshold, targets[:, 0] > 0.5
    tp = said & seen
    true_range, pred_range = np.exp(targets[tp, 1]), np.exp(outputs[tp, 1])
    range_err = np.abs(pred_range - true_range)
    log_err = np.abs(outputs[tp, 1] - targets[tp, 1])
    bearing_err = np.abs(outputs[tp, 2] - targets[tp, 2])
    sigma_log, sigma_b = np.exp(outputs[tp, 3]), np.exp(outputs[tp, 4])
    bins = []
    for lo, hi in zip(RANGE_BINS_M[:-1], RANGE_BINS_M[1:]):
        inside = (true_range >= lo) & (true_range < hi)
        centre = 0.5 * (lo + hi)
        model_sigma = float(sensors.range_sigma_m(centre))
        model_b = sensors.noise_scale * sensors.bearing_noise_rad
        bins.append({
            "range_m": [lo, hi], "frames": int(inside.sum()),
            "range_error_m": _stats(range_err[inside]),
            "range_error_pct": _stats(100.0 * range_err[inside] / true_range[inside]),
            "bearing_error_rad": _stats(bearing_err[inside]),
            "within_1sigma_range": float((log_err[inside] <= sigma_log[inside]).mean()) if inside.any() else None,
            "within_1sigma_bearing": float((bearing_err[inside] <= sigma_b[inside]).mean()) if inside.any() else None,
            "simulated_detector": {"range_error_m": {"median": GAUSS_MEDIAN * model_sigma,
                                                     "p90": GAUSS_P90 * model_sigma},
                                   "range_error_pct": {"median": 100 * GAUSS_MEDIAN * model_sigma / centre,
                                                       "p90": 100 * GAUSS_P90 * model_sigma / centre},
                                   "bearing_error_rad": {"median": GAUSS_MEDIAN * model_b, "p90": GAUSS_P90 * model_b}},
        })
    near = (true_range >= 1.0) & (true_range <= 4.0)
    headline: dict[str, Any] = {
        "frames": int(len(targets)), "in_view_frames": int(seen.sum()), "true_positives": int(tp.sum()),
        "in_view_accuracy": float((said == seen).mean()),
        "precision": float(tp.sum() / max(said.sum(), 1)), "recall": float(tp.sum() / max(seen.sum(), 1)),
        "median_range_error_pct_1_4m": float(np.median(100.0 * range_err[near] / true_range[near])) if near.any()
        else float("nan"),
        "median_bearing_error_rad": float(np.median(bearing_err)) if len(bearing_err) else float("nan"),
        "within_1sigma": {"range": float((log_err <= sigma_log).mean()),
                          "bearing": float((bearing_err <= sigma_b).mean())},
        "within_2sigma": {"range": float((log_err <= 2 * sigma_log).mean()),
                          "bearing": float((bearing_err <= 2 * sigma_b).mean())},
        "threshold": threshold,
    }
    lo, hi = TARGETS["within_1sigma"]
    headline["meets"] = {
        "range": headline["median_range_error_pct_1_4m"] <= TARGETS["median_range_error_pct_1_4m"],
        "bearing": headline["median_bearing_error_rad"] <= TARGETS["median_bearing_error_rad"],
        "in_view": headline["in_view_accuracy"] >= TARGETS["in_view_accuracy"],
        "calibration": all(lo <= v <= hi for v in headline["within_1sigma"].values()),
    }
    return {"network": "detector", **headline, "targets": {k: list(v) if isinstance(v, tuple) else v
                                                          for k, v in TARGETS.items()}, "bins": bins}


def plot(result: dict, out: Path) -> list[Path]:
    """Range and bearing errors by range bin (ours and the simulated detector's), and the calibration."""
    bins = [b for b in result["bins"] if b["frames"]]
    labels = [f"{b['range_m'][0]:g}-{b['range_m'][1]:g}" for b in bins]
    x = np.arange(len(bins))
    files = []
    for key, unit, name in (("range_error_pct", "% of range", "range-error.png"),
                            ("bearing_error_rad", "rad", "bearing-error.png")):
        fig, ax = subplots(figsize=(7, 3.6))
        for stat, style in (("median", "-o"), ("p90", "--o")):
            ax.plot(x, [b[key][stat] for b in bins], style, color="C0", label=f"detector {stat}")
            ax.plot(x, [b["simulated_detector"][key][stat] for b in bins], style, color="C1",
                    label=f"simulated detector {stat}")
        ax.set_xticks(x, labels)
        ax.set_xlabel("true range, m")
        ax.set_ylabel(f"|error|, {unit}")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        fig.tight_layout()
        files.append(save_figure(fig, out / name))
    fig, ax = subplots(figsize=(7, 3.6))
    ax.bar(x - 0.2, [b["within_1sigma_range"] for b in bins], 0.4, label="range within 1 sigma")
    ax.bar(x + 0.2, [b["within_1sigma_bearing"] for b in bins], 0.4, label="bearing within 1 sigma")
    ax.axhspan(*TARGETS["within_1sigma"], color="0.85", zorder=0, label="target 62-74%")
    ax.axhline(0.683, color="k", lw=0.8)
    ax.set_xticks(x, labels)
    ax.set_xlabel("true range, m")
    ax.set_ylabel("share of errors")
    ax.set_ylim(0, 1)
    ax.legend(fontsize=8)
    fig.tight_layout()
    files.append(save_figure(fig, out / "calibration.png"))
    return files


def markdown(result: dict, title: str = "Detector evaluation") -> str:
    """The evaluation as a Markdown page: the headline figures in one paragraph, then the table by range.

    Model cards copy the table from it (``python -m tools.sync_docs``) and a
    test checks the paragraph's figures against it.
    """
    within1, within2 = result["within_1sigma"], result["within_2sigma"]
    headline = (f"{result['frames']:,} frames ({result['in_view_frames']:,} in view): in-view accuracy "
                f"**{100 * result['in_view_accuracy']:.2f}%**, precision {100 * result['precision']:.2f}%, recall "
                f"{100 * result['recall']:.2f}%; median range error at 1-4 m "
                f"**{result['median_range_error_pct_1_4m']:.1f}%**, median bearing error "
                f"**{result['median_bearing_error_rad']:.4f} rad**; within 1σ: range {100 * within1['range']:.1f}%, "
                f"bearing {100 * within1['bearing']:.1f}%; within 2σ: range {100 * within2['range']:.1f}%, "
                f"bearing {100 * within2['bearing']:.1f}%.")
    rows = [[f"{b['range_m'][0]:g}-{b['range_m'][1]:g}", str(b["frames"]),
             f"{b['range_error_pct']['median']:.1f}% / {b['range_error_pct']['p90']:.1f}%",
             f"{b['simulated_detector']['range_error_pct']['median']:.1f}% / "
             f"{b['simulated_detector']['range_error_pct']['p90']:.1f}%",
             f"{b['bearing_error_rad']['median']:.4f} / {b['bearing_error_rad']['p90']:.4f}",
             f"{b['simulated_detector']['bearing_error_rad']['median']:.4f} / "
             f"{b['simulated_detector']['bearing_error_rad']['p90']:.4f}",
             f"{100 * b['within_1sigma_range']:.0f}% / {100 * b['within_1sigma_bearing']:.0f}%"]
            for b in result["bins"] if b["frames"]]
    table = markdown_table([["true range [m]", "frames", "range error median / p90", "simulated detector median / p90",
                             "bearing error median / p90 [rad]", "simulated median / p90",
                             "within 1σ range / bearing"], *rows])
    return f"# {title}\n\n## Headline\n\n{headline}\n\n## By true range\n\n{table}\n"


def evaluate_detector(raw: RawDetector, config: DetectorConfig, data: str | Path | list, out: str | Path,
                      threshold: float = 0.5, split: str = "test") -> tuple[dict, list[Path]]:
    """Score a detector on a split; write ``detector-eval.json``, ``detector-eval.md`` and the plots into ``out``."""
    out = Path(out)
    outputs, targets = raw_outputs(raw, data, config.input_hw, split)
    result = score(outputs, targets, threshold)
    files = plot(result, out)
    files.append(atomic_write_text(out / "detector-eval.json", json.dumps(result, indent=2) + "\n"))
    files.append(atomic_write_text(out / "detector-eval.md", markdown(result)))
    return result, files
