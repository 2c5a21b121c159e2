"""Offline evaluation of trained networks on the held-out split (``ftl evaluate``).

- MCN: the confusion matrix (rows: true class, columns: predicted class),
  normalised for precision (each column sums to 1, the paper's figure), and
  the accuracy over every held-out frame, hazy ones included.
- RN: RMSE of steering and of throttle in % of their ranges (200 and 100 RC
  units) on every held-out lap, grouped by pedestrian x direction (the
  paper's four panels), and predicted vs. recorded commands over each lap.
  A lap's first ``sequence_frames - 1`` frames start no full window and are
  not scored.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Callable

import numpy as np

from eval.figures import save_figure, subplots
from eval.learning.drive_log import read_drive_log
from eval.learning.samples import LogSamples, gather, load_samples
from followers.dnn.labels import denormalise
from followers.dnn.leader_gate import LeaderGateSettings
from followers.dnn.nets import ClassifierNet, RegressionNet, load_mcn, load_rn
from followers.dnn.shipped import shipped
from followers.netfiles import load_network
from vehicle_model.actuators import THROTTLE_RANGE_RC
from vehicle_model.atomic import atomic_write_text
from vehicle_model.errors import ConfigError
from vehicle_model.extras import optional_imports

with optional_imports(__name__):
    import torch


RN_TARGET_PCT, MCN_TARGET_ACCURACY = 20.0, 0.99
BATCH = 64


def mcn_predictions(net: ClassifierNet, samples: LogSamples) -> np.ndarray:
    """Predicted class of every frame."""
    preds = []
    with torch.inference_mode():
        for start in range(0, len(samples), BATCH):
            index = np.arange(start, min(start + BATCH, len(samples)))
            preds.append(net(gather(samples, index, 1)).argmax(dim=-1).numpy())
    return np.concatenate(preds)


def confusion(true: np.ndarray, predicted: np.ndarray, classes: int) -> np.ndarray:
    """Counts ``(classes, classes)``: row = true class, column = predicted class."""
    matrix = np.zeros((classes, classes), np.int64)
    np.add.at(matrix, (true, predicted), 1)
    return matrix


def precision_normalised(matrix: np.ndarray) -> np.ndarray:
    """Each column divided by its sum (NaN for a class never predicted)."""
    sums = matrix.sum(axis=0, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(sums > 0, matrix / np.maximum(sums, 1), np.nan)


def evaluate_mcn(net: ClassifierNet, data: str | Path) -> dict:
    """Confusion matrix, its precision-normalised form and the accuracy on the classifier test split."""
    samples = load_samples(data, "classifier", "test", net.config.input_hw)
    predicted = mcn_predictions(net, samples)
    matrix = confusion(samples.visible, predicted, net.config.classes)
    per_log = []
    for entry, a, b in zip(samples.entries, samples.offsets[:-1], samples.offsets[1:]):
        per_log.append({"file": entry["file"], "haze_per_m": entry["haze_per_m"],
                        "accuracy": float((predicted[a:b] == samples.visible[a:b]).mean())})
    return {"network": "mcn", "frames": len(samples), "confusion": matrix.tolist(),
            "precision_normalised": precision_normalised(matrix).tolist(),
            "accuracy": float(np.trace(matrix) / matrix.sum()), "per_log": per_log,
            "target_accuracy": MCN_TARGET_ACCURACY, "walking": walking_accuracy(net, data)}


def walking_accuracy(net: ClassifierNet, data: str | Path, edge_share: float = 0.6) -> dict:
    """The MCN on the held-out laps: a walking pedestrian, overall and near the edge of the view.

    The classifier set shows standing pedestrians only; these frames show
    one walking.  Edge frames have the pedestrian visible at a camera
    bearing beyond ``edge_share`` of the half field of view (bearings from
    the logged poses through the log's camera).
    """
    samples = load_samples(data, "regression", "test", net.config.input_hw)
    predicted = mcn_predictions(net, samples)
    correct = predicted == samples.visible
    edge = []
    for path in samples.paths:
        log = read_drive_log(path, frames=False)
        car, ped = log.series["vehicle_pose"], log.series["pedestrian_pose"]
        fwd, left = log.camera.relative(car[:, 0], car[:, 1], car[:, 2], ped[:, 0], ped[:, 1])
        _, bearing = log.camera.range_bearing(fwd, left)
        edge.append(log.pedestrian_visible & (np.abs(bearing) >= edge_share * log.camera.hfov_rad / 2))
    at_edge = np.concatenate(edge)
    return {"frames": len(samples), "accuracy": float(correct.mean()), "edge_frames": int(at_edge.sum()),
            "edge_accuracy": float(correct[at_edge].mean()) if at_edge.any() else float("nan"),
            "edge_share_of_half_fov": edge_share}


def rn_predictions(net: RegressionNet, samples: LogSamples) -> tuple[np.ndarray, np.ndarray]:
    """Window ends scored and the RN's normalised outputs there ``(n, 2)``."""
    ends = samples.window_ends(net.config.sequence_frames)
    outputs = []
    with torch.inference_mode():
        for start in range(0, len(ends), BATCH):
            chunk = ends[start:start + BATCH]
            outputs.append(net(gather(samples, chunk, net.config.sequence_frames)).numpy())
    return ends, np.concatenate(outputs)


def rmse_pct(predicted_rc: np.ndarray, recorded_rc: np.ndarray, span_rc: float) -> float:
    """Root-mean-square error in % of the command's range."""
    return float(100.0 * np.sqrt(np.mean((predicted_rc - recorded_rc) ** 2)) / span_rc)


def evaluate_rn(net: RegressionNet, data: str | Path, leader_gate: Any = None) -> dict:
    """Steering and throttle RMSE (% of range) per held-out lap and per pedestrian x direction.

    ``leader_gate`` (:class:`followers.dnn.leader_gate.LeaderGateSettings`): the frames masked as an RN
    trained behind the gate sees them.
    """
    samples = load_samples(data, "regression", "test", net.config.input_hw, leader_gate=leader_gate)
    ends, outputs = rn_predictions(net, samples)
    pred_steer, pred_throttle = denormalise(outputs)
    pred_throttle = np.clip(pred_throttle, *THROTTLE_RANGE_RC)  # what reaches the car (signed-brake RNs ask < 0)
    true_steer, true_throttle = denormalise(samples.targets[ends])
    laps: list[dict] = []
    groups: dict[str, list[int]] = {}
    for k, entry in enumerate(samples.entries):
        mask = (ends >= samples.offsets[k]) & (ends < samples.offsets[k + 1])
        lap = {"file": entry["file"], "pedestrian": entry["pedestrian"], "direction": entry["direction"],
               "clock": entry["clock"], "frames": int(mask.sum()),
               "steering_rmse_pct": rmse_pct(pred_steer[mask], true_steer[mask], 200.0),
               "throttle_rmse_pct": rmse_pct(pred_throttle[mask], true_throttle[mask], 100.0),
               "series": {"predicted_steering": pred_steer[mask].tolist(),
                          "recorded_steering": true_steer[mask].tolist(),
                          "predicted_throttle": pred_throttle[mask].tolist(),
                          "recorded_throttle": true_throttle[mask].tolist()}}
        laps.append(lap)
        groups.setdefault(f"{entry['pedestrian']} {entry['direction']}", []).append(mask)
    panels = {}
    for name, masks in groups.items():
        mask = np.any(masks, axis=0)
        panels[name] = {"steering_rmse_pct": rmse_pct(pred_steer[mask], true_steer[mask], 200.0),
                        "throttle_rmse_pct": rmse_pct(pred_throttle[mask], true_throttle[mask], 100.0)}
    worst = max(max(lap["steering_rmse_pct"], lap["throttle_rmse_pct"]) for lap in laps)
    return {"network": "rn", "frames": int(len(ends)), "laps": laps, "panels": panels,
            "worst_lap_rmse_pct": worst, "target_rmse_pct": RN_TARGET_PCT}


def draw_confusion(ax: Any, normalised: np.ndarray, counts: np.ndarray | None = None,
                   fontsize: float | None = None) -> None:
    """A precision-normalised confusion matrix as a heat map on ``ax`` (with the counts, when given)."""
    names = ["not in view", "in view"] + [f"class {i}" for i in range(2, len(normalised))]
    ax.imshow(np.nan_to_num(normalised), vmin=0, vmax=1, cmap="Blues")
    for (i, j), value in np.ndenumerate(normalised):
        text = "n/a" if np.isnan(value) else f"{value:.3f}"
        if counts is not None:
            text += f"\n({counts[i, j]})"
        ax.text(j, i, text, ha="center", va="center", fontsize=fontsize, color="white" if value > 0.5 else "black")
    ax.set_xticks(range(len(normalised)), names[:len(normalised)])
    ax.set_yticks(range(len(normalised)), names[:len(normalised)])
    ax.set_xlabel("predicted")
    ax.set_ylabel("true")


def plot_confusion(result: dict, path: str | Path) -> Path:
    """The precision-normalised confusion matrix as a heat map."""
    fig, ax = subplots(figsize=(4.2, 3.6))
    draw_confusion(ax, np.array(result["precision_normalised"], dtype=float))
    ax.set_title(f"MCN, precision-normalised (accuracy {100 * result['accuracy']:.2f}%)", fontsize=9)
    fig.tight_layout()
    return save_figure(fig, path)


def plot_rn_laps(result: dict, path: str | Path) -> Path:
    """Predicted vs. recorded steering and throttle over every held-out lap, one row per lap."""
    laps = result["laps"]
    fig, axes = subplots(len(laps), 2, figsize=(10, 1.6 * len(laps) + 0.6), squeeze=False, sharex="row")
    for row, lap in zip(axes, laps):
        series = lap["series"]
        for ax, name in ((row[0], "steering"), (row[1], "throttle")):
            ax.plot(series[f"recorded_{name}"], color="0.3", lw=1.0, label="recorded")
            ax.plot(series[f"predicted_{name}"], color="tab:red", lw=1.0, label="RN")
            ax.set_title(f"{lap['file']}: {name} RMSE {lap[f'{name}_rmse_pct']:.1f}% of range", fontsize=8)
            ax.tick_params(labelsize=7)
    axes[0][0].legend(fontsize=7)
    axes[-1][0].set_xlabel("frame")
    axes[-1][1].set_xlabel("frame")
    fig.tight_layout()
    return save_figure(fig, path)


def summary_of(result: dict) -> dict:
    """An evaluation result without the per-frame series of its laps (what its JSON file holds)."""
    if "laps" not in result:
        return dict(result)
    return {**result, "laps": [{k: v for k, v in lap.items() if k != "series"} for lap in result["laps"]]}


def write_evaluation(result: dict, out: str | Path) -> list[Path]:
    """``evaluation-<network>.json`` (series dropped) and the network's plot."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = [atomic_write_text(out / f"evaluation-{result['network']}.json",
                               json.dumps(summary_of(result), indent=2) + "\n")]
    if result["network"] == "mcn":
        paths.append(plot_confusion(result, out / "mcn-confusion.png"))
    else:
        paths.append(plot_rn_laps(result, out / "rn-test-laps.png"))
    return paths


def evaluate_networks(data: str | Path, out: str | Path, mcn: str | Path | None = None,
                      rn: str | Path | None = None, use_shipped: bool = False,
                      release: str = "v1", on_step: Callable[[int, int, str], None] | None = None
                      ) -> list[tuple[dict, list[Path]]]:
    """Evaluate the MCN and/or the RN on the held-out split of ``data`` and write each one's files.

    Parameters
    ----------
    data
        Folder written by the recorder (logs and manifest).
    out
        Folder for the JSON and the plots.
    mcn, rn
        Network files; a network not given is skipped, or taken from the
        shipped ones when ``use_shipped``.
    use_shipped
        Evaluate the shipped compact networks for those not given.  An RN whose file says it trained
        behind the leader gate (``ftl train rn --leader-gate``) is evaluated on the gated frames.
    release
        Which shipped networks (:data:`followers.dnn.shipped.RELEASES`).
    on_step
        Called as ``on_step(done, total, what)`` before each network and after the files (progress).

    Returns
    -------
    list
        ``(result, files)`` per network evaluated, MCN first.

    Raises
    ------
    ConfigError
        If there is nothing to evaluate.
    """
    if mcn is None and rn is None and not use_shipped:
        raise ConfigError("nothing to evaluate: give an MCN and/or an RN network file, or use the shipped ones")
    steps = [name for name, wanted in (("MCN", mcn is not None or use_shipped), ("RN", rn is not None or use_shipped))
             if wanted]

    def step(done: int, what: str) -> None:
        if on_step is not None:
            on_step(done, len(steps) + 1, what)
    results = []
    for done, name in enumerate(steps):
        step(done, f"evaluating the {name}")
        if name == "MCN":
            results.append(evaluate_mcn(load_mcn(mcn or shipped("mcn", release=release)), data))
        else:
            path = rn or shipped("rn", release=release)
            _, meta = load_network(path, "rn")
            gate = LeaderGateSettings() if meta.get("leader_gate") else None  # trained behind the gate: seen so
            results.append(evaluate_rn(load_rn(path), data, gate))
    step(len(steps), "writing the plots")
    written = [(result, write_evaluation(result, out)) for result in results]
    step(len(steps) + 1, "done")
    return written
