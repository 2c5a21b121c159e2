"""Pictures of a drive log: a contact sheet (PNG) and an animated GIF."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

from eval.figures import save_figure, subplots
from eval.learning.drive_log import DriveLog
from vehicle_model.render import stereo_pair


def contact_sheet(log: DriveLog, path: str | Path, tiles: int = 12) -> Path:
    """Evenly spaced frames with their steering, throttle and visibility label."""
    n = len(log.frames)
    picks = np.unique(np.linspace(0, n - 1, min(tiles, n)).round().astype(int))
    cols = 3
    rows = int(np.ceil(len(picks) / cols))
    fig, axes = subplots(rows, cols, figsize=(cols * 4.6, rows * 1.5 + 0.6), squeeze=False)
    for ax in axes.ravel():
        ax.axis("off")
    for ax, k in zip(axes.ravel(), picks):
        ax.imshow(stereo_pair(log.frames[k]))
        label = "pedestrian" if log.pedestrian_visible[k] else "no pedestrian"
        ax.set_title(f"#{k}  t={log.series['t_s'][k]:.1f}s  steer {log.steering[k]:+.0f}  "
                     f"throttle {log.throttle[k]:.0f}  [{label}]", fontsize=7)
    fig.suptitle(f"{log.path.name}: {log.meta.scenario_id}, pedestrian {log.meta.pedestrian_id}, seed "
                 f"{log.meta.seed}{'' if log.complete else ' (INCOMPLETE)'}  (left | right)", fontsize=9)
    fig.tight_layout()
    return save_figure(fig, path, dpi=100)


def drive_gif(log: DriveLog, path: str | Path, max_frames: int = 150, scale: int = 2) -> Path:
    """The drive as an animated GIF of stereo pairs with a steering and throttle bar."""
    n = len(log.frames)
    stride = max(1, int(np.ceil(n / max_frames)))
    images = []
    for k in range(0, n, stride):
        pair = Image.fromarray(stereo_pair(log.frames[k]))
        pair = pair.resize((pair.width * scale, pair.height * scale), Image.Resampling.NEAREST)
        canvas = Image.new("RGB", (pair.width, pair.height + 14), (20, 20, 20))
        canvas.paste(pair, (0, 0))
        draw = ImageDraw.Draw(canvas)
        mid = pair.width // 2
        steer = int(log.steering[k] / 100 * (mid - 4))
        draw.rectangle([min(mid, mid - steer), pair.height + 2, max(mid, mid - steer), pair.height + 6],
                       fill=(80, 160, 255))
        draw.rectangle([0, pair.height + 8, int(log.throttle[k] / 100 * pair.width), pair.height + 12],
                       fill=(255, 160, 60))
        if log.pedestrian_visible[k]:
            draw.rectangle([0, 0, 5, 5], fill=(40, 220, 40))
        images.append(canvas)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    duration = int(1000 / log.meta.control_rate_hz * stride)
    images[0].save(path, save_all=True, append_images=images[1:], duration=duration, loop=0)
    return path
