"""Detector v2: generated people, strip targets, loss, decoding, the people protocol, training, export, evaluation."""

from __future__ import annotations

import dataclasses
import json
import math
import subprocess
import sys

import numpy as np
import pytest
import torch

from eval.learning.drive_log import read_drive_log
from eval.learning.people_data import MIN_SEPARATION_M, TEST_APPEARANCE_SEEDS
from eval.learning.people_eval import match_people
from followers.vision.people_config import DESCRIPTOR_SIZE, PEOPLE_OUTPUTS, PeopleDetectorConfig
from followers.vision.people_detector import PersonOutput, decode_people, people_detections
from followers.vision.people_labels import IGNORED, NEGATIVE, POSITIVE, person_points, strip_targets
from followers.vision.people_net import PeopleDetectorNet, people_detector_loss
from vehicle_model.camera import StereoCamera
from vehicle_model.errors import ConfigError
from vehicle_model.pedestrian import APPEARANCES, appearance, generated_appearance, lookalike

CONFIG = PeopleDetectorConfig()
CAMERA = StereoCamera().scaled(128, 64)


@pytest.fixture(scope="module")
def people_data(tmp_path_factory):
    from eval.learning.protocols import people_protocol
    from eval.learning.recorder import record_protocol
    from vehicle_model.render import RenderSettings

    out = tmp_path_factory.mktemp("people")
    plans = people_protocol(1 / 16)
    plans = [dataclasses.replace(p, frames=48) for p in plans]
    record_protocol(out, plans, RenderSettings(), workers=1, protocol="people")
    return out


# -- generated people ---------------------------------------------------------------------------------------------

def test_a_generated_person_is_the_same_for_the_same_seed_and_differs_between_seeds():
    assert appearance("gen-12") == generated_appearance(12) == generated_appearance(12)
    assert generated_appearance(12) != generated_appearance(13)
    a = generated_appearance(12)
    assert 1.2 <= a.height_m <= 2.0 and all(0 <= c <= 255 for c in (*a.shirt_rgb, *a.trousers_rgb))


@pytest.mark.parametrize("base", ["A", "B", "gen-5", "gen-5~2"])
def test_a_lookalike_is_close_to_its_original_but_never_equal(base):
    original = appearance(base)
    for seed in range(20):
        twin = appearance(f"{base}~{seed}")
        gap = np.abs(np.subtract(twin.descriptor, original.descriptor))
        assert 0.0 < gap.max() <= 20 / 255 + 1e-9  # colour steps of 6-20, height 0.02-0.05 m (/2 in the descriptor)
        assert twin.shirt_rgb != original.shirt_rgb and twin.height_m != original.height_m
        assert twin == lookalike(original, seed)


@pytest.mark.parametrize("bad", ["Z", "gen-", "gen-x", "A~", "A~-1", "Q~3"])
def test_an_unknown_appearance_id_is_a_one_line_error_naming_it(bad):
    with pytest.raises(ConfigError, match="unknown pedestrian"):
        appearance(bad)


# -- targets ------------------------------------------------------------------------------------------------------

def _strip_of(u_px: float) -> int:
    return int(u_px // CONFIG.strip_px)


def test_a_person_straight_ahead_is_the_middle_strip_with_their_range_bearing_and_descriptor():
    look = APPEARANCES["A"]
    pose = np.array([[0.0, 0.0, 0.0]])
    mount = CAMERA.forward_offset_m
    xy = np.array([[[mount + 3.0, 0.0]]])
    rng_m, bearing, column = person_points(CAMERA, pose, xy, [look])
    assert rng_m[0, 0] == pytest.approx(3.0) and bearing[0, 0] == pytest.approx(0.0, abs=1e-12)
    assert column[0, 0] == pytest.approx(CAMERA.principal_point[0])  # the two eyes' columns average to cx
    out = strip_targets(CONFIG, np.array([[1.0]]), rng_m, bearing, column, np.array([look.descriptor]))
    k = _strip_of(CAMERA.principal_point[0])  # cx = 64 px: the border of strips 7 and 8, both taught the person
    for strip in (k - 1, k):
        assert out[0, strip, 0] == POSITIVE and out[0, strip, 1] == pytest.approx(math.log(3.0))
        assert out[0, strip, 3:] == pytest.approx(np.array(look.descriptor, dtype=np.float32))
    assert (np.delete(out[0, :, 0], [k - 1, k]) == NEGATIVE).all()


def test_a_person_inside_a_strip_teaches_it_and_the_neighbour_on_the_nearer_side():
    out = strip_targets(CONFIG, np.array([[1.0, 1.0]]), np.array([[2.0, 3.0]]), np.array([[0.1, -0.3]]),
                        np.array([[41.0, 94.5]]), np.zeros((2, DESCRIPTOR_SIZE), np.float32))
    # 41 px: strip 5 (40-48), 1 px in, so strip 4 too; 94.5 px: strip 11 (88-96), 6.5 px in, so strip 12 too
    assert set(np.flatnonzero(out[0, :, 0] == POSITIVE)) == {4, 5, 11, 12}


def test_a_person_off_axis_lands_in_the_strip_of_the_pinhole_column():
    look = APPEARANCES["B"]
    fwd, left = 4.0, 1.5
    xy = np.array([[[CAMERA.forward_offset_m + fwd, left]]])
    _, bearing, column = person_points(CAMERA, np.zeros((1, 3)), xy, [look])
    # the mean of the two eyes' columns: cx - fx * (left -+ baseline/2) / depth, depth along the pitched axis
    rise = look.detection_height_m - CAMERA.height_m
    depth = fwd * math.cos(CAMERA.pitch_rad) + rise * math.sin(CAMERA.pitch_rad)
    expected = CAMERA.principal_point[0] - CAMERA.fx_px * left / depth
    assert column[0, 0] == pytest.approx(expected, rel=1e-9) and bearing[0, 0] == pytest.approx(math.atan2(left, fwd))


def test_the_nearer_of_two_people_in_one_strip_is_its_target_and_a_partly_seen_one_is_ignored():
    fraction = np.array([[1.0, 1.0, 0.1]])
    rng_m, bearing = np.array([[5.0, 2.0, 3.0]]), np.array([[0.0, 0.01, 0.5]])
    column = np.array([[60.0, 61.0, 20.0]])
    descriptors = np.arange(3 * DESCRIPTOR_SIZE, dtype=np.float32).reshape(3, DESCRIPTOR_SIZE)
    out = strip_targets(CONFIG, fraction, rng_m, bearing, column, descriptors)
    k = _strip_of(60.0)  # 60 and 61 px: strip 7, past its middle, so strip 8 too
    for strip in (k, k + 1):
        assert out[0, strip, 0] == POSITIVE and out[0, strip, 1] == pytest.approx(math.log(2.0))
        assert out[0, strip, 3:] == pytest.approx(descriptors[1])
    assert out[0, _strip_of(20.0), 0] == IGNORED and out[0, _strip_of(20.0) + 1, 0] == IGNORED
    assert (out[0, :, 0] == POSITIVE).sum() == 2


def test_nobody_seen_is_every_strip_negative():
    out = strip_targets(CONFIG, np.zeros((2, 1)), np.full((2, 1), 3.0), np.zeros((2, 1)), np.full((2, 1), 64.0),
                        np.zeros((1, DESCRIPTOR_SIZE), np.float32))
    assert (out[..., 0] == NEGATIVE).all() and np.isnan(out[..., 1:]).all()


# -- loss ---------------------------------------------------------------------------------------------------------

def test_the_loss_is_the_strips_cross_entropy_plus_nll_and_descriptor_error_and_ignores_ignored_strips():
    k = CONFIG.columns
    outputs = torch.zeros(1, k, len(PEOPLE_OUTPUTS))
    targets = torch.full((1, k, 10), math.nan)
    targets[..., 0] = NEGATIVE
    targets[0, 3, 0], targets[0, 3, 1], targets[0, 3, 2] = POSITIVE, 2.0, 0.0
    targets[0, 3, 3:] = 0.5
    targets[0, 9, 0] = IGNORED
    # BCE(0, .) = log 2 on the 15 counted strips; NLL of a log-range error of 2 at sigma 1 and of 0 in bearing;
    # the descriptor's squared error 7 * 0.25 times its weight
    from followers.vision.people_net import DESCRIPTOR_WEIGHT
    expected = 15 * math.log(2) + 0.5 * 4 + math.log(2 * math.pi) + DESCRIPTOR_WEIGHT * 7 * 0.25
    assert float(people_detector_loss(outputs, targets)) == pytest.approx(expected, rel=1e-6)
    moved = outputs.clone()
    moved[0, 9, 0] = 7.0  # an ignored strip's logit changes nothing
    assert float(people_detector_loss(moved, targets)) == pytest.approx(expected, rel=1e-6)


def test_the_network_gives_one_row_per_strip_and_sees_each_frame_alone():
    torch.manual_seed(0)
    net = PeopleDetectorNet(CONFIG).eval()
    frames = torch.randint(0, 256, (3, 6, 64, 128), dtype=torch.uint8)
    with torch.inference_mode():
        batch, single = net(frames), net(frames[1:2])
    assert batch.shape == (3, CONFIG.columns, len(PEOPLE_OUTPUTS))
    assert torch.allclose(batch[1], single[0], atol=1e-5)


def test_a_strip_knows_where_it_lies_across_the_image():
    # a uniform frame gives every interior strip the same convolutional features: only the coordinate
    # channel tells the strips apart, and the bearing they report is absolute
    torch.manual_seed(0)
    net = PeopleDetectorNet(CONFIG).eval()
    frame = torch.full((1, 6, 64, 128), 120, dtype=torch.uint8)
    with torch.inference_mode():
        out = net(frame)[0]
        features = net.features(frame.float() / 255.0)
    assert torch.allclose(features[..., 6], features[..., 9])  # the trunk alone cannot tell strips 6 and 9 apart
    assert abs(float(out[6, 2] - out[9, 2])) > 1e-4


def test_a_config_whose_width_does_not_give_its_strips_is_refused():
    with pytest.raises(ConfigError, match="8 px per column"):
        PeopleDetectorConfig(input_hw=(64, 128), columns=12)


# -- decoding -----------------------------------------------------------------------------------------------------

def _raw(rows: dict[int, tuple[float, float, float]]) -> np.ndarray:
    raw = np.zeros((CONFIG.columns, len(PEOPLE_OUTPUTS)))
    raw[:, 0] = -10.0
    raw[:, 3:5] = math.log(0.05)
    for k, (logit, range_m, bearing) in rows.items():
        raw[k, :3] = logit, math.log(range_m), bearing
    return raw


def test_one_person_lighting_two_strips_is_one_detection_and_two_people_side_by_side_are_two():
    one = decode_people(_raw({6: (3.0, 2.0, 0.10), 7: (1.0, 2.05, 0.08)}), 0.5)
    assert [q.strip for q in one] == [6] and one[0].range_m == pytest.approx(2.0)
    two = decode_people(_raw({6: (3.0, 2.0, 0.10), 7: (1.0, 4.0, 0.08)}), 0.5)
    assert [q.strip for q in two] == [6, 7]
    assert decode_people(_raw({6: (-1.0, 2.0, 0.1)}), 0.5) == []


def test_detections_are_nearest_first_with_sigmas_and_descriptor_and_wide_ones_are_dropped():
    people = [PersonOutput(0.9, 4.0, 0.1, 0.2, 0.01, (0.1,) * 7, 5), PersonOutput(0.9, 2.0, -0.1, 0.1, 0.01,
                                                                                 (0.2,) * 7, 9),
              PersonOutput(0.9, 3.0, 0.0, 3.0, 0.01, (0.3,) * 7, 7)]
    out = people_detections(people, 1.5, max_relative_range_sigma=0.5)
    assert [d.range_m for d in out] == [2.0, 4.0] and out[0].descriptor == (0.2,) * 7 and out[0].stamp_s == 1.5


def test_matching_is_one_to_one_inside_the_gates():
    found = [PersonOutput(0.9, 2.0, 0.0, 0.1, 0.01, (0.0,) * 7, 8), PersonOutput(0.9, 2.1, 0.05, 0.1, 0.01,
                                                                                (0.0,) * 7, 9)]
    pairs = match_people(np.array([2.1, 9.0]), np.array([0.04, 0.0]), found)
    assert pairs == [(0, 1)]  # the far person is outside every gate; the near one takes the closer detection


# -- the protocol, training, export, evaluation ------------------------------------------------------------------

def test_the_people_protocol_keeps_its_test_people_apart_from_training_and_bodies_apart(people_data):
    manifest = json.loads((people_data / "manifest.json").read_text())
    assert {e["split"] for e in manifest["logs"]} == {"train", "test"}
    for entry in manifest["logs"]:
        log = read_drive_log(people_data / entry["file"], frames=False)
        seeds = [int(part) for who in (log.meta.pedestrian_id, *log.meta.other_ids)
                 for part in who.replace("gen-", "").split("~") if part.isdigit()]
        assert all((s >= TEST_APPEARANCE_SEEDS) == (entry["split"] == "test") for s in seeds), entry["file"]
        s = log.series
        xy = np.concatenate([s["pedestrian_pose"][:, None, :2], s["others_pose"][..., :2]], axis=1)
        present = np.concatenate([s["pedestrian_present"][:, None], s["others_present"]], axis=1)
        for n in range(len(log)):
            here = xy[n][present[n]]
            gaps = np.linalg.norm(here[:, None] - here[None, :], axis=2) + np.eye(len(here)) * 99
            assert len(here) < 2 or gaps.min() >= MIN_SEPARATION_M - 1e-9
        assert s["visible_fraction"].shape == (len(log), 1 + len(log.meta.other_ids))
        assert ((s["visible_fraction"] > 0) <= present).all()  # nobody absent is seen


def test_train_export_and_evaluate_end_to_end_through_the_cli(people_data, tmp_path):
    run = [sys.executable, "-m", "ftl"]
    done = subprocess.run(run + ["train", "detector-v2", "--data", str(people_data), "--out", str(tmp_path / "run"),
                                 "--epochs", "1", "--threads", "1"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    done = subprocess.run(run + ["export", "--detector", str(tmp_path / "run" / "detector-v2.pt"), "--out",
                                 str(tmp_path / "onnx")], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert json.loads((tmp_path / "onnx" / "export.json").read_text())["network"] == "detector-v2"
    done = subprocess.run(run + ["evaluate", "--detector", str(tmp_path / "onnx"), "--data", str(people_data),
                                 "--out", str(tmp_path / "eval"), "--json"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    result = json.loads((tmp_path / "eval" / "people-eval.json").read_text())
    assert result["frames"] == sum(e["frames"] for e in json.loads((people_data / "manifest.json").read_text())
                                   ["logs"] if e["split"] == "test")
    assert 0.0 <= result["exact_frames"] <= 1.0


def test_training_detector_v2_on_logs_without_people_labels_names_the_log(tmp_path):
    from eval.learning.drive_log import DriveLogMeta, DriveLogWriter
    from vehicle_model.render import RenderSettings

    settings = RenderSettings()
    with DriveLogWriter(tmp_path / "plain.h5", CAMERA, settings, DriveLogMeta("x", 0, "A", "none", 15.0)) as w:
        w.append(np.zeros((6, 64, 128), np.uint8), 0.0, 0.0, False, 0.0, (0, 0, 0), 0.0, (3, 0, 0), True)
    (tmp_path / "manifest.json").write_text(json.dumps({"logs": [{"file": "plain.h5", "split": "train",
                                                                 "dataset": "people"}]}))
    done = subprocess.run([sys.executable, "-m", "ftl", "train", "detector-v2", "--data", str(tmp_path), "--out",
                           str(tmp_path / "run")], capture_output=True, text=True)
    assert done.returncode != 0 and "plain.h5" in done.stderr and "visible_fraction" in done.stderr
    assert "Traceback" not in done.stderr
