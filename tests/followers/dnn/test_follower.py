"""dnn-hierarchy-v1 with its shipped networks: closed loop, mode recording, the ONNX backend and export."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import followers
from eval.episode.runner import run_episode
from eval.episode.scenarios import get_scenario
from eval.learning.drive_log import read_drive_log
from followers.dnn.backends import OnnxHierarchy, TorchHierarchy
from followers.dnn.export import export_hierarchy
from followers.dnn.shipped import RELEASES, WEIGHTS_DIR, shipped, shipped_onnx
from followers.netfiles import load_network
from vehicle_model.errors import ConfigError, DataFileError


def test_shipped_networks_load_with_their_provenance():
    assert RELEASES == ("v1", "v2", "v3")
    for release in RELEASES:
        for kind in ("mcn", "rn"):
            net, meta = load_network(shipped(kind, release=release), kind)
            assert net.config.input_hw == (64, 128)
            assert meta["epochs"] >= 1 and "data" in meta
    for release in ("v2", "v3"):
        assert load_network(shipped("rn", release=release), "rn")[1]["throttle_label"] == "signed-brake"
        assert (WEIGHTS_DIR / f"MODEL_CARD-{release}.md").is_file()
    assert (WEIGHTS_DIR / "MODEL_CARD.md").is_file()
    with pytest.raises(ConfigError, match="unknown network release 'v9'"):
        shipped("mcn", release="v9")


def test_a_network_file_of_the_wrong_kind_or_format_is_refused(tmp_path):
    with pytest.raises(ConfigError, match="holds an MCN, expected an RN"):
        load_network(shipped("mcn"), "rn")
    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"not a network")
    with pytest.raises(DataFileError, match="not a readable network file"):
        load_network(bad)


def test_the_follower_drives_a_lap_and_records_its_modes():
    follower = followers.make("dnn-hierarchy-v1")
    traj = run_episode(follower, get_scenario("lap-ccw-12"), seed=0)
    assert traj.modes == ("track", "rn-search", "sweep", "stop", "hold")  # v1 never holds (no brake_below_rc)
    assert np.all(np.isfinite(traj.columns["cmd_steering"]))
    assert (traj.columns["mode"] == 0).mean() > 0.5  # the MCN sees the pedestrian most of a lap


def test_after_the_pedestrian_vanishes_the_follower_sweeps_and_stops():
    # v2's MCN: v1's sees phantom pedestrians in the empty scene on this seed (through onnxruntime; through
    # torch, whose outputs differ by ~1e-7, it happens not to), which keeps resetting the sweep's clock
    follower = followers.make("dnn-hierarchy-v2", supervisor={"sweep_timeout_s": 2.0})
    traj = run_episode(follower, get_scenario("vanish"), seed=0)
    gone = ~traj.ped_present
    modes = np.array(traj.modes)[traj.columns["mode"]]
    assert gone.any() and set(modes[gone]) >= {"sweep", "stop"}
    assert traj.columns["cmd_estop"][modes == "stop"].all()


@pytest.fixture(scope="module")
def recorded_frames(tiny_protocol):
    return read_drive_log(tiny_protocol / "test-regression-cw-12-A.h5").frames


def test_onnx_export_matches_torch_on_recorded_frames(tmp_path, recorded_frames):
    worst = export_hierarchy(shipped("mcn"), shipped("rn"), tmp_path, recorded_frames)
    assert max(worst.values()) < 1e-4
    info = json.loads((tmp_path / "export.json").read_text())
    assert info["input_hw"] == [64, 128] and info["sequence_frames"] == 5
    torch_net, onnx_net = TorchHierarchy(shipped("mcn"), shipped("rn")), OnnxHierarchy(tmp_path)
    for frame in recorded_frames:
        a, b = torch_net.infer(frame), onnx_net.infer(frame)
        assert a[0] == b[0]
        assert abs(a[1] - b[1]) < 1e-2 and abs(a[2] - b[2]) < 1e-2  # RC units


def test_onnx_graphs_take_a_batch_and_old_fixed_batch_exports_still_do(tmp_path, recorded_frames):
    export_hierarchy(shipped("mcn"), shipped("rn"), tmp_path)
    torch_net = TorchHierarchy(shipped("mcn"), shipped("rn"))
    frames = recorded_frames[:4]
    reference = torch_net.infer_batch(frames, [torch_net.new_window() for _ in frames])
    for folder in (tmp_path, shipped_onnx("v1")):  # dynamic batch; the v1 export has a batch of 1
        onnx_net = OnnxHierarchy(folder)
        got = onnx_net.infer_batch(frames, [onnx_net.new_window() for _ in frames])
        assert np.array_equal(got[0], reference[0])
        assert np.allclose(got[1], reference[1], atol=1e-2) and np.allclose(got[2], reference[2], atol=1e-2)


@pytest.mark.parametrize("release", RELEASES)
def test_the_shipped_onnx_export_is_current(recorded_frames, release):
    onnx_net = OnnxHierarchy(shipped_onnx(release))
    torch_net = TorchHierarchy(shipped("mcn", release=release), shipped("rn", release=release))
    for frame in recorded_frames[:10]:
        a, b = torch_net.infer(frame), onnx_net.infer(frame)
        assert a[0] == b[0] and abs(a[1] - b[1]) < 1e-2 and abs(a[2] - b[2]) < 1e-2


def test_the_onnx_backend_drives_the_same_episode():
    scenario = get_scenario("stop-and-go")
    a = run_episode(followers.make("dnn-hierarchy-v1"), scenario, seed=1)
    b = run_episode(followers.make("dnn-hierarchy-v1", backend="onnx"), scenario, seed=1)
    # Closed loop amplifies the backends' ~1e-5 differences: stop-and-go seed 1 drifts apart
    # after about 4 s (step 63), so only the first 4 s are compared step by step.
    steps = 60
    assert np.allclose(a.columns["cmd_steering"][:steps], b.columns["cmd_steering"][:steps], atol=0.05)
    assert np.allclose(a.columns["cmd_throttle"][:steps], b.columns["cmd_throttle"][:steps], atol=0.05)
    assert np.array_equal(a.columns["mode"][:steps], b.columns["mode"][:steps])
    assert len(b) == len(a) and np.isfinite(b.columns["cmd_steering"]).all()


def test_streaming_frames_of_the_wrong_size_are_refused():
    net = TorchHierarchy(shipped("mcn"), shipped("rn"))
    with pytest.raises(ConfigError, match=r"frames of shape \(6, 64, 128\)"):
        net.infer(np.zeros((6, 96, 160), np.uint8))
    with pytest.raises(ConfigError, match="backend must be one of"):
        followers.make("dnn-hierarchy-v1", backend="tensorrt")


def test_the_onnx_backend_runs_without_importing_torch():
    code = ("import sys, numpy as np, followers; from followers.check import random_observation; "
            "from vehicle_model.camera import StereoCamera; "
            "f = followers.make('dnn-hierarchy-v1', backend='onnx'); f.reset(0); "
            "cam = StereoCamera().scaled(128, 64); rng = np.random.default_rng(0); "
            "[f.act(random_observation(rng, k / 15, f.sensors, cam)) for k in range(5)]; "
            "print('torch' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


@pytest.mark.parametrize("params, message", [
    ({"mcn_weights": "mcn.pt"}, "mcn_weights and rn_weights are network files for backend 'torch'"),
    ({"backend": "torch", "onnx_dir": "export/"}, "onnx_dir is an export folder for backend 'onnx'"),
])
def test_model_files_of_the_other_backend_are_refused_not_ignored(params, message):
    with pytest.raises(ConfigError, match=message):
        followers.check_params("dnn-hierarchy-v2", params)
