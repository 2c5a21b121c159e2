"""The stereo detector: its labels, its loss, training through the shared machinery, export, run time, bad input."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest
import torch

from eval.learning.detector_data import record_detector_log, visible_label
from eval.learning.samples import load_samples
from eval.learning.train import Trainer, TrainSettings
from followers.vision.config import DetectorConfig
from followers.vision.detector import CameraDetector, decode_outputs, load_detector
from followers.vision.export import export_detector
from followers.vision.labels import detector_targets
from followers.vision.net import DetectorNet, detector_loss
from vehicle_model.camera import StereoCamera
from vehicle_model.errors import ConfigError, DataFileError, ObservationError
from vehicle_model.pedestrian import PedestrianState


@pytest.fixture(scope="module")
def tiny_detector_data(tmp_path_factory):
    from eval.learning.protocols import detector_protocol
    from eval.learning.recorder import record_protocol
    from vehicle_model.render import RenderSettings

    out = tmp_path_factory.mktemp("detector")
    record_protocol(out, detector_protocol(0.02), RenderSettings(), workers=1, protocol="detector")
    return out


def test_targets_are_the_camera_geometry_of_the_logged_poses():
    cam = StereoCamera()
    vehicle = np.array([[1.0, 2.0, 0.3], [0.0, 0.0, 0.0]])
    pedestrian = np.array([[4.0, 3.5, 0.0], [-3.0, 0.0, 0.0]])
    out = detector_targets(cam, vehicle, pedestrian, np.array([True, False]))
    mx, my = 1.0 + cam.forward_offset_m * math.cos(0.3), 2.0 + cam.forward_offset_m * math.sin(0.3)
    dx, dy = 4.0 - mx, 3.5 - my
    assert out[0, 0] == 1.0 and out[0, 1] == pytest.approx(math.log(math.hypot(dx, dy)), abs=1e-6)
    assert out[0, 2] == pytest.approx(math.atan2(dy, dx) - 0.3, abs=1e-6)
    assert out[1, 0] == 0.0 and np.isnan(out[1, 1:]).all()


def test_the_loss_is_cross_entropy_plus_the_gaussian_nll():
    outputs = torch.tensor([[0.0, 1.0, 0.1, 0.0, 0.0], [0.0, 5.0, 5.0, 0.0, 0.0]])
    targets = torch.tensor([[1.0, 1.0 + 2.0, 0.1, ], [0.0, math.nan, math.nan]])
    # in view: BCE(0, 1) = log 2; NLL of an error of 2 at sigma 1 = 0.5 * 4 + 0.5 log(2 pi), bearing 0.5 log(2 pi)
    # not in view: BCE(0, 0) = log 2 and no likelihood; batch mean over both frames
    expected = math.log(2) + (2.0 + math.log(2 * math.pi)) / 2
    assert float(detector_loss(outputs, targets)) == pytest.approx(expected, rel=1e-6)


def test_the_likelihood_pulls_the_predicted_sigma_to_the_rms_of_the_errors():
    errors = torch.tensor([0.3, -0.1, 0.2, -0.4])
    log_sigma = torch.zeros(1, requires_grad=True)
    optimizer = torch.optim.Adam([log_sigma], lr=0.05)
    for _ in range(600):
        optimizer.zero_grad()
        out = torch.stack([torch.zeros(4), errors, torch.zeros(4), log_sigma.expand(4), torch.zeros(4)], dim=1)
        target = torch.stack([torch.ones(4), torch.zeros(4), torch.zeros(4)], dim=1)
        detector_loss(out, target).backward()
        optimizer.step()
    assert math.exp(log_sigma.item()) == pytest.approx(float(errors.pow(2).mean().sqrt()), rel=1e-3)


def test_recorded_labels_follow_the_recorders_visibility(tiny_detector_data):
    from eval.learning.drive_log import read_drive_log

    log = read_drive_log(sorted(tiny_detector_data.glob("det-train-*.h5"))[0])
    s = log.series
    for i in range(len(log)):
        ped = PedestrianState(*s["pedestrian_pose"][i], 0.0, bool(s["pedestrian_present"][i]))
        assert visible_label(log.camera, *s["vehicle_pose"][i], ped, log.meta.pedestrian_id) == \
            bool(s["pedestrian_visible"][i])
    assert 0 < s["pedestrian_visible"].mean() < 1


def test_the_protocol_is_deterministic_in_its_seed(tmp_path):
    from eval.learning.drive_log import read_drive_log
    from vehicle_model.render import RenderSettings

    a = read_drive_log(record_detector_log(tmp_path / "a.h5", "B", 5, 40, RenderSettings()))
    b = read_drive_log(record_detector_log(tmp_path / "b.h5", "B", 5, 40, RenderSettings()))
    assert np.array_equal(a.frames, b.frames) and np.array_equal(a.series["pedestrian_pose"],
                                                                 b.series["pedestrian_pose"])


def test_training_lowers_the_loss_and_resume_equals_an_uninterrupted_run(tiny_detector_data, tmp_path):
    settings = TrainSettings("detector", str(tiny_detector_data), epochs=2, batch_size=16)
    whole = Trainer(settings, tmp_path / "whole")
    path = whole.fit()
    rows = (tmp_path / "whole" / "train.csv").read_text().splitlines()[1:]
    assert float(rows[1].split(",")[1]) < float(rows[0].split(",")[1])
    half = Trainer(TrainSettings("detector", str(tiny_detector_data), epochs=1, batch_size=16), tmp_path / "half")
    half.fit()
    resumed = Trainer(settings, tmp_path / "half")
    resumed.fit(resume=True)
    for a, b in zip(whole.net.state_dict().values(), resumed.net.state_dict().values()):
        assert torch.equal(a, b)
    assert path.name == "detector.pt"
    samples = load_samples(str(tiny_detector_data), "detector", "train", (64, 128))
    assert len(samples) == len(whole.ends)  # every log of the split, one frame per sample


def test_the_onnx_export_matches_torch_and_runs_without_torch(tmp_path):
    from followers.netfiles import save_network

    torch.manual_seed(0)
    net_path = save_network(tmp_path / "detector.pt", DetectorNet(DetectorConfig()))
    difference = export_detector(net_path, tmp_path / "onnx")
    assert difference < 1e-4
    code = ("import sys, numpy as np; from followers.vision.detector import CameraDetector; "
            f"d = CameraDetector({str(tmp_path / 'onnx')!r}); "
            "out = d.detect(np.zeros((2, 6, 64, 128), np.uint8)); print(len(out), 'torch' in sys.modules)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.split() == ["2", "False"]


def test_decoded_outputs_are_probabilities_ranges_and_sigmas():
    (out,) = decode_outputs(np.array([[0.0, math.log(2.5), 0.2, math.log(0.04), math.log(0.01)]]))
    assert out.p_in_view == pytest.approx(0.5) and out.range_m == pytest.approx(2.5)
    assert out.range_sigma_m == pytest.approx(0.1) and out.bearing_sigma_rad == pytest.approx(0.01)


def test_bad_detector_input_is_named(tmp_path):
    from followers.dnn.shipped import shipped_onnx

    with pytest.raises(ConfigError, match="does not exist"):
        load_detector(str(tmp_path / "nowhere"))
    with pytest.raises(DataFileError, match="not a detector export"):
        CameraDetector(tmp_path)
    with pytest.raises(DataFileError, match="holds an export of"):
        CameraDetector(shipped_onnx("v2"))
    (tmp_path / "export.json").write_text('{"network": "detector", "config": {}}')
    with pytest.raises(DataFileError, match="lacks detector.onnx"):
        CameraDetector(tmp_path)
    (tmp_path / "detector.onnx").write_bytes(b"not onnx")
    with pytest.raises(DataFileError, match="not a readable ONNX graph"):
        CameraDetector(tmp_path)
    detector = load_detector("shipped")
    with pytest.raises(ObservationError, match=r"takes \(B, 6, 64, 128\) uint8 frames"):
        detector.raw(np.zeros((1, 6, 96, 160), np.uint8))


def test_the_cli_refuses_a_missing_detector_with_exit_2(tmp_path):
    done = subprocess.run([sys.executable, "-m", "ftl", "evaluate", "--detector", str(tmp_path / "x"),
                           "--data", str(tmp_path), "--out", str(tmp_path / "out")], capture_output=True, text=True)
    assert done.returncode == 2 and "does not exist" in done.stderr and "Traceback" not in done.stderr
    assert not (tmp_path / "out").exists()


def test_a_detection_the_detector_is_unsure_of_is_dropped():
    detector = load_detector("shipped")
    frame = np.zeros((6, 64, 128), np.uint8)
    out = detector.detect(frame[None])[0]
    kept = detector.detection(frame, 1.0, 0.0)
    assert kept is not None and kept.range_sigma_m == pytest.approx(out.range_sigma_m)
    assert detector.detection(frame, 1.0, 0.0, max_relative_range_sigma=0.5 * out.range_sigma_m / out.range_m) is None
    assert detector.detection(frame, 1.0, 0.0, max_bearing_sigma_rad=0.5 * out.bearing_sigma_rad) is None
    assert detector.detection(frame, 1.0, min(1.0, out.p_in_view + 1e-9)) is None


@pytest.mark.parametrize("params, message", [
    ({"in_view_threshold": 2}, r"MpcVisionSettings.in_view_threshold must be in \(0, 1\), got 2"),
    ({"detector_threads": 0}, r"detector_threads must be an integer >= 1, got 0"),
    ({"max_bearing_sigma_rad": -1.0}, r"max_bearing_sigma_rad must be > 0"),
])
def test_a_sweep_spec_with_a_bad_perception_setting_is_refused_when_it_is_read(tmp_path, params, message):
    from eval.sweep.spec import load_spec

    spec = tmp_path / "spec.yaml"
    spec.write_text(f"name: bad\nfollowers: [{{id: mpc-vision-v1, params: {params!r}}}]\n"
                    "scenarios: [vanish]\nseeds: [0]\n".replace("'", ""))
    with pytest.raises(ConfigError, match=message):
        load_spec(spec)
