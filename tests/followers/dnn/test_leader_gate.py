"""The leader gate of dnn-hierarchy-v3: the RN sees the image only around the leader's track."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import followers
from eval.episode.batch import run_batch
from eval.episode.metrics import compute_metrics
from eval.episode.runner import run_episode
from eval.learning.drive_log import read_drive_log
from eval.learning.people_data import log_people
from eval.learning.protocols import protocol_logs
from eval.learning.recorder import record_protocol
from eval.learning.samples import gate_bands, load_samples
from eval.learning.train import TrainSettings
from followers.dnn.leader_gate import OPEN, LeaderGateSettings, apply_bands, band_columns, log_bands
from followers.vision.people_labels import person_points
from vehicle_model.camera import StereoCamera
from vehicle_model.errors import ConfigError
from vehicle_model.render import RenderSettings
from vehicle_model.visibility import VISIBLE_FRACTION


def test_a_band_is_the_pinhole_column_of_each_eye_with_the_width_at_its_depth():
    camera = StereoCamera(width_px=128, height_px=64, fx_px=64.0, fy_px=64.0, cx_px=64.0, cy_px=32.0,
                          baseline_m=0.12, forward_offset_m=0.3, height_m=0.9, pitch_rad=0.0)
    # 2 m ahead, 0.2 m to the left, at the camera's height: depth 2 m; the left eye sits 0.06 m left
    band = band_columns(camera, 2.0, 0.2, half_width_m=0.35, min_half_width_px=4)
    u_left, u_right = 64.0 - 64.0 * (0.2 - 0.06) / 2.0, 64.0 - 64.0 * (0.2 + 0.06) / 2.0
    half = 64.0 * 0.35 / 2.0
    assert band.tolist() == [math.floor(u_left - half), math.ceil(u_left + half),
                             math.floor(u_right - half), math.ceil(u_right + half)]
    # far away the band is the narrowest allowed; off the image it is clipped; behind the camera empty
    far = band_columns(camera, 40.0, 0.0, 0.35, 4)
    assert 8 <= far[1] - far[0] <= 9 and 8 <= far[3] - far[2] <= 9  # 2 x 4 px, rounded outwards
    assert band_columns(camera, 1.0, -3.0, 0.35, 4).tolist()[1] == 128
    assert band_columns(camera, -1.0, 0.0, 0.35, 4).tolist() == [0, 0, 0, 0]


def test_masking_keeps_the_band_fills_the_rest_and_leaves_open_frames_whole():
    rng = np.random.default_rng(0)
    frames = rng.integers(1, 255, size=(3, 6, 4, 16), dtype=np.uint8)
    before = frames.copy()
    out = apply_bands(frames, np.array([[2, 5, 4, 9], [OPEN] * 4, [0, 0, 0, 16]]), fill_dn=0)
    assert np.array_equal(out[0, :3, :, 2:5], frames[0, :3, :, 2:5]) and not out[0, :3, :, :2].any()
    assert not out[0, :3, :, 5:].any() and np.array_equal(out[0, 3:, :, 4:9], frames[0, 3:, :, 4:9])
    assert not out[0, 3:, :, :4].any() and not out[0, 3:, :, 9:].any()
    assert np.array_equal(out[1], frames[1])                       # open: whole
    assert not out[2, :3].any() and np.array_equal(out[2, 3:], frames[2, 3:])  # left eye empty
    assert np.array_equal(frames, before)  # the input is not touched
    with pytest.raises(ConfigError, match=r"\(B, 6, H, W\) frames and \(B, 4\) bands"):
        apply_bands(frames, np.zeros((2, 4), dtype=int))
    with pytest.raises(ConfigError, match="min_half_width_px must be an integer >= 1"):
        LeaderGateSettings(min_half_width_px=0)


@pytest.fixture(scope="module")
def crossing_log(tmp_path_factory):
    """expert-v3 through a tune-v2/train crossing (a look-alike walks between the car and the leader)."""
    folder = tmp_path_factory.mktemp("crossing")
    plan = next(p for p in protocol_logs("tune-v2", scale=0.4) if p.walk.split("/")[-1].startswith("crossing"))
    record_protocol(folder, [plan], RenderSettings(), protocol="tune-v2")
    return folder, folder / f"{plan.name}.h5"


def test_through_a_crossing_the_band_holds_the_leader_and_not_the_person_crossing(crossing_log):
    _, path = crossing_log
    log = read_drive_log(path)
    bands = log_bands(log, LeaderGateSettings())
    xy, looks, fraction = log_people(log)
    _, _, column = person_points(log.camera, log.series["vehicle_pose"], xy, looks)  # the truth, not the tracker
    seen = fraction >= VISIBLE_FRACTION
    closed = bands[:, 0] != OPEN
    inside = (column >= bands[:, 0:1]) & (column < bands[:, 1:2])
    assert closed.mean() > 0.9
    leader_frames = seen[:, 0] & closed
    assert leader_frames.sum() > 50 and inside[leader_frames, 0].mean() >= 0.9
    # the other person, wherever they are seen a metre or more from the leader, is masked out
    apart = np.linalg.norm(xy[:, 1] - xy[:, 0], axis=1) >= 1.0
    other_frames = seen[:, 1] & closed & apart
    assert other_frames.sum() > 10 and not inside[other_frames, 1].mean() > 0.1


def test_bands_are_computed_once_per_log_and_settings_and_the_rn_trains_on_the_masked_frames(crossing_log):
    folder, path = crossing_log
    settings = LeaderGateSettings()
    first = gate_bands(path, settings)
    caches = sorted(folder.glob(f"{path.name}.gate-*.npy"))
    assert len(caches) == 1 and np.array_equal(np.load(caches[0]), first)
    assert np.array_equal(gate_bands(path, settings), first)
    narrow = dataclasses.replace(settings, half_width_m=0.2)
    gate_bands(path, narrow)
    assert len(list(folder.glob(f"{path.name}.gate-*.npy"))) == 2
    plain = load_samples(folder, "regression", "train", (64, 128))
    gated = load_samples(folder, "regression", "train", (64, 128), leader_gate=settings)
    assert np.array_equal(gated.bands, first)
    expected = apply_bands(plain.frames.numpy(), first, settings.fill_dn)
    assert np.array_equal(gated.frames.numpy(), expected) and not np.array_equal(expected, plain.frames.numpy())
    with pytest.raises(ConfigError, match="--leader-gate masks the RN's input; the mcn sees whole frames"):
        TrainSettings("mcn", (str(folder),), leader_gate=True)


def test_the_gated_follower_masks_only_the_rns_input_and_runs_batched_as_alone():
    scenario_walk = next(p for p in protocol_logs("tune-v2", scale=0.2) if p.walk.split("/")[-1].startswith("curve"))
    scenario = dataclasses.replace(scenario_walk.scenario(), duration_s=4.0)
    follower = followers.make("followers.dnn.gated:DnnGatedFollower", release="v2")
    seen = []
    original = follower.net.infer_batch

    def spy(frames, windows, rn_frames=None):
        seen.append((np.array(frames), None if rn_frames is None else np.array(rn_frames)))
        return original(frames, windows, rn_frames)

    follower.net.infer_batch = spy
    run_episode(follower, scenario, 3)
    assert seen and all(rn is not None and rn.shape == frames.shape for frames, rn in seen)
    masked = [np.mean(rn == 0) - np.mean(frames == 0) for frames, rn in seen]
    assert np.median(masked) > 0.3  # most of each frame hidden from the RN, none from the MCN
    off = followers.make("followers.dnn.gated:DnnGatedFollower", release="v2", gate={"enabled": False})
    plain = followers.make("dnn-hierarchy-v2")
    a, b = (run_episode(f, scenario, 3) for f in (off, plain))  # the gate off is v2, step for step
    for column in ("cmd_steering", "cmd_throttle"):
        assert np.allclose(a.columns[column], b.columns[column])
    assert compute_metrics(a)["success"] == compute_metrics(b)["success"]
    # stepped together, each episode keeps its own gate: the same commands as alone
    make = lambda: followers.make("followers.dnn.gated:DnnGatedFollower", release="v2")  # noqa: E731
    together = run_batch(make, [(scenario, 3), (scenario, 4)], batch_size=2)
    for seed, batched in zip((3, 4), together):
        alone = run_episode(make(), scenario, seed)
        assert np.allclose(batched.columns["cmd_steering"], alone.columns["cmd_steering"], atol=1e-3)


def test_an_rn_trained_behind_the_gate_says_so_in_its_file(crossing_log, tmp_path):
    from eval.learning.train import Trainer
    from followers.netfiles import load_network

    folder, _ = crossing_log
    settings = TrainSettings("rn", (str(folder),), epochs=1, batch_size=8, samples_per_epoch=16, leader_gate=True)
    trainer = Trainer(settings, tmp_path / "rn", threads=1)
    trainer.fit()
    _, meta = load_network(tmp_path / "rn" / "rn.pt", "rn")
    assert meta["leader_gate"] is True
    assert trainer.samples.bands is not None and (trainer.samples.bands[:, 0] != -1).any()
