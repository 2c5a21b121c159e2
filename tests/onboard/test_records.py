"""The onboard runtime's typed records: schemas derived from the dataclasses, every record of a real run valid
against its schema, a reader that refuses malformed messages and unknown versions, and logs made before the
schema version existed still read."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import jsonschema
import pytest

from eval.episode.metrics import compute_metrics
from onboard.eval_adapter import trajectory_from_run
from onboard.records import (
    FOXGLOVE_RECORDS,
    RECORDS,
    SCHEMA_VERSION,
    CameraFrameRecord,
    MetaRecord,
    ModeRecord,
    ShadowRecord,
    TruthRecord,
)
from onboard.runlog import RunLog, read_messages, read_run
from vehicle_model.errors import DataFileError
from vehicle_model.pedestrian import PedestrianState
from vehicle_model.sensors import VehicleTruth

DATA = Path(__file__).resolve().parents[1] / "data"
#: A 2-second run of pursuit-kf-v1 on the simulated car, logged by the runtime before records had a version.
V1_LOG = DATA / "onboard-run-v1.mcap"
#: The same with version 2 (before /link carried the board's applied pulses and sequence number).
V2_LOG = DATA / "onboard-run-v2.mcap"
#: The same with version 3 (before the board reported its wheel encoder).
V3_LOG = DATA / "onboard-run-v3.mcap"


def test_every_schema_is_closed_and_requires_every_field():
    for topic, cls in RECORDS.items():
        schema = cls.json_schema()
        assert schema["additionalProperties"] is False and set(schema["required"]) == set(schema["properties"])
        assert {"tick", "t_s"} <= set(schema["properties"]), topic
    assert "target_gap_m" in MetaRecord.json_schema()["properties"]
    truth = TruthRecord.json_schema()["properties"]
    assert truth["vehicle"]["additionalProperties"] is False and "steer_rad" in truth["vehicle"]["required"]


def test_every_record_of_a_real_run_is_valid_against_its_schema(tmp_path):
    from onboard.calibration import Calibration
    from onboard.link import SerialLink
    from onboard.runtime import Onboard, OnboardSettings
    from onboard.simcar import SimCar
    from onboard.sources import SimCameraSource

    path = tmp_path / "run.mcap"
    with SimCar("lap-ccw-12", 0) as car:
        link = SerialLink(car.serial_port, Calibration(), auto_arm=True)
        source = SimCameraSource(car.socket_path)
        log = RunLog(path)
        onboard = Onboard(source, link, "pursuit-kf-v1", settings=OnboardSettings(safety="none"), log=log,
                          meta={"scenario": "lap-ccw-12"}, keep_records=True)
        onboard.run(2.0, [(0.5, "l-psi-v1")])
        log.close()
        link.close()
        source.close()
    messages = read_messages(path)
    assert {"/meta", "/mode", "/command", "/truth", "/observation", "/link", "/timing", "/events/swap"} <= \
        {topic for topic, found in messages.items() if found}
    for topic, found in messages.items():
        if topic in FOXGLOVE_RECORDS:
            continue  # protobuf, Foxglove's own schemas: decoded and checked below
        validator = jsonschema.Draft202012Validator(RECORDS[topic].json_schema())
        for message in found:
            validator.validate(message)
    assert messages["/meta"][0]["schema_version"] == SCHEMA_VERSION
    records = read_run(path)
    assert [r.tick for r in records["/mode"]] == sorted(r.tick for r in records["/mode"])
    # the log shows that what the board applied is what was sent: /link pairs each tick's sequence number with
    # the pulses on /command, and the board's telemetry names the number and pulses it applies
    command_at = {command.tick: command for command in records["/command"]}
    sent = {link.seq_sent: (command_at[link.tick].steering_us, command_at[link.tick].throttle_us)
            for link in records["/link"]}
    applied = [(link.board_seq, (link.applied_steering_us, link.applied_throttle_us)) for link in records["/link"]
               if link.board_state == "running"]
    assert len(applied) > 20 and all(sent[seq] == pulses for seq, pulses in applied)

    def dump(by_topic):  # as JSON: NaN (no detection) equals itself there; times to the ns the MCAP holds
        return json.dumps({topic: [{**r.to_json(), "t_s": round(r.t_s, 6)} for r in by_topic[topic]]
                           for topic in records if topic != CameraFrameRecord.TOPIC})
    assert dump(records) == dump(onboard.memory)  # the scene too, through protobuf and back
    # the camera's frames: JPEGs of the car's left eye, one a tick it had a frame, each tick's number kept
    import cv2
    import numpy as np

    frames = records[CameraFrameRecord.TOPIC]
    ticks = [o.tick for o in records["/observation"] if o.frame]
    assert [f.tick for f in frames] == ticks and len(ticks) > 20
    image = cv2.imdecode(np.frombuffer(frames[-1].data, np.uint8), cv2.IMREAD_COLOR)
    assert frames[-1].format == "jpeg" and image.shape == (64, 128, 3) and image.std() > 5  # a scene, not blank
    scene = records["/scene"][-1]
    assert [p.role for p in scene.people] == ["leader"] and len(scene.track) > 5  # pursuit's tracker's estimates
    leader, truth = scene.people[0], records["/truth"][-1]
    assert math.hypot(leader.forward_m, leader.left_m) == pytest.approx(
        math.hypot(truth.pedestrian.x - truth.vehicle.x, truth.pedestrian.y - truth.vehicle.y), abs=0.5)


def test_a_log_made_before_the_schema_version_still_reads_and_converts():
    messages = read_messages(V1_LOG)
    assert "schema_version" not in messages["/meta"][0]  # the committed file really is of the old layout
    records = read_run(V1_LOG)
    assert records["/meta"][0].schema_version == 1 and records["/meta"][0].scenario == "lap-ccw-12"
    trajectory = trajectory_from_run(records)
    assert len(trajectory.columns["t_s"]) >= 20 and trajectory.follower_id == "pursuit-kf-v1"
    assert compute_metrics(trajectory)["collisions"] == 0


def test_a_version_2_log_reads_with_the_link_fields_it_lacks_as_unknown():
    messages = read_messages(V2_LOG)
    assert messages["/meta"][0]["schema_version"] == 2 and "board_seq" not in messages["/link"][0]
    records = read_run(V2_LOG)
    link = records["/link"][-1]
    assert (link.board_seq, link.applied_throttle_us, link.resyncs) == (-1, -1, 0)
    assert link.frames_sent == messages["/link"][-1]["frames_sent"] > 20
    assert compute_metrics(trajectory_from_run(records))["collisions"] == 0


def test_a_version_3_log_reads_without_an_encoder():
    messages = read_messages(V3_LOG)
    assert messages["/meta"][0]["schema_version"] == 3 and "odo_edges" not in messages["/link"][0]
    assert "odometry" not in messages["/observation"][0]
    records = read_run(V3_LOG)
    assert (records["/link"][-1].odo_edges, records["/link"][-1].odo_period_us) == (-1, -1)
    observation = records["/observation"][-1]
    assert observation.odometry == "source" and math.isnan(observation.distance_m)
    assert observation.speed_mps == messages["/observation"][-1]["speed_mps"] > 0
    assert compute_metrics(trajectory_from_run(records))["collisions"] == 0


def test_a_log_of_an_unknown_version_is_refused_naming_it(tmp_path):
    path = tmp_path / "future.mcap"
    log = RunLog(path)
    log.write(MetaRecord(tick=0, t_s=0.0, car="sim", rate_hz=15.0, seed=0, target_gap_m=1.0, scenario="",
                         schema_version=99))
    log.close()
    with pytest.raises(DataFileError, match="schema version 99"):
        read_run(path)


@pytest.mark.parametrize("change, message", [
    ({"colour": "red"}, r"unknown field\(s\) \['colour'\]"),
    ({"mode": None}, r"/mode.mode: expected str"),
    ({"tick": 1.5}, r"/mode.tick: expected int"),
])
def test_the_reader_refuses_a_malformed_message_naming_the_field(change, message):
    good = ModeRecord(tick=1, t_s=0.1, mode="follow", follower="x", follower_mode="track").to_json()
    assert ModeRecord.from_json(good) == ModeRecord(1, 0.1, "follow", "x", "track")
    with pytest.raises(DataFileError, match=message):
        ModeRecord.from_json({**good, **change})
    with pytest.raises(DataFileError, match=r"missing field\(s\) \['follower'\]"):
        ModeRecord.from_json({k: v for k, v in good.items() if k != "follower"})


def test_nested_records_and_zenoh_keys_round_trip():
    truth = TruthRecord(3, 0.2, VehicleTruth(1.0, 2.0, 0.1, 0.5, 0.0, 0.02),
                        PedestrianState(3.0, 2.0, 0.0, 1.2, True, 2.1))
    assert TruthRecord.from_json(json.loads(json.dumps(truth.to_json()))) == truth
    assert ShadowRecord(0, 0.0, "mpc-v1", 1.0, 2.0, "track").zenoh_key("car7") == "ftl/car7/follower/mpc-v1/shadow"
    assert ModeRecord(0, 0.0, "follow", "x", "y").zenoh_key("car7") == "ftl/car7/state"
    assert TruthRecord.ZENOH_KEY is None


def test_a_run_without_ground_truth_imports_with_its_truth_metrics_nan_and_named(tmp_path):
    from eval.episode.metrics import METRICS
    from tests.onboard.test_loop_logic import car

    onboard, _, _ = car(keep_records=False)
    log = RunLog(tmp_path / "car.mcap")
    onboard.log = log
    onboard.sinks.insert(0, log.write)
    onboard.run(3.0)
    log.close()
    done = subprocess.run([sys.executable, "-m", "ftl", "import-onboard", str(tmp_path / "car.mcap"), "--json"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    assert result["trajectory"] is None and set(result["no_ground_truth"]) | {
        "steering_rate_rms", "emergency_stop", "compute_ms_p50", "compute_ms_p99", "deadline_misses",
        "safety_interventions", "safety_brakes"} == set(METRICS)
    assert all(result[name] is None or math.isnan(result[name]) for name in result["no_ground_truth"])
    assert result["compute_ms_p50"] > 0 and result["emergency_stop"] is False  # (a fake clock: no misses to count)
    assert result["deadline_misses"] == sum(c.compute_s > 1 / 15 for c in read_run(tmp_path / "car.mcap")
                                             ["/follower/command"])
    assert "collisions" in result["no_ground_truth"] and "success" in result["no_ground_truth"]
    text = subprocess.run([sys.executable, "-m", "ftl", "import-onboard", str(tmp_path / "car.mcap")],
                          capture_output=True, text=True, timeout=120)
    assert text.returncode == 0 and "no ground truth in this log" in text.stdout and "success" in text.stdout
    assert not (tmp_path / "car.npz").exists()
