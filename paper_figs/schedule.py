"""Table "Training Schedule for the MCN and RN": ours (shipped network files and the protocol) beside the paper's.

Log counts come from the recording protocol's definition (``paper_protocol``
at scale 1: what ``ftl record --protocol paper`` writes), training samples,
epochs, batch, optimiser and rate from the shipped network files' own
metadata (written by ``ftl train``).
"""

from __future__ import annotations

from paper_figs.common import Context, Result, md_table
from vehicle_model.extras import optional_imports

NAME = "training-schedule"
TITLE = "Table. Training Schedule for the MCN and RN"
PAPER_ROWS = [["RN", "18", "31,440", "additive L2 w. SGD", "500"],
              ["MCN", "16", "13,639", "cross-entropy w. SGD", "100"]]


def build(ctx: Context) -> Result:
    """The schedule of both releases' shipped networks."""
    with optional_imports(__name__):
        import torch

    from eval.learning.protocols import paper_protocol
    from followers.dnn.shipped import RELEASES, shipped

    logs = {dataset: sum(1 for p in paper_protocol(1.0, "train", dataset) if p.dataset == dataset)
            for dataset in ("regression", "classifier")}
    rows = [["model", "release", "log files (protocol)", "training samples", "loss / optimiser", "epochs",
             "batch", "learning rate, momentum", "data"]]
    numbers = {}
    for release in RELEASES:
        for network, dataset, loss in (("rn", "regression", "additive L2"), ("mcn", "classifier", "cross-entropy")):
            meta = torch.load(shipped(network, "compact", release), map_location="cpu", weights_only=True)["meta"]
            numbers[f"{network}-{release}"] = meta
            data = meta["data"] if isinstance(meta["data"], list) else [meta["data"]]
            optimiser = "SGD" if float(meta.get("momentum", 0)) == 0 else "SGD + momentum"
            rows.append([network.upper(), release, str(logs[dataset]) if release == "v1" else "extended protocol",
                         f"{meta['train_samples']:,}", f"{loss} w. {optimiser}",
                         str(meta["epochs"]) + (" (fine-tuned)" if meta.get("init") else ""),
                         str(meta["batch_size"]), f"{meta['learning_rate']}, {meta.get('momentum', 0)}",
                         ", ".join(str(d) for d in data)])
    numbers["protocol_logs"] = logs
    return Result([], md_table(rows), md_table([["model", "base log files", "training data frames", "loss/optimizer",
                                                 "epochs"]] + PAPER_ROWS),
                  "Our protocol records the paper's log counts (16 classifier, 18 regression logs); the shipped v1 "
                  "networks trained for fewer epochs with momentum and the RN on a quarter of the frames (a CPU), "
                  "counted as 5-frame windows; v2 is fine-tuned on the extended protocol and DAgger (see the model "
                  "cards).", numbers)
