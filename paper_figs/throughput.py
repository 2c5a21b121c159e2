"""Table "Training Throughput Comparison": images/s at the paper's batch sizes on the hardware at hand.

An image is one 6-channel stereo frame; an RN sample is a 5-frame sequence
(five images).  Measured with :func:`eval.learning.throughput.images_per_second`
(the same as ``python -m benchmarks.dnn_training``) on ``--device``.
"""

from __future__ import annotations

from paper_figs.common import Context, Result, md_table
from vehicle_model.extras import optional_imports

NAME = "training-throughput"
TITLE = "Table. Training Throughput Comparison"


def build(ctx: Context) -> Result:
    """Images/s of both networks, both sizes, on this machine."""
    with optional_imports(__name__):
        import torch

    from eval.learning.throughput import BATCH, PAPER_IPS, images_per_second

    steps, repeats = (4, 2) if ctx.quick else (20, 5)
    device = ctx.device
    where = torch.cuda.get_device_name() if device == "cuda" else f"CPU ({torch.get_num_threads()} torch threads)"
    rows = [["model", "size", "batch", f"ours: {where}", "paper IPU", "paper Titan X"]]
    numbers = {}
    for size in ("compact", "paper"):
        for network in ("MCN", "RN"):
            rate = images_per_second(network, size, 4, device, steps, repeats)
            numbers[f"{network}-{size}"] = rate
            rows.append([network, size, str(BATCH[network]), f"{rate:,.0f}", f"{PAPER_IPS[network][0]:,}",
                         f"{PAPER_IPS[network][1]:,}"])
    return Result([], md_table(rows) + "\n\nImages/s = samples/s x frames per sample (MCN 1, RN 5).",
                  md_table([["model", "batch", "IPU images/s", "GPU images/s", "speed-up"],
                            ["MCN", "8", "5148", "1360", "3.78"], ["RN", "1", "2914", "413", "7.05"]]),
                  f"Ours ran on {where}, the paper's on a Graphcore IPU and a Titan X (Maxwell) at its own input "
                  "size; only the ratio between sizes and networks is comparable.", numbers)
