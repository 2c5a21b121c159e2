"""Stereo frames rendered per second: single frames and batches, with the full scene.

Full scene: the built-in scenarios' clutter (3 poles, 2 cones, 2 walls), the
walking pedestrian at 2-6 m, haze of 0.15/m, exposure variation and pixel
noise.  Target (issue 4): at least 5,000 stereo frames per second batched at
the default resolution on this CPU.

Run: ``python -m benchmarks.render [--repeats 7]``
"""

from __future__ import annotations

import argparse
import statistics
import time

import numba
import numpy as np

from benchmarks.results import write_section
from eval.episode.scenarios import DEFAULT_CLUTTER
from vehicle_model.pedestrian import PedestrianState
from vehicle_model.render import FrameSpec, RenderSettings, StereoRenderer


def specs(n: int, seed: int = 0) -> list[FrameSpec]:
    rng = np.random.default_rng(seed)
    return [FrameSpec(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-0.4, 0.4),
                      PedestrianState(2.5 + rng.uniform(0, 4), rng.uniform(-1.2, 1.2), rng.uniform(-3, 3), 1.2, True,
                                      rng.uniform(0, 5)), "AB"[i % 2], 0.15, seed=i) for i in range(n)]


def frames_per_s(renderer: StereoRenderer, batch: int, total: int, repeats: int) -> float:
    frames = specs(total)
    renderer.render(frames[:batch])  # warm up: compile, thread pool

    def run() -> float:
        start = time.perf_counter()
        for i in range(0, total, batch):
            renderer.render(frames[i:i + batch])
        return time.perf_counter() - start

    run()
    return total / statistics.median(run() for _ in range(repeats))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    rows = []
    for preset in ("small", "medium"):
        renderer = StereoRenderer(settings=RenderSettings.preset(preset), clutter=DEFAULT_CLUTTER)
        h, w = renderer.settings.height_px, renderer.settings.width_px
        for batch, total in ((1, 300), (64, 2048), (1024, 4096)):
            rate = frames_per_s(renderer, batch, total, args.repeats)
            rows.append(f"| {preset} {h}x{w} | {batch} | {rate:,.0f} | {1e3 / rate:.3f} |")
    body = (f"Full scene, numba {numba.__version__} on {numba.get_num_threads()} threads; medians of "
            f"{args.repeats} runs after a warm-up.\n\n| resolution | batch | stereo frames/s | ms per frame |\n"
            "|---|---:|---:|---:|\n" + "\n".join(rows))
    print(body)
    write_section("Stereo rendering", "python -m benchmarks.render", body)


if __name__ == "__main__":
    main()
