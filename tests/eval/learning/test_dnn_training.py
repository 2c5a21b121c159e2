"""Samples from recorded logs, training (loss falls, determinism, resume) and the offline evaluation."""

from __future__ import annotations

import csv

import numpy as np
import pytest
import torch

from eval.learning.offline_eval import (
    confusion,
    evaluate_mcn,
    evaluate_rn,
    precision_normalised,
    walking_accuracy,
    write_evaluation,
)
from eval.learning.samples import StreamedWindows, gather, load_samples
from eval.learning.train import Trainer, TrainSettings, loss_of
from vehicle_model.errors import ConfigError, DataFileError


def test_rn_windows_never_cross_a_log_boundary(tiny_protocol):
    samples = load_samples(tiny_protocol, "regression", "train", (64, 128))
    ends = samples.window_ends(5)
    assert len(ends) == len(samples) - 4 * (len(samples.offsets) - 1)
    for end in ends:
        assert samples.log_of(end - 4)[0] == samples.log_of(end)[0]


def test_streamed_samples_equal_the_in_memory_ones(tiny_protocol):
    held = load_samples(tiny_protocol, "regression", "train", (64, 128))
    streamed = load_samples(tiny_protocol, "regression", "train", (64, 128), memory_limit_bytes=0)
    assert held.in_memory and not streamed.in_memory
    ends = held.window_ends(5)[[0, 7, -1]]
    windows = StreamedWindows(streamed, ends, 5)
    for k in range(len(ends)):
        assert torch.equal(windows[k], gather(held, ends[k:k + 1], 5)[0])
    loader = torch.utils.data.DataLoader(StreamedWindows(streamed, ends, 1), batch_size=3, num_workers=2)
    assert torch.equal(next(iter(loader)), gather(held, ends, 1))


def test_frames_of_the_wrong_size_name_the_log(tiny_protocol):
    with pytest.raises(ConfigError, match=r"frames are 64x128 but the network takes 96x160"):
        load_samples(tiny_protocol, "classifier", "train", (96, 160))
    with pytest.raises(DataFileError, match="manifest.json not found"):
        load_samples(tiny_protocol / "nowhere", "classifier", "train", (64, 128))


@pytest.mark.parametrize("network", ["mcn", "rn"])
def test_a_few_steps_lower_the_loss(tiny_protocol, tmp_path, network):
    # The RN sits on a plateau (predicting the mean command) for ~150 steps before it learns.
    epochs, rate, per_epoch = (4, 0.05, 96) if network == "mcn" else (10, 0.02, 200)
    settings = TrainSettings(network, str(tiny_protocol), batch_size=8, learning_rate=rate, momentum=0.9,
                             samples_per_epoch=per_epoch, epochs=epochs)
    trainer = Trainer(settings, tmp_path)
    fixed = [batch for _, batch in zip(range(4), trainer.batches(99))]

    def held_loss() -> float:
        with torch.no_grad():
            return sum(loss_of(trainer.net, x, y).item() for x, y in fixed) / len(fixed)

    before = held_loss()
    trainer.start(resume=False)
    for _ in range(epochs):
        trainer.train_epoch()
    assert held_loss() < 0.8 * before


def _train(data, out, epochs, resume=False):
    settings = TrainSettings("rn", str(data), epochs=epochs, batch_size=16, samples_per_epoch=64, seed=3)
    trainer = Trainer(settings, out)
    rows = []
    assert trainer.fit(resume, on_epoch=rows.append) == trainer.network_path
    assert [r["epoch"] for r in rows] == list(range(epochs - len(rows) + 1, epochs + 1))
    return trainer


def test_same_seed_same_weights_and_resume_equals_an_uninterrupted_run(tiny_protocol, tmp_path):
    straight = _train(tiny_protocol, tmp_path / "a", 2)
    again = _train(tiny_protocol, tmp_path / "b", 2)
    _train(tiny_protocol, tmp_path / "c", 1)
    resumed = _train(tiny_protocol, tmp_path / "c", 2, resume=True)
    for other in (again, resumed):
        for p, q in zip(straight.net.state_dict().values(), other.net.state_dict().values()):
            assert torch.equal(p, q)
    rows = list(csv.DictReader((tmp_path / "c" / "train.csv").open()))
    assert [r["epoch"] for r in rows] == ["1", "2"]
    assert [float(r["loss"]) for r in rows] == [float(r["loss"]) for r in
                                                csv.DictReader((tmp_path / "a" / "train.csv").open())]


def test_an_existing_run_is_not_overwritten_and_resume_refuses_other_settings(tiny_protocol, tmp_path):
    _train(tiny_protocol, tmp_path / "run", 1)
    before = (tmp_path / "run" / "checkpoint.pt").read_bytes()
    with pytest.raises(ConfigError, match="already holds a training run"):
        Trainer(TrainSettings("rn", str(tiny_protocol), batch_size=16, samples_per_epoch=64, seed=3),
                tmp_path / "run").start(resume=False)
    with pytest.raises(ConfigError, match="learning_rate"):
        Trainer(TrainSettings("rn", str(tiny_protocol), batch_size=16, samples_per_epoch=64, seed=3,
                              learning_rate=0.5), tmp_path / "run").start(resume=True)
    assert (tmp_path / "run" / "checkpoint.pt").read_bytes() == before


def test_confusion_matrix_normalised_for_precision():
    true = np.array([0, 0, 0, 1, 1, 1, 1])
    pred = np.array([0, 0, 1, 1, 1, 1, 0])
    matrix = confusion(true, pred, 2)
    assert matrix.tolist() == [[2, 1], [1, 3]]
    assert np.allclose(precision_normalised(matrix), [[2 / 3, 1 / 4], [1 / 3, 3 / 4]])


def test_evaluation_reports_every_test_lap_and_writes_its_files(tiny_protocol, tmp_path):
    trainer = _train(tiny_protocol, tmp_path / "rn", 1)
    result = evaluate_rn(trainer.net.eval(), tiny_protocol)
    assert len(result["laps"]) == 8 and set(result["panels"]) == {"A cw", "A ccw", "B cw", "B ccw"}
    lap = result["laps"][0]
    s = lap["series"]
    expected = 100 * np.sqrt(np.mean((np.array(s["predicted_steering"]) - s["recorded_steering"]) ** 2)) / 200
    assert lap["steering_rmse_pct"] == pytest.approx(expected)
    files = write_evaluation(result, tmp_path / "ev")
    assert all(p.stat().st_size > 0 for p in files)
    mcn = Trainer(TrainSettings("mcn", str(tiny_protocol), samples_per_epoch=16), tmp_path / "m").net.eval()
    result = evaluate_mcn(mcn, tiny_protocol)
    assert np.array(result["confusion"]).sum() == result["frames"]
    assert [p.suffix for p in write_evaluation(result, tmp_path / "ev")] == [".json", ".png"]
    walking = result["walking"]
    everyone = walking_accuracy(mcn, tiny_protocol, edge_share=0.0)  # every visible frame is "at the edge"
    visible = load_samples(tiny_protocol, "regression", "test", (64, 128)).visible
    assert everyone["edge_frames"] == int(visible.sum()) >= walking["edge_frames"]


def test_training_refuses_logs_recorded_with_a_held_out_seed(tiny_protocol, tmp_path):
    """Training never reads what a held-out test suite's seeds produced (the manifest names each log's seed)."""
    import json
    import shutil

    from eval.episode.suites import RESERVED_SEED_MIN, HeldOutError

    data = tmp_path / "data"
    shutil.copytree(tiny_protocol, data)
    manifest = json.loads((data / "manifest.json").read_text())
    for k, log in enumerate(manifest["logs"]):
        log["seed"] = RESERVED_SEED_MIN + k
    (data / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(HeldOutError, match=r"training on .* seed 10\d{5} lies in the range reserved"):
        Trainer(TrainSettings("rn", str(data), batch_size=16, samples_per_epoch=64, seed=3), tmp_path / "run")
    assert not (tmp_path / "run").exists()
