"""dnn-hierarchy-v3 ships the networks its compute kept: the base arm's kept DAgger round (docs/dnn-v3/)."""

from __future__ import annotations

import json
from pathlib import Path

import followers
from followers.dnn.shipped import WEIGHTS_DIR, shipped, shipped_onnx

KEPT = Path(__file__).parents[3] / "docs" / "dnn-v3" / "dagger-base" / "best"


def test_the_shipped_files_are_the_kept_rounds_networks():
    kept = json.loads((KEPT / "best.json").read_text())
    assert kept["kept"] is True and kept["episodes"] == 420  # chosen on tune-v2/val's 420 episodes
    for kind in ("mcn", "rn"):
        assert shipped(kind, release="v3").read_bytes() == (KEPT / f"{kind}.pt").read_bytes(), kind
    export = json.loads((shipped_onnx("v3") / "export.json").read_text())
    assert max(export["max_abs_difference"].values()) < 1e-4


def test_the_release_is_registered_with_v2s_supervisor_and_its_card():
    v2, v3 = followers.spec("dnn-hierarchy-v2"), followers.spec("dnn-hierarchy-v3")
    assert v3.entry_point == v2.entry_point and v3.kwargs["release"] == "v3"
    assert v3.kwargs["supervisor"] == v2.kwargs["supervisor"]
    card = (WEIGHTS_DIR / "MODEL_CARD-v3.md").read_text()
    assert "tune-v2/val" in card and "test-v2" in card
