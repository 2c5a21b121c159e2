"""Inference latency of one control step of the whole hierarchy: torch vs. onnxruntime, compact vs. paper.

One step = one ``act`` of ``dnn-hierarchy-v1``: MCN on the new frame + the
RN's features of the new frame + the LSTM over the kept 5-frame window + the
supervisor (and the contract's observation checks).  Compact uses the shipped networks;
paper uses freshly initialised ones (latency does not depend on the
weights), exported to ONNX in a temporary folder.  Targets (issue 5):
compact under 5 ms on one thread; paper under 66 ms (15 Hz) on two threads.

Run: ``python -m benchmarks.dnn_latency [--steps 300]``
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

import followers
from benchmarks.results import write_section
from followers.dnn.config import preset
from followers.dnn.export import export_hierarchy
from followers.dnn.nets import ClassifierNet, RegressionNet
from followers.dnn.shipped import shipped
from followers.netfiles import save_network
from vehicle_model.sensors import Observation, Odometry


def paper_networks(folder: Path) -> tuple[Path, Path]:
    torch.manual_seed(0)
    mcn_cfg, rn_cfg = preset("paper")
    return (save_network(folder / "mcn-paper.pt", ClassifierNet(mcn_cfg)),
            save_network(folder / "rn-paper.pt", RegressionNet(rn_cfg)))


def step_times(follower, steps: int) -> np.ndarray:
    """Seconds per ``act`` over ``steps`` random frames after 20 warm-up steps."""
    rng = np.random.default_rng(0)
    frames = rng.integers(0, 256, (32, 6, *follower.net.input_hw), dtype=np.uint8)
    follower.reset(0)
    times = []
    for k in range(steps + 20):
        obs = Observation(k / 15, Odometry(0.0, 0.0), None, frames[k % 32])
        start = time.perf_counter()
        follower.act(obs)
        times.append(time.perf_counter() - start)
    return np.array(times[20:])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=300)
    args = parser.parse_args()
    lines = ["| size | threads | backend | median ms | p99 ms | budget |", "|---|---:|---|---:|---:|---|"]
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        cases = {"compact": (shipped("mcn"), shipped("rn")), "paper": paper_networks(tmp)}
        for size, (mcn, rn) in cases.items():
            onnx_dir = tmp / f"onnx-{size}"
            export_hierarchy(mcn, rn, onnx_dir)
            for threads in ((1,) if size == "compact" else (1, 2)):
                budget = "< 5 ms" if size == "compact" else "< 66 ms (15 Hz)"
                for backend, label in (("torch", "torch"), ("onnx", "onnxruntime")):
                    files = {"mcn_weights": str(mcn), "rn_weights": str(rn)} if backend == "torch" else \
                        {"onnx_dir": str(onnx_dir)}
                    follower = followers.make("dnn-hierarchy-v1", backend=backend, threads=threads, **files)
                    t = step_times(follower, args.steps if size == "compact" else max(50, args.steps // 4)) * 1e3
                    line = (f"| {size} | {threads} | {label} | {np.median(t):.2f} | {np.percentile(t, 99):.2f} | "
                            f"{budget} |")
                    print(line, flush=True)
                    lines.append(line)
    write_section("DNN inference latency per control step", f"python -m benchmarks.dnn_latency --steps {args.steps}",
                  "\n".join(lines))


if __name__ == "__main__":
    main()
