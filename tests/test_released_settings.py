"""Released follower ids never change: every pinned field keeps its value and default, and a new field passes
only if the id's commands are still the pinned ones (tests/data/released-settings.json; tools.snapshot_settings)."""

from __future__ import annotations

import dataclasses
import json

import pytest

import followers
from tools.snapshot_settings import SNAPSHOT, builtin_ids, differences, flat_settings, released

PINNED = json.loads(SNAPSHOT.read_text())


def test_every_released_id_is_pinned():
    assert sorted(set(builtin_ids()) - set(PINNED)) == [], "pin new releases: python -m tools.snapshot_settings"


@pytest.mark.parametrize("follower_id", sorted(PINNED))
def test_a_released_ids_settings_are_what_was_released(follower_id):
    pinned = PINNED[follower_id]
    current = flat_settings(followers.make(follower_id).settings)
    broken, added = differences(pinned, current)
    assert broken == [], f"{follower_id} changed a released field: register a new version instead"
    if added:  # a new field's default must reproduce the released behaviour
        assert released(follower_id)["trace_sha256"] == pinned["trace_sha256"], \
            f"{follower_id}: new field(s) {added} change its commands"


def test_the_comparison_sees_a_changed_a_removed_and_a_new_field():
    pinned = {"settings": flat_settings(followers.make("pid-gap-v1").settings), "trace_sha256": ""}
    changed = dataclasses.replace(followers.make("pid-gap-v1").settings, target_gap_m=1.7)
    broken, added = differences(pinned, flat_settings(changed))
    assert broken == ["target_gap_m: released 1.0, now 1.7"] and added == []
    current = {k: v for k, v in pinned["settings"].items() if k != "target_gap_m"} | {"new_gain": 2.0}
    broken, added = differences(pinned, current)
    assert broken == ["target_gap_m: released 1.0, now gone"] and added == ["new_gain"]
