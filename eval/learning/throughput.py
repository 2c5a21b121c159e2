"""Training throughput of the MCN and the RN in images per second (the paper's "Training Throughput" table).

An "image" is one 6-channel stereo frame (left RGB + right RGB): an MCN
sample is one image, an RN sample is a 5-frame sequence, i.e. five images.
Batch sizes are the paper's (MCN 8, RN 1).  Each measurement is one SGD
step (forward, loss, backward, update) on in-memory uint8 frames, after
warm-up steps; the figure is the median over ``repeats`` blocks of steps.
Used by ``python -m benchmarks.dnn_training`` and ``python -m paper_figs``.
"""

from __future__ import annotations

import statistics
import time

from eval.learning.train import sgd_step
from followers.dnn.config import preset
from followers.dnn.nets import ClassifierNet, RegressionNet
from vehicle_model.extras import optional_imports

with optional_imports(__name__):
    import torch


#: The paper's images/s: (Graphcore IPU, NVIDIA Titan X Maxwell).
PAPER_IPS = {"MCN": (5148, 1360), "RN": (2914, 413)}
#: The paper's batch sizes.
BATCH = {"MCN": 8, "RN": 1}


def images_per_second(network: str, size: str, groups: int, device: str, steps: int, repeats: int) -> float:
    """Median training images per second of one network variant."""
    torch.manual_seed(0)
    mcn_cfg, rn_cfg = preset(size, groups=groups)
    batch = BATCH[network]
    net: torch.nn.Module
    if network == "MCN":
        net = ClassifierNet(mcn_cfg)
        inputs = torch.randint(0, 256, (batch, 6, *mcn_cfg.input_hw), dtype=torch.uint8)
        labels = torch.randint(0, 2, (batch,))
        images = batch
    else:
        net = RegressionNet(rn_cfg)
        inputs = torch.randint(0, 256, (batch, rn_cfg.sequence_frames, 6, *rn_cfg.input_hw), dtype=torch.uint8)
        labels = torch.rand(batch, 2) * 2 - 1
        images = batch * rn_cfg.sequence_frames
    net, inputs, labels = net.to(device), inputs.to(device), labels.to(device)
    optimizer = torch.optim.SGD(net.parameters(), lr=1e-3)

    def step() -> None:
        sgd_step(net, optimizer, inputs, labels)

    for _ in range(max(3, steps // 4)):
        step()
    rates = []
    for _ in range(repeats):
        if device == "cuda":
            torch.cuda.synchronize()
        start = time.perf_counter()
        for _ in range(steps):
            step()
        if device == "cuda":
            torch.cuda.synchronize()
        rates.append(steps * images / (time.perf_counter() - start))
    return statistics.median(rates)
