"""Is data loading the bottleneck of RN training?  Batch assembly vs. one SGD step, in one run.

Records the paper's regression training logs at ``--scale`` into a
temporary folder, then times, for batches of ``--batch`` 5-frame windows:
gathering them from the in-memory uint8 tensor, reading them slice by slice
from HDF5 (the streamed path, one process), and one training step of the
compact RN on them (2 torch threads).  Medians over ``--batches`` batches.

Run: ``python -m benchmarks.dnn_data_loading [--scale 0.1] [--batch 16]``
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

from benchmarks.results import write_section
from eval.learning.protocols import paper_protocol
from eval.learning.recorder import record_protocol
from eval.learning.samples import StreamedWindows, gather, load_samples
from eval.learning.train import sgd_step
from followers.dnn.nets import RegressionNet
from vehicle_model.render import RenderSettings


def median_ms(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return 1e3 * statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scale", type=float, default=0.1)
    parser.add_argument("--batch", type=int, default=16)
    parser.add_argument("--batches", type=int, default=30)
    args = parser.parse_args()
    torch.set_num_threads(2)
    with tempfile.TemporaryDirectory() as tmp:
        plans = [p for p in paper_protocol(args.scale) if p.split == "train" and p.dataset == "regression"]
        record_protocol(Path(tmp), plans, RenderSettings(), workers=2)
        held = load_samples(tmp, "regression", "train", (64, 128))
        streamed = load_samples(tmp, "regression", "train", (64, 128), memory_limit_bytes=0)
        ends = held.window_ends(5)
        rng = np.random.default_rng(0)
        pick = lambda: rng.choice(ends, args.batch)  # noqa: E731
        reader = StreamedWindows(streamed, ends, 5)
        index = {int(e): k for k, e in enumerate(ends)}
        net = RegressionNet()
        optimizer = torch.optim.SGD(net.parameters(), lr=1e-3)
        inputs = gather(held, pick(), 5)
        labels = torch.zeros(args.batch, 2)

        def step() -> None:
            sgd_step(net, optimizer, inputs, labels)

        step()
        rows = {"gather from memory": median_ms(lambda: gather(held, pick(), 5), args.batches),
                "read from HDF5 (streamed, 1 process)": median_ms(
                    lambda: torch.stack([reader[index[int(e)]] for e in pick()]), args.batches),
                "one SGD step of the compact RN": median_ms(step, args.batches)}
    train = rows["one SGD step of the compact RN"]
    lines = [f"{len(ends):,} windows at scale {args.scale:g}; batches of {args.batch} five-frame windows; "
             "median over the batches.", "", "| per batch | ms | share of a training step |", "|---|---:|---:|"]
    lines += [f"| {name} | {ms:.2f} | {100 * ms / train:.0f}% |" for name, ms in rows.items()]
    print("\n".join(lines))
    write_section("DNN data loading", f"python -m benchmarks.dnn_data_loading --scale {args.scale:g} "
                  f"--batch {args.batch}", "\n".join(lines))


if __name__ == "__main__":
    main()
