"""The tune-v2 recording protocol: expert-v3 through every walk of tune-v2/train, other people and all."""

from __future__ import annotations

import pytest

from eval.episode.suites import RESERVED_SEED_MIN, HeldOutError, get_suite
from eval.learning import BOTH
from eval.learning.drive_log import read_drive_log
from eval.learning.protocols import protocol_logs, suite_walk_scenario
from eval.learning.recorder import record_protocol
from tools.record_summary import family_of, summarise
from vehicle_model.render import RenderSettings


def test_it_drives_expert_v3_through_every_train_walk_and_reads_no_test_suite():
    plans = protocol_logs("tune-v2")
    walks = [p for p in plans if p.walk]
    train = get_suite("tune-v2/train")[0].documents("train")
    assert sorted(p.walk for p in walks) == sorted(f"tune-v2/train/{d['name']}" for d in train)
    assert all(p.split == "train" and p.dataset == BOTH and p.driver == "expert-v3" for p in walks)
    assert sum(p.explore for p in walks) == len(walks) // 2
    assert {p.driver for p in plans} == {"expert-v3"}
    assert all(p.seed < RESERVED_SEED_MIN for p in plans)
    assert {p.split for p in plans if not p.walk} == {"train", "test"}  # the paper's classifier logs, test laps
    # a walk's log is its whole duration at 15 Hz
    duration = {f"tune-v2/train/{d['name']}": d["duration_s"] for d in train}
    assert all(p.frames == round(duration[p.walk] * 15) for p in walks)
    with pytest.raises(HeldOutError, match="held-out test suite test-v2"):
        suite_walk_scenario(f"test-v2/test/{get_suite('test-v2')[0].documents('test')[0]['name']}")


def test_a_people_walk_records_every_person_beside_the_leader(tmp_path):
    plans = protocol_logs("tune-v2", scale=0.02)
    chosen = [next(p for p in plans if p.walk.split("/")[-1].startswith(family)) for family in ("crossing", "curve")]
    manifest = record_protocol(tmp_path, chosen, RenderSettings(), protocol="tune-v2")
    assert {log["file"] for log in manifest["logs"]} == {f"{p.name}.h5" for p in chosen}
    people, alone = (read_drive_log(tmp_path / f"{p.name}.h5", frames=False) for p in chosen)
    assert people.complete and len(people) == chosen[0].frames
    assert people.meta.follower_id == "expert-v3" and people.meta.scenario_id.startswith("crossing-")
    assert len(people.meta.other_ids) == 1 and people.meta.other_ids[0].endswith("-lookalike")
    assert people.series["others_pose"].shape == (len(people), 1, 3) and people.series["others_present"].any()
    assert alone.meta.other_ids == () and alone.series["others_pose"].shape == (len(alone), 0, 3)
    # tools.record_summary reads the same folder by family: the curve holds nobody else, the crossing its other
    rows = {r["family"]: r for r in summarise(tmp_path)}
    assert set(rows) == {"crossing", "curve", "all"}
    assert rows["curve"]["others_seen"] == 0 and rows["curve"]["people_frames"] == len(alone)
    assert rows["all"]["frames"] == len(people) + len(alone) == rows["all"]["people_frames"]
    assert rows["crossing"]["others_seen"] <= len(people)


def test_a_log_name_tells_its_family():
    assert family_of("train-both-crossing-3009.h5") == "crossing"
    assert family_of("train-both-clutter-bare-3101.h5") == "clutter-bare"
    assert family_of("train-classifier-v3-stand-12-A-haze.h5") == "stand"
    assert family_of("test-regression-v3-ccw-9-B.h5") == "ccw"


def test_a_folder_without_a_manifest_is_one_line(tmp_path, capsys):
    from tools.record_summary import main

    assert main([str(tmp_path)]) == 2
    assert capsys.readouterr().err.strip() == (f"record_summary: {tmp_path / 'manifest.json'}: not a recording's "
                                               f"manifest ([Errno 2] No such file or directory: "
                                               f"'{tmp_path / 'manifest.json'}')")
