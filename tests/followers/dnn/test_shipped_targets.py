"""The shipped compact networks meet the issue's targets on a freshly recorded held-out set.

The test split of the paper's protocol is recorded here, at a tenth of the
paper's frame counts (4 classifier logs, two of them hazy; 8 test laps), and
the shipped networks are scored as ``ftl evaluate`` scores them.
"""

from __future__ import annotations

import pytest

from eval.data.offline_eval import MCN_TARGET_ACCURACY, RN_TARGET_PCT, evaluate_mcn, evaluate_rn
from eval.data.record import paper_protocol, record_protocol
from followers.dnn.shipped import shipped
from followers.dnn.weights_io import load_network
from vehicle_model.render import RenderSettings


@pytest.fixture(scope="module")
def fresh_test_split(tmp_path_factory):
    out = tmp_path_factory.mktemp("held-out")
    plans = [p for p in paper_protocol(0.1) if p.split == "test"]
    record_protocol(out, plans, RenderSettings(), workers=2)
    return out


def test_shipped_mcn_accuracy_on_held_out_frames_including_haze(fresh_test_split):
    result = evaluate_mcn(load_network(shipped("mcn"), "mcn")[0], fresh_test_split)
    assert any(log["haze_per_m"] > 0 for log in result["per_log"])
    assert result["accuracy"] >= MCN_TARGET_ACCURACY, result["per_log"]


def test_shipped_rn_rmse_on_every_held_out_lap(fresh_test_split):
    result = evaluate_rn(load_network(shipped("rn"), "rn")[0], fresh_test_split)
    assert len(result["laps"]) == 8
    for lap in result["laps"]:
        assert lap["steering_rmse_pct"] <= RN_TARGET_PCT, lap["file"]
        assert lap["throttle_rmse_pct"] <= RN_TARGET_PCT, lap["file"]
