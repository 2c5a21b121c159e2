"""Training the MCN, the RN and the stereo detectors on recorded drive logs (``ftl train mcn|rn|detector|detector-v2``).

The paper's recipe is the default: SGD with a static learning rate,
cross-entropy for the MCN (batch 8, 100 epochs, shuffled frames) and the
additive L2 loss over steering and throttle for the RN (batch 1, 500 epochs,
shuffled 5-frame sequences); every number can be overridden.  A momentum
term is available (0 by default: plain SGD, as in the paper).  The stereo
detector (not in the paper) trains on every log of the split, its targets
from the logged poses, with the in-view cross-entropy plus the Gaussian
negative log-likelihood of range and bearing; Adam by default (the
likelihood's scale changes as the predicted spread shrinks, which plain SGD
at one static rate follows badly).  Detector v2 trains the same way on the
people protocol's logs (:mod:`eval.learning.people_data`), its targets every
person's image strip (:mod:`followers.vision.people_labels`).

A run writes into its folder ``train.csv`` (one row per finished epoch),
``checkpoint.pt`` (weights, optimiser, epoch; replaced atomically after every
epoch) and the network file ``mcn.pt``/``rn.pt``.  ``resume=True`` continues
an interrupted run from its last finished epoch.  Shuffling draws epoch
``e``'s order from ``default_rng([seed, e])``, so a resumed run sees the
same batches as an uninterrupted one and the same seed gives the same
weights.
"""

from __future__ import annotations

import csv
import dataclasses
import functools
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterator

import numpy as np

from eval.episode.suites import refuse_held_out
from eval.learning.people_data import DATASET as PEOPLE
from eval.learning.samples import DEFAULT_MEMORY_LIMIT_BYTES, DETECTOR, StreamedWindows, gather, load_samples
from followers.dnn.config import preset
from followers.dnn.labels import THROTTLE_LABELS
from followers.dnn.leader_gate import LeaderGateSettings
from followers.dnn.nets import ClassifierNet, RegressionNet
from followers.netfiles import load_network, save_network
from followers.vision.config import DetectorConfig
from followers.vision.net import DetectorNet, detector_loss
from followers.vision.people_config import PeopleDetectorConfig
from followers.vision.people_net import PeopleDetectorNet, people_detector_loss
from vehicle_model.atomic import atomic_path
from vehicle_model.errors import ConfigError, TrainingError
from vehicle_model.extras import optional_imports

with optional_imports(__name__):
    import torch


PAPER_DEFAULTS = {"mcn": {"batch_size": 8, "epochs": 100}, "rn": {"batch_size": 1, "epochs": 500}}
#: Defaults per network: the paper's for its two, ours for the detector.
DEFAULTS = {**PAPER_DEFAULTS, "detector": {"batch_size": 32, "epochs": 12},
            "detector-v2": {"batch_size": 32, "epochs": 12}}
#: The data set each network trains on.
DATASETS = {"mcn": "classifier", "rn": "regression", "detector": DETECTOR, "detector-v2": PEOPLE}
#: The networks that train with Adam by default.
ADAM_DEFAULT = ("detector", "detector-v2")
OPTIMIZERS = ("sgd", "adam")
CSV_FIELDS = ("epoch", "loss", "samples", "seconds", "samples_per_s", "learning_rate")


@dataclass(frozen=True)
class TrainSettings:
    """One training run.

    Attributes
    ----------
    network
        ``"mcn"``, ``"rn"``, ``"detector"`` or ``"detector-v2"``.
    data
        Folders of ``ftl record`` (drive logs and ``manifest.json``); their
        training logs are pooled.
    size
        ``"compact"`` or ``"paper"``.
    groups
        Cardinality of the grouped convolution (4 or 1).
    epochs, batch_size
        None: the paper's (MCN 100 and 8, RN 500 and 1), the detector's 12 and 32.
    learning_rate
        Static learning rate; None: 0.01 for SGD (the paper does not give one), 0.001 for Adam.
    momentum
        SGD momentum (0: plain SGD).
    seed
        Seeds the initial weights and the shuffling.
    samples_per_epoch
        Use only this many shuffled samples per epoch (None: all).
    loader_workers
        DataLoader worker processes when the frames are streamed from disk.
    memory_limit_bytes
        Frames larger than this are streamed instead of loaded.
    init
        A network file to start from instead of random weights (fine-tuning,
        e.g. after a DAgger round); its configuration must match.
    throttle_label
        How the recorded throttle becomes the RN's target
        (:data:`followers.dnn.labels.THROTTLE_LABELS`; ``rc``: the paper's).
    optimizer
        ``sgd`` (the paper's) or ``adam``; None: SGD for the MCN and RN, Adam for the detector.
    leader_gate
        RN only: train on frames masked by ``dnn-hierarchy-v3``'s leader gate
        (:mod:`followers.dnn.leader_gate`, its default settings), as the RN sees them at run time.
    """

    network: str
    data: tuple[str, ...]
    size: str = "compact"
    groups: int = 4
    epochs: int | None = None
    batch_size: int | None = None
    learning_rate: float | None = None
    momentum: float = 0.0
    seed: int = 0
    samples_per_epoch: int | None = None
    loader_workers: int = 0
    memory_limit_bytes: int = DEFAULT_MEMORY_LIMIT_BYTES
    init: str | None = None
    throttle_label: str = "rc"
    optimizer: str | None = None
    leader_gate: bool = False

    def __post_init__(self) -> None:
        folders = (self.data,) if isinstance(self.data, (str, Path)) else self.data
        object.__setattr__(self, "data", tuple(str(f) for f in folders))
        if not self.data:
            raise ConfigError("give at least one data folder")
        if self.network not in DEFAULTS:
            raise ConfigError(f"network must be one of {', '.join(DEFAULTS)}, got {self.network!r}")
        if self.optimizer is not None and self.optimizer not in OPTIMIZERS:
            raise ConfigError(f"optimizer must be one of {', '.join(OPTIMIZERS)}, got {self.optimizer!r}")
        for name, value in (("epochs", self.epochs), ("batch_size", self.batch_size),
                            ("samples_per_epoch", self.samples_per_epoch)):
            if value is not None and value < 1:
                raise ConfigError(f"--{name.replace('_', '-')} must be >= 1, got {value}")
        if not (math.isfinite(self.resolved_learning_rate) and self.resolved_learning_rate > 0):
            raise ConfigError(f"learning_rate must be > 0, got {self.learning_rate}")
        if not 0 <= self.momentum < 1:
            raise ConfigError(f"momentum must be in [0, 1), got {self.momentum}")
        if self.throttle_label not in THROTTLE_LABELS:
            raise ConfigError(f"throttle_label must be one of {', '.join(THROTTLE_LABELS)}, "
                              f"got {self.throttle_label!r}")
        if self.leader_gate and self.network != "rn":
            raise ConfigError(f"--leader-gate masks the RN's input; the {self.network} sees whole frames")

    @property
    def resolved_epochs(self) -> int:
        """Epochs, the paper's when not given."""
        return self.epochs or DEFAULTS[self.network]["epochs"]

    @property
    def resolved_batch_size(self) -> int:
        """Batch size, the paper's when not given."""
        return self.batch_size or DEFAULTS[self.network]["batch_size"]

    @property
    def resolved_optimizer(self) -> str:
        """The optimiser: SGD for the paper's networks, Adam for the detector, unless given."""
        return self.optimizer or ("adam" if self.network in ADAM_DEFAULT else "sgd")

    @property
    def resolved_learning_rate(self) -> float:
        """The learning rate, the optimiser's default when not given."""
        if self.learning_rate is not None:
            return self.learning_rate
        return 0.001 if self.resolved_optimizer == "adam" else 0.01

    def build_network(self) -> ClassifierNet | RegressionNet | DetectorNet | PeopleDetectorNet:
        """A freshly initialised network (seeded)."""
        torch.manual_seed(self.seed)
        mcn, rn = preset(self.size, groups=self.groups)
        net: ClassifierNet | RegressionNet | DetectorNet | PeopleDetectorNet
        if self.network == "detector":
            net = DetectorNet(DetectorConfig(input_hw=mcn.input_hw))
        elif self.network == "detector-v2":
            net = PeopleDetectorNet(PeopleDetectorConfig(input_hw=mcn.input_hw))
        else:
            net = ClassifierNet(mcn) if self.network == "mcn" else RegressionNet(rn)
        if self.init:
            start, _ = load_network(self.init, self.network)
            if start.config != net.config:
                raise ConfigError(f"{self.init} is a {self.network} network of another size or groups "
                                  f"({start.config}) than size {self.size}, groups {self.groups}")
            net.load_state_dict(start.state_dict())
        return net


def loss_of(net: torch.nn.Module, inputs: torch.Tensor, labels: torch.Tensor) -> torch.Tensor:
    """Batch mean of the cross-entropy (MCN), the additive L2 over both outputs (RN) or the detector's loss."""
    outputs = net(inputs)
    if isinstance(net, ClassifierNet):
        return torch.nn.functional.cross_entropy(outputs, labels)
    if isinstance(net, DetectorNet):
        return detector_loss(outputs, labels)
    if isinstance(net, PeopleDetectorNet):
        return people_detector_loss(outputs, labels)
    return ((outputs - labels) ** 2).sum(dim=-1).mean()


def sgd_step(net: torch.nn.Module, optimizer: torch.optim.Optimizer, inputs: torch.Tensor,
             labels: torch.Tensor) -> float:
    """One training step (forward, :func:`loss_of`, backward, update); returns the batch's loss."""
    optimizer.zero_grad(set_to_none=True)
    loss = loss_of(net, inputs, labels)
    loss.backward()
    optimizer.step()
    return loss.item()


class Trainer:
    """Runs :class:`TrainSettings` into an output folder, resumably."""

    def __init__(self, settings: TrainSettings, out: str | Path, threads: int | None = None) -> None:
        if threads is not None:
            if threads < 1:
                raise ConfigError(f"threads must be >= 1, got {threads}")
            torch.set_num_threads(threads)
        self.settings = settings
        self.out = Path(out)
        self.net = settings.build_network()
        config = self.net.config
        self.sequence = getattr(config, "sequence_frames", 1)
        self.samples = load_samples(settings.data, DATASETS[settings.network], "train", config.input_hw,
                                    memory_limit_bytes=settings.memory_limit_bytes,
                                    throttle_label=settings.throttle_label,
                                    strips=config if isinstance(config, PeopleDetectorConfig) else None,
                                    leader_gate=LeaderGateSettings() if settings.leader_gate else None)
        refuse_held_out(f"training on {', '.join(settings.data)}",
                        seeds=[int(e["seed"]) for e in self.samples.entries if e.get("seed") is not None])
        self.ends = self.samples.window_ends(self.sequence)
        if len(self.ends) == 0:
            raise ConfigError(f"{settings.data}: the logs are too short for {self.sequence}-frame windows")
        self.optimizer: torch.optim.Optimizer
        if settings.resolved_optimizer == "adam":
            self.optimizer = torch.optim.Adam(self.net.parameters(), lr=settings.resolved_learning_rate)
        else:
            self.optimizer = torch.optim.SGD(self.net.parameters(), lr=settings.resolved_learning_rate,
                                             momentum=settings.momentum)
        self.epoch = 0

    @property
    def checkpoint_path(self) -> Path:
        """The per-epoch checkpoint."""
        return self.out / "checkpoint.pt"

    @property
    def network_path(self) -> Path:
        """The network file written after every epoch."""
        return self.out / f"{self.settings.network}.pt"

    @property
    def csv_path(self) -> Path:
        """Loss per epoch."""
        return self.out / "train.csv"

    def start(self, resume: bool) -> None:
        """Prepare the folder: a new run, or the state of the last finished epoch."""
        if self.checkpoint_path.exists() and not resume:
            raise ConfigError(f"{self.out} already holds a training run: resume it or choose another "
                              f"output folder")
        self.out.mkdir(parents=True, exist_ok=True)
        if resume and self.checkpoint_path.exists():
            state = torch.load(self.checkpoint_path, map_location="cpu", weights_only=True)
            saved = state["settings"]
            mine = self._comparable(dataclasses.asdict(self.settings))
            if self._comparable(saved) != mine:
                changed = sorted(k for k in mine if saved.get(k) != mine[k])
                raise ConfigError(f"{self.checkpoint_path} was trained with other settings ({', '.join(changed)}); "
                                  f"resume with the same ones")
            self.net.load_state_dict(state["model"])
            self.optimizer.load_state_dict(state["optimizer"])
            self.epoch = int(state["epoch"])
            self._truncate_csv(self.epoch)
        else:
            with self.csv_path.open("w", newline="") as f:
                csv.writer(f).writerow(CSV_FIELDS)

    @staticmethod
    def _comparable(fields: dict) -> dict:
        # a checkpoint written before leader_gate existed trained without it
        fields = {"leader_gate": False, **fields}
        return {k: v for k, v in fields.items() if k not in ("epochs", "loader_workers", "memory_limit_bytes")}

    def _truncate_csv(self, epochs: int) -> None:
        rows = [list(CSV_FIELDS)]
        if self.csv_path.exists():
            with self.csv_path.open(newline="") as f:
                rows = list(csv.reader(f))
        kept = [rows[0]] + [r for r in rows[1:] if len(r) == len(CSV_FIELDS) and int(r[0]) <= epochs]
        with self.csv_path.open("w", newline="") as f:
            csv.writer(f).writerows(kept)

    def batches(self, epoch: int) -> Iterator[tuple[torch.Tensor, torch.Tensor]]:
        """Shuffled ``(inputs, labels)`` batches of epoch ``epoch`` (1-based)."""
        order = self.ends[np.random.default_rng([self.settings.seed, epoch]).permutation(len(self.ends))]
        if self.settings.samples_per_epoch:
            order = order[:self.settings.samples_per_epoch]
        labels = {"mcn": self.samples.visible, "rn": self.samples.targets,
                  "detector": self.samples.detection, "detector-v2": self.samples.people}[self.settings.network]
        assert labels is not None  # the people's targets are loaded for detector v2 (Trainer.__init__)
        size = self.settings.resolved_batch_size
        chunks = [order[i:i + size] for i in range(0, len(order), size)]
        if self.samples.in_memory:
            for chunk in chunks:
                yield gather(self.samples, chunk, self.sequence), torch.from_numpy(labels[chunk])
            return
        dataset = StreamedWindows(self.samples, order, self.sequence)
        loader = torch.utils.data.DataLoader(dataset, batch_size=size, shuffle=False,
                                             num_workers=self.settings.loader_workers)
        for chunk, inputs in zip(chunks, loader):
            yield inputs, torch.from_numpy(labels[chunk])

    def batches_per_epoch(self) -> int:
        """Number of batches in one epoch."""
        n = min(len(self.ends), self.settings.samples_per_epoch or len(self.ends))
        return -(-n // self.settings.resolved_batch_size)

    def train_epoch(self, on_batch: Callable[[int, float], None] | None = None) -> dict:
        """Run the next epoch, append its CSV row, write the checkpoint and network file."""
        epoch = self.epoch + 1
        self.net.train()
        started, total, count = time.perf_counter(), 0.0, 0
        for k, (inputs, labels) in enumerate(self.batches(epoch)):
            value = sgd_step(self.net, self.optimizer, inputs, labels)
            total += value * len(labels)
            count += len(labels)
            if on_batch:
                on_batch(k + 1, value)
        seconds = time.perf_counter() - started
        row = {"epoch": epoch, "loss": total / count, "samples": count, "seconds": round(seconds, 3),
               "samples_per_s": round(count / seconds, 2), "learning_rate": self.settings.resolved_learning_rate}
        if not math.isfinite(row["loss"]):
            raise TrainingError(f"the loss diverged to {row['loss']} in epoch {epoch}: lower the learning rate")
        self.epoch = epoch
        # The checkpoint is written last: it commits the epoch, so a run killed at any moment resumes from a
        # checkpoint whose network file and CSV row are on disk (a later epoch's are overwritten or truncated).
        self._save_network()
        with self.csv_path.open("a", newline="") as f:
            csv.writer(f).writerow([row[k] for k in CSV_FIELDS])
        self._save_checkpoint()
        return row

    def fit(self, resume: bool = False, *, on_start: Callable[["Trainer"], None] | None = None,
            on_batch: Callable[[int, int, float], None] | None = None,
            on_epoch: Callable[[dict], None] | None = None) -> Path:
        """Train to the last epoch: start (or resume) the run, then one epoch after another.

        Parameters
        ----------
        resume
            Continue the run in the output folder from its last finished epoch.
        on_start
            Called once with the trainer after the folder is prepared (``epoch`` is the first to run - 1).
        on_batch
            Called as ``on_batch(epoch, batch, loss)`` after every batch (1-based).
        on_epoch
            Called with each epoch's CSV row.

        Returns
        -------
        Path
            The network file.
        """
        self.start(resume)
        if on_start:
            on_start(self)
        while self.epoch < self.settings.resolved_epochs:
            row = self.train_epoch(None if on_batch is None else functools.partial(on_batch, self.epoch + 1))
            if on_epoch:
                on_epoch(row)
        return self.network_path

    def _save_checkpoint(self) -> None:
        state = {"model": self.net.state_dict(), "optimizer": self.optimizer.state_dict(), "epoch": self.epoch,
                 "settings": dataclasses.asdict(self.settings)}
        with atomic_path(self.checkpoint_path) as tmp:
            torch.save(state, tmp)

    def _save_network(self) -> None:
        meta = {"data": list(self.settings.data), "init": self.settings.init, "epochs": self.epoch,
                "seed": self.settings.seed,
                "batch_size": self.settings.resolved_batch_size, "learning_rate": self.settings.resolved_learning_rate,
                "momentum": self.settings.momentum, "train_samples": int(len(self.ends)),
                "samples_per_epoch": self.settings.samples_per_epoch,
                "throttle_label": self.settings.throttle_label, "optimizer": self.settings.resolved_optimizer,
                "leader_gate": self.settings.leader_gate}
        save_network(self.network_path, self.net, meta)
