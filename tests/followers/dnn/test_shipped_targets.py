"""The shipped compact networks meet the issue's targets on a freshly recorded held-out set.

The test split of each release's protocol is recorded here, at a tenth of
its frame counts (4 classifier logs, two of them hazy; 8 test laps; v1: the
paper's protocol with expert-v1, v2: the extended protocol with expert-v2),
and the shipped networks are scored as ``ftl evaluate`` scores them.
"""

from __future__ import annotations

import pytest

from eval.learning.offline_eval import MCN_TARGET_ACCURACY, RN_TARGET_PCT, evaluate_mcn, evaluate_rn
from eval.learning.protocols import protocol_logs
from eval.learning.recorder import record_protocol
from followers.dnn.shipped import shipped
from followers.netfiles import load_network
from vehicle_model.render import RenderSettings


@pytest.fixture(scope="module", params=["v1", "v2"])
def release_and_split(request, tmp_path_factory):
    out = tmp_path_factory.mktemp(f"held-out-{request.param}")
    record_protocol(out, protocol_logs("paper" if request.param == "v1" else "extended", 0.1, "test"),
                    RenderSettings(), workers=2)
    return request.param, out


def test_shipped_mcn_accuracy_on_held_out_frames_including_haze(release_and_split):
    release, split = release_and_split
    result = evaluate_mcn(load_network(shipped("mcn", release=release), "mcn")[0], split)
    assert any(log["haze_per_m"] > 0 for log in result["per_log"])
    assert result["accuracy"] >= MCN_TARGET_ACCURACY, result["per_log"]


def test_shipped_rn_rmse_on_every_held_out_lap(release_and_split):
    release, split = release_and_split
    result = evaluate_rn(load_network(shipped("rn", release=release), "rn")[0], split)
    assert len(result["laps"]) == 8
    for lap in result["laps"]:
        assert lap["steering_rmse_pct"] <= RN_TARGET_PCT, lap["file"]
        assert lap["throttle_rmse_pct"] <= RN_TARGET_PCT, lap["file"]
