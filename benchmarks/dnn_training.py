"""Training throughput of the MCN and the RN in images per second, groups 4 vs groups 1, in one run.

An "image" is one 6-channel stereo frame (left RGB + right RGB): an MCN
sample is one image, an RN sample is a 5-frame sequence, i.e. five images.
Batch sizes are the paper's (MCN 8, RN 1).  Each measurement is one SGD
step (forward, loss, backward, update) on in-memory uint8 frames, after
warm-up steps; the figure is the median over ``--repeats`` blocks of steps.
The paper's figures (IPU vs. Titan X) are printed beside ours; they were
measured on other hardware at the paper's resolution.

Run: ``python -m benchmarks.dnn_training [--device cuda] [--sizes compact,paper] [--threads 2]``
"""

from __future__ import annotations

import argparse

import torch

from benchmarks.results import write_section
from eval.learning.throughput import BATCH, PAPER_IPS, images_per_second


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--sizes", default="compact,paper")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--steps", type=int, default=20, help="steps per timed block")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    device_name = torch.cuda.get_device_name() if args.device == "cuda" else f"CPU, {args.threads} torch threads"
    lines = [f"Device: {device_name}. Images/s = training samples/s x frames per sample (MCN 1, RN 5); "
             "median of the timed blocks.", "",
             "| net | size | batch | groups 4 img/s | groups 1 img/s | g4 / g1 | paper IPU | paper Titan X |",
             "|---|---|---:|---:|---:|---:|---:|---:|"]
    for size in args.sizes.split(","):
        for network in ("MCN", "RN"):
            steps = args.steps if size == "compact" else max(4, args.steps // 4)
            g4 = images_per_second(network, size, 4, args.device, steps, args.repeats)
            g1 = images_per_second(network, size, 1, args.device, steps, args.repeats)
            ipu, titan = PAPER_IPS[network]
            line = (f"| {network} | {size} | {BATCH[network]} | {g4:,.0f} | {g1:,.0f} | {g4 / g1:.2f} | "
                    f"{ipu:,} | {titan:,} |")
            print(line, flush=True)
            lines.append(line)
    command = f"python -m benchmarks.dnn_training --device {args.device} --sizes {args.sizes} --threads {args.threads}"
    write_section(f"DNN training throughput ({args.device})", command, "\n".join(lines))


if __name__ == "__main__":
    main()
