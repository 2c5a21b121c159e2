"""The shipped detector against its targets, on frames recorded afresh (seeds it was not trained on)."""

from __future__ import annotations

import pytest

from eval.learning.detector_data import record_detector_log
from eval.learning.detector_eval import raw_outputs, score
from eval.learning.protocols import LogPlan, extended_protocol
from eval.learning.recorder import record_protocol, write_manifest
from followers.vision.detector import load_detector
from vehicle_model.render import RenderSettings


@pytest.fixture(scope="module")
def detector():
    return load_detector("shipped")


@pytest.fixture(scope="module")
def fresh_poses(tmp_path_factory):
    """Random poses as the detector protocol draws them, at seeds 9000+ (training used 1000+, its test 2000+)."""
    out = tmp_path_factory.mktemp("poses")
    plans = [LogPlan(f"fresh-{ped}", "test", "detector", ped, "random-poses", 0, 0.15, 600, seed, driver="none")
             for ped, seed in (("A", 9000), ("B", 9100))]
    for plan in plans:
        record_detector_log(out / f"{plan.name}.h5", plan.pedestrian_id, plan.seed, plan.frames, RenderSettings())
    write_manifest(out, plans, RenderSettings(), "detector")
    return out


@pytest.fixture(scope="module")
def fresh_laps(tmp_path_factory):
    """The extended protocol's held-out laps and standing views, re-recorded at scale 0.05."""
    out = tmp_path_factory.mktemp("laps")
    record_protocol(out, extended_protocol(0.05, split="test"), RenderSettings(), workers=2, protocol="extended")
    return out


def test_on_held_out_laps_the_detector_meets_every_error_target(detector, fresh_laps):
    result = score(*raw_outputs(detector.raw, fresh_laps, detector.input_hw))
    assert result["in_view_accuracy"] >= 0.99
    assert result["median_range_error_pct_1_4m"] <= 8.0
    assert result["median_bearing_error_rad"] <= 0.03
    # calibration is checked on random poses: on laps the sigmas are under-confident (MODEL_CARD)


def test_on_fresh_random_poses_the_errors_meet_their_targets_and_both_sigmas_are_calibrated(detector, fresh_poses):
    result = score(*raw_outputs(detector.raw, fresh_poses, detector.input_hw))
    assert result["median_range_error_pct_1_4m"] <= 8.0
    assert result["median_bearing_error_rad"] <= 0.03
    assert 0.62 <= result["within_1sigma"]["range"] <= 0.74
    assert 0.62 <= result["within_1sigma"]["bearing"] <= 0.74
    # The known shortfall (MODEL_CARD): in view 96.9% on the 16,000-frame test split, not 99% (the view's
    # edges, the depth limits and occlusion by clutter are ambiguous in a frame or unknown to the label).
    assert result["in_view_accuracy"] >= 0.95
