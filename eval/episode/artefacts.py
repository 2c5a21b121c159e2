"""The files of one episode run on its own (``ftl run``): trajectory, plot and metrics, named after it."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from eval.episode.metrics import compute_metrics
from eval.episode.plots import plot_episode
from eval.episode.trajectory import Trajectory
from eval.tables import jsonable
from vehicle_model.atomic import atomic_write_text


@dataclass(frozen=True)
class EpisodeFiles:
    """What :func:`save_episode` wrote, and the metrics (NaN as None, ready for JSON)."""

    trajectory: Path
    plot: Path
    metrics_json: Path
    metrics: dict[str, Any]


def episode_stem(follower_id: str, scenario_id: str, seed: int) -> str:
    """File stem of an episode, e.g. ``expert-v1__vanish-v1__seed2``."""
    return f"{follower_id}__{scenario_id}__seed{seed}"


def save_episode(trajectory: Trajectory, out: str | Path) -> EpisodeFiles:
    """Write the trajectory (npz), its plot (PNG) and its metrics (JSON) into ``out``."""
    out = Path(out)
    stem = episode_stem(trajectory.follower_id, trajectory.scenario_id, trajectory.seed)
    metrics = jsonable(compute_metrics(trajectory))
    saved = trajectory.save(out / f"{stem}.npz")
    plot = plot_episode(trajectory, out / f"{stem}.png")
    metrics_json = atomic_write_text(out / f"{stem}.metrics.json", json.dumps(metrics, indent=2) + "\n")
    return EpisodeFiles(saved, plot, metrics_json, metrics)
