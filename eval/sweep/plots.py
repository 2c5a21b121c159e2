"""The plots of a sweep's report, read from its results rows and saved trajectories.

Per scenario the top-down paths of every follower and their distance to the
pedestrian over time (first seed, first grid point); box plots per metric;
the success-rate heat map; the DNN follower's mode timeline; the compute
time per step (log scale); and ``episode.gif``, one episode top-down beside
the camera frames re-rendered from the recorded states.
"""

from __future__ import annotations

import math
from collections import defaultdict
from pathlib import Path
from typing import Any, Callable

import numpy as np
from PIL import Image, ImageDraw

from eval.episode.metrics import gap_m
from eval.episode.plots import draw_clutter
from eval.episode.trajectory import Trajectory
from eval.figures import line_style, save_figure, shade, subplots
from eval.sweep.execution import TRAJECTORIES_DIR

KEY_METRICS = {"distance_error_rms_m": ("gap error RMS [m]", "low"), "min_distance_m": ("min distance [m]", "high"),
               "in_view_fraction": ("in view", "high"), "collisions": ("collisions", "low"),
               "steering_rate_rms": ("steering rate RMS [RC/s]", "low"),
               "compute_ms_p50": ("compute p50 [ms]", "low")}
MODE_COLOURS = {"track": None, "rn-search": "tab:orange", "sweep": "tab:purple", "stop": "tab:red",
                "forecast": "tab:orange", "search": "tab:purple"}


def load_cell_trajectory(out: Path, row: dict) -> Trajectory | None:
    """The saved trajectory of a result row, or None when the sweep kept none."""
    path = out / TRAJECTORIES_DIR / f"{row['cell_id']}.npz"
    return Trajectory.load(path) if path.exists() else None


def first_of_each(rows: list[dict], key: Callable[[dict], Any]) -> dict:
    """The first row (lowest seed, then condition values) of each group ``key(row)``."""
    chosen: dict = {}
    for r in sorted(rows, key=lambda r: (r["seed"], sorted((k, v) for k, v in r.items() if k.startswith("cond_")))):
        chosen.setdefault(key(r), r)
    return chosen


def scenario_name(scenario: str) -> str:
    """How the report names a scenario: its id, or a scenario file's name (the folders it was run from left out)."""
    return Path(scenario).name if scenario.endswith((".yaml", ".yml")) else scenario


def plot_scenario(out: Path, scenario: str, rows: list[dict], path: Path) -> Path:
    """Top-down paths of every follower on one scenario and seed, and their distance over time."""
    fig, (top, dist) = subplots(1, 2, figsize=(13, 5.2), gridspec_kw={"width_ratios": [1.1, 1]})
    drawn_pedestrian = False
    for i, row in enumerate(sorted(rows, key=lambda r: r["label"])):
        traj = load_cell_trajectory(out, row)
        if traj is None:
            continue
        style = line_style(i)
        present = traj.ped_present
        if not drawn_pedestrian:
            top.plot(traj.ped_x[present], traj.ped_y[present], color="k", lw=2.0, alpha=0.35, label="pedestrian")
            dist.axhline(traj.target_gap_m, color="k", ls="--", lw=1, label=f"target gap {traj.target_gap_m:g} m")
            draw_clutter(top, traj.clutter)
            drawn_pedestrian = True
        top.plot(traj.vehicle_x, traj.vehicle_y, lw=1.2, label=row["label"], **style)
        dist.plot(traj.t_s, np.where(present, gap_m(traj), np.nan), lw=1.0, label=row["label"], **style)
    top.set_aspect("equal", adjustable="datalim")
    top.set(xlabel="x east [m]", ylabel="y north [m]", title=f"{scenario_name(scenario)}, seed {rows[0]['seed']}")
    dist.set(xlabel="time [s]", ylabel="camera-pedestrian distance [m]", title="distance to the pedestrian")
    for ax in (top, dist):
        ax.grid(alpha=0.3)
    top.legend(fontsize=7, loc="best")
    fig.tight_layout()
    return save_figure(fig, path)


def plot_boxes(rows: list[dict], path: Path) -> Path:
    """One box plot per key metric, one box per follower."""
    ok = [r for r in rows if r["status"] == "ok"]
    labels = sorted({r["label"] for r in ok})
    fig, axes = subplots(2, 3, figsize=(14, 7))
    for ax, (metric, (title, _)) in zip(axes.ravel(), KEY_METRICS.items()):
        data = [[r[metric] for r in ok if r["label"] == label and math.isfinite(r[metric])] for label in labels]
        ax.boxplot(data, tick_labels=labels, showfliers=True)
        ax.set_title(title, fontsize=9)
        ax.tick_params(axis="x", labelrotation=35, labelsize=7)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return save_figure(fig, path)


def plot_success_heatmap(rows: list[dict], path: Path, column: Callable[[dict], str] = lambda r: r["scenario"],
                         labels: list[str] | None = None) -> Path:
    """Success rate per follower (rows, in ``labels``' order or sorted) and scenario (or ``column(row)``)."""
    ok = [r for r in rows if r["status"] == "ok"]
    labels = labels or sorted({r["label"] for r in ok})
    scenarios = sorted({column(r) for r in ok})
    rate = np.full((len(labels), len(scenarios)), np.nan)
    for i, label in enumerate(labels):
        for j, scenario in enumerate(scenarios):
            s = [r["success"] for r in ok if r["label"] == label and column(r) == scenario]
            if s:
                rate[i, j] = np.mean(s)
    fig, ax = subplots(figsize=(1.0 + 0.75 * len(scenarios), 1.2 + 0.45 * len(labels)))
    ax.imshow(rate, vmin=0, vmax=1, cmap="RdYlGn", aspect="auto")
    for (i, j), v in np.ndenumerate(rate):
        ax.text(j, i, "" if np.isnan(v) else f"{100 * v:.0f}", ha="center", va="center", fontsize=7)
    ax.set_xticks(range(len(scenarios)), [s.removesuffix("-v1") for s in scenarios], rotation=45, ha="right",
                  fontsize=7)
    ax.set_yticks(range(len(labels)), labels, fontsize=8)
    ax.set_title("success rate [%]", fontsize=9)
    fig.tight_layout()
    return save_figure(fig, path)


def plot_mode_timelines(out: Path, rows: list[dict], path: Path) -> Path | None:
    """Distance over time with the DNN follower's modes shaded, one panel per scenario (first seed)."""
    dnn = [r for r in rows if r["status"] == "ok" and r["follower"].startswith("dnn-")]
    if not dnn:
        return None
    chosen = first_of_each(dnn, lambda r: (r["label"], r["scenario"]))
    fig, axes = subplots(len(chosen), 1, figsize=(11, 1.5 * len(chosen) + 0.8), squeeze=False, sharex=True)
    for ax, ((label, scenario), row) in zip(axes[:, 0], sorted(chosen.items())):
        traj = load_cell_trajectory(out, row)
        if traj is None:
            continue
        modes = np.array(traj.modes)[traj.columns["mode"]]
        for mode, colour in MODE_COLOURS.items():
            if colour and mode in traj.modes:
                shade(ax, traj.t_s, modes == mode, colour, mode)
        ax.plot(traj.t_s, np.where(traj.ped_present, gap_m(traj), np.nan), color="tab:blue", lw=1)
        ax.axhline(traj.target_gap_m, color="k", ls="--", lw=0.8)
        ax.set_ylabel("gap [m]", fontsize=7)
        ax.set_title(f"{label} on {scenario} (seed {row['seed']}); unshaded = track (MCN sees, RN drives)",
                     fontsize=8)
        ax.legend(fontsize=6, loc="upper right")
    axes[-1, 0].set_xlabel("time [s]")
    fig.tight_layout()
    return save_figure(fig, path)


def plot_compute(out: Path, rows: list[dict], path: Path) -> Path:
    """Per-step compute time of every follower over its saved episodes (log scale), with the 15 Hz period."""
    per: dict[str, list[np.ndarray]] = defaultdict(list)
    for row in rows:
        if row["status"] == "ok":
            traj = load_cell_trajectory(out, row)
            if traj is not None:
                per[row["label"]].append(traj.columns["compute_s"] * 1e3)
    labels = sorted(per)
    fig, ax = subplots(figsize=(1.5 + 1.1 * len(labels), 4.2))
    ax.boxplot([np.concatenate(per[label]) for label in labels], tick_labels=labels, showfliers=False,
               whis=(1, 99))
    ax.axhline(1e3 / 15, color="tab:red", ls="--", lw=1, label="15 Hz period")
    ax.set_yscale("log")
    ax.set_ylabel("compute per step [ms] (whiskers p1-p99)")
    ax.tick_params(axis="x", labelrotation=35, labelsize=7)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    return save_figure(fig, path)


def _walked(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Distance walked up to each step, m (along axis 0; the gait of a re-rendered figure)."""
    return np.cumsum(np.hypot(np.diff(x, axis=0, prepend=x[:1]), np.diff(y, axis=0, prepend=y[:1])), axis=0)


def episode_gif(out: Path, row: dict, path: Path, max_frames: int = 90, scale: int = 1) -> Path | None:
    """Top-down view beside the camera frames (re-rendered from the recorded states) of one sweep cell."""
    from eval.sweep.execution import cell_scenario

    traj = load_cell_trajectory(out, row)
    if traj is None:
        return None
    scenario = cell_scenario({"scenario": row["scenario"], "scenario_text": None, "conditions": {}}) \
        if row["scenario_source"] == "built-in" else None
    return trajectory_gif(traj, scenario, path, max_frames, scale)


def trajectory_gif(traj: Trajectory, scenario: Any, path: Path, max_frames: int = 90, scale: int = 1) -> Path:
    """Top-down view beside the camera frames of an episode, re-rendered from its recorded states.

    ``scenario`` gives the scene to render (None: the top-down view only).
    """
    from vehicle_model.pedestrian import PedestrianState
    from vehicle_model.render import FrameSpec, stereo_pair

    renderer = scenario.renderer(None, traj.config) if scenario is not None else None
    n = len(traj)
    stride = max(1, int(math.ceil(n / max_frames)))
    picks = list(range(0, n, stride))
    walked = _walked(traj.ped_x, traj.ped_y)
    others = traj.others
    others_walked = _walked(others["x"], others["y"])
    frames = None
    if renderer is not None:
        haze = traj.config.sensors.haze_extinction_per_m
        specs = [FrameSpec(traj.vehicle_x[k], traj.vehicle_y[k], traj.vehicle_yaw[k],
                           PedestrianState(traj.ped_x[k], traj.ped_y[k], traj.ped_heading[k], traj.ped_speed[k],
                                           bool(traj.ped_present[k]), walked[k]), traj.pedestrian_id, haze, seed=k,
                           others=tuple((PedestrianState(others["x"][k, j], others["y"][k, j], others["heading"][k, j],
                                                         others["speed"][k, j], bool(others["present"][k, j]),
                                                         others_walked[k, j]), person)
                                        for j, person in enumerate(traj.other_ids)))
                 for k in picks]
        frames = renderer.render(specs)
    size = 160
    xs = np.concatenate([traj.vehicle_x, traj.ped_x[traj.ped_present]])
    ys = np.concatenate([traj.vehicle_y, traj.ped_y[traj.ped_present]])
    cx, cy = (xs.max() + xs.min()) / 2, (ys.max() + ys.min()) / 2
    span = max(xs.max() - xs.min(), ys.max() - ys.min(), 4.0) * 1.15
    to_px = lambda x, y: ((x - cx) / span * size + size / 2, size / 2 - (y - cy) / span * size)  # noqa: E731
    modes = np.array(traj.modes)[traj.columns["mode"]]
    images = []
    for i, k in enumerate(picks):
        top = Image.new("RGB", (size, size), (250, 250, 250))
        draw = ImageDraw.Draw(top)
        ped = [to_px(x, y) for x, y in zip(traj.ped_x[:k + 1][traj.ped_present[:k + 1]],
                                            traj.ped_y[:k + 1][traj.ped_present[:k + 1]])]
        car = [to_px(x, y) for x, y in zip(traj.vehicle_x[:k + 1], traj.vehicle_y[:k + 1])]
        if len(ped) > 1:
            draw.line(ped, fill=(230, 140, 40), width=2)
        if len(car) > 1:
            draw.line(car, fill=(40, 100, 220), width=2)
        px, py = car[-1]
        draw.ellipse([px - 4, py - 4, px + 4, py + 4], fill=(40, 100, 220))
        hx, hy = to_px(traj.vehicle_x[k] + 0.8 * math.cos(traj.vehicle_yaw[k]),
                       traj.vehicle_y[k] + 0.8 * math.sin(traj.vehicle_yaw[k]))
        draw.line([(px, py), (hx, hy)], fill=(40, 100, 220), width=2)
        for j in range(len(traj.other_ids)):  # everyone else: grey dots
            if others["present"][k, j]:
                ox, oy = to_px(others["x"][k, j], others["y"][k, j])
                draw.ellipse([ox - 3, oy - 3, ox + 3, oy + 3], fill=(120, 120, 120))
        if traj.ped_present[k]:  # the leader, ringed
            qx, qy = to_px(traj.ped_x[k], traj.ped_y[k])
            draw.ellipse([qx - 4, qy - 4, qx + 4, qy + 4], fill=(230, 140, 40), outline=(0, 0, 0))
        draw.text((4, 4), f"t={traj.t_s[k]:.1f}s {modes[k]}", fill=(0, 0, 0))
        if frames is not None:
            pair = Image.fromarray(stereo_pair(frames[i]))
            pair = pair.resize((pair.width * scale, pair.height * scale), Image.Resampling.NEAREST)
            canvas = Image.new("RGB", (size + pair.width + 6, max(size, pair.height)), (255, 255, 255))
            canvas.paste(top, (0, 0))
            canvas.paste(pair, (size + 6, (canvas.height - pair.height) // 2))
        else:
            canvas = top
        images.append(canvas)
    path.parent.mkdir(parents=True, exist_ok=True)
    images[0].save(path, save_all=True, append_images=images[1:], duration=int(1000 * traj.dt_s * stride), loop=0)
    return path
