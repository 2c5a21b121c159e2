"""The plot of one saved episode: top-down paths, distance and commands."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from matplotlib.patches import Circle, Polygon

from eval.episode.metrics import gap_m, in_view
from eval.episode.trajectory import Trajectory
from eval.figures import save_figure, shade, subplots
from vehicle_model.backend import NUMPY
from vehicle_model.scene import Clutter


def draw_clutter(ax: Any, clutter: Sequence[Clutter]) -> None:
    """The scene's static objects seen from above, in their own colours: poles as discs, cones, walls as lines."""
    for c in clutter:
        colour = tuple(v / 255.0 for v in c.rgb)
        if c.kind == "wall":
            ax.plot([c.x, c.x1], [c.y, c.y1], color=colour, lw=3, solid_capstyle="butt")
        elif c.kind == "cone":
            ax.plot(c.x, c.y, "^", color=colour, ms=7, mec="k", mew=0.5)
        else:
            ax.add_patch(Circle((c.x, c.y), max(c.radius_m, 0.15), color=colour, ec="k", lw=0.5))
    kinds = sorted({c.kind for c in clutter})
    if kinds:  # one legend entry for all of them
        ax.plot([], [], "s", color="0.6", label="clutter (" + ", ".join(kinds) + ")")


def draw_others(ax: Any, traj: Trajectory) -> None:
    """Everyone but the leader seen from above: each path dashed in grey, its start a dot, its name at the start."""
    others = traj.others
    for j, person in enumerate(traj.other_ids):
        shown = others["present"][:, j]
        if not shown.any():
            continue
        x, y = others["x"][shown, j], others["y"][shown, j]
        ax.plot(x, y, ls="--", color="0.45", lw=1.0, label="others" if j == 0 else None)
        ax.plot(x[0], y[0], "o", color="0.45", ms=4)
        ax.annotate(person, (x[0], y[0]), xytext=(3, 3), textcoords="offset points", fontsize=7, color="0.3")


def draw_interventions(ax: Any, traj: Trajectory) -> None:
    """Where a safety filter under the follower cut the throttle (amber) or braked (red), on the car's path."""
    if not traj.safety:
        return
    action = np.asarray(traj.safety["action"])
    for level, colour, label in ((1, "orange", "safety: throttle cut"), (2, "red", "safety: brake")):
        at = action == level
        if at.any():
            ax.plot(traj.vehicle_x[at], traj.vehicle_y[at], "x", color=colour, ms=5, mew=1.2, label=label)


def plot_episode(traj: Trajectory, path: str | Path, *, wedge_every_s: float = 3.0,
                 wedge_length_m: float = 2.5) -> Path:
    """Top-down paths with field-of-view wedges and the scene's clutter, and the distance over time.

    Parameters
    ----------
    traj
        The episode.
    path
        PNG file to write.
    wedge_every_s
        Time between drawn field-of-view wedges, s.
    wedge_length_m
        Drawn length of a wedge, m.
    """
    cam = traj.config.sensors.camera
    fig, (top, dist) = subplots(1, 2, figsize=(13, 5.5), gridspec_kw={"width_ratios": [1.1, 1]})
    present = traj.ped_present
    top.plot(traj.ped_x[present], traj.ped_y[present], color="tab:orange", lw=1.5,
             label="leader" if traj.other_ids else "pedestrian")
    draw_others(top, traj)
    top.plot(traj.vehicle_x, traj.vehicle_y, color="tab:blue", lw=1.5, label="vehicle")
    top.plot(traj.vehicle_x[0], traj.vehicle_y[0], "s", color="tab:blue", ms=6)
    draw_interventions(top, traj)
    if present.any():
        first = np.flatnonzero(present)[0]
        top.plot(traj.ped_x[first], traj.ped_y[first], "o", color="tab:orange", ms=6)
    stride = max(1, int(round(wedge_every_s / traj.dt_s)))
    half = cam.hfov_rad / 2
    mx, my = cam.mount_position(traj.vehicle_x, traj.vehicle_y, traj.vehicle_yaw, NUMPY)
    for k in range(0, len(traj), stride):
        yaw = traj.vehicle_yaw[k]
        corners = [(mx[k], my[k])] + [(mx[k] + wedge_length_m * math.cos(yaw + a),
                                       my[k] + wedge_length_m * math.sin(yaw + a)) for a in (-half, half)]
        top.add_patch(Polygon(corners, closed=True, color="tab:blue", alpha=0.08, lw=0))
        if present[k]:
            top.plot([mx[k], traj.ped_x[k]], [my[k], traj.ped_y[k]], color="grey", lw=0.5, alpha=0.6)
    draw_clutter(top, traj.clutter)
    top.set_aspect("equal", adjustable="datalim")
    top.set_xlabel("x east [m]")
    top.set_ylabel("y north [m]")
    top.set_title(f"{traj.follower_id} on {traj.scenario_id}, seed {traj.seed}")
    top.legend(loc="best", fontsize=8)
    top.grid(alpha=0.3)

    t = traj.t_s
    gap = np.where(present, gap_m(traj), np.nan)
    shade(dist, t, present & ~in_view(traj), "tab:red", "out of view")
    shade(dist, t, ~present, "grey", "pedestrian gone")
    dist.plot(t, gap, color="tab:blue", label="camera-pedestrian distance")
    dist.axhline(traj.target_gap_m, color="k", ls="--", lw=1, label=f"target gap {traj.target_gap_m:g} m")
    dist.set_xlabel("time [s]")
    dist.set_ylabel("distance [m]")
    dist.legend(loc="upper right", fontsize=8)
    dist.grid(alpha=0.3)
    fig.tight_layout()
    return save_figure(fig, path)
