"""The camera packing, the drive-log replay, and the MCAP run log (rotation, a crash mid-write)."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from onboard.eval_adapter import ReplaySource
from onboard.records import ModeRecord
from onboard.runlog import RunLog, read_run, segment_path
from onboard.sources import pack_side_by_side
from vehicle_model.errors import DataFileError, LinkError


def test_a_side_by_side_image_packs_like_the_renderers_frames():
    rng = np.random.default_rng(0)
    left, right = rng.integers(0, 256, (2, 128, 256, 3), dtype=np.uint8)
    frame = pack_side_by_side(np.concatenate([left, right], axis=1), 64, 128)
    assert frame.shape == (6, 64, 128) and frame.dtype == np.uint8

    def reference(eye_bgr):  # 2x2 area average, BGR -> RGB, channels first
        mean = eye_bgr.astype(float).reshape(64, 2, 128, 2, 3).mean(axis=(1, 3))
        return np.transpose(mean[:, :, ::-1], (2, 0, 1))

    assert np.abs(frame[:3] - reference(left)).max() <= 1
    assert np.abs(frame[3:] - reference(right)).max() <= 1
    with pytest.raises(LinkError, match="side-by-side"):
        pack_side_by_side(np.zeros((10, 11, 3), np.uint8), 64, 128)


def test_a_drive_log_replays_its_frames_with_detections_from_its_poses(tiny_protocol):
    from eval.learning.drive_log import read_drive_log

    path = sorted(tiny_protocol.glob("**/*.h5"))[0]
    log = read_drive_log(path)
    source = ReplaySource(path)
    seen = []
    while not source.finished:
        message = source.poll()
        if message is not None:
            seen.append(message)
        time.sleep(0.01)
    assert [m.k for m in seen] == list(range(len(log)))  # real time, nothing skipped at this pace
    i = len(seen) // 2
    assert np.array_equal(seen[i].observation.stereo_frame, log.frames[i])
    cam = log.camera
    x, y, yaw = log.series["vehicle_pose"][i]
    px, py, _ = log.series["pedestrian_pose"][i]
    det = seen[i].observation.detection
    if det is not None:
        fwd, lft = cam.relative(x, y, yaw, px, py)
        assert (det.range_m, det.bearing_rad) == pytest.approx(tuple(float(v) for v in cam.range_bearing(fwd, lft)))
    assert seen[i].observation.odometry.speed_mps == pytest.approx(log.series["vehicle_speed"][i])


def test_the_run_log_rotates_and_reads_back_every_segment_in_order(tmp_path):
    log = RunLog(tmp_path / "run.mcap", flush_s=0.05, rotate_s=0.2)
    for tick in range(60):
        log.write(ModeRecord(tick=tick, t_s=tick * 0.01, mode="follow", follower="x", follower_mode="y"))
        log.end_tick()
        time.sleep(0.01)
    log.close()
    assert segment_path(tmp_path / "run.mcap", 2).exists()
    assert [m.tick for m in read_run(tmp_path / "run.mcap")["/mode"]] == list(range(60))
    with pytest.raises(DataFileError, match="exists"):
        RunLog(tmp_path / "run.mcap")


WRITER = """
import sys, time
from onboard.records import ModeRecord
from onboard.runlog import RunLog
log = RunLog(sys.argv[1], flush_s=0.1)
tick = 0
while True:
    log.write(ModeRecord(tick=tick, t_s=0.0, mode="follow", follower="x", follower_mode="y"))
    log.end_tick()
    print(tick, flush=True)
    tick += 1
    time.sleep(1 / 15)
"""


def test_a_run_killed_mid_write_reads_back_up_to_about_a_second_before(tmp_path):
    path = tmp_path / "crash.mcap"
    writer = subprocess.Popen([sys.executable, "-c", WRITER, str(path)], stdout=subprocess.PIPE, text=True)
    time.sleep(2.5)
    writer.send_signal(signal.SIGKILL)
    written = [int(line) for line in writer.stdout.read().split()]
    writer.wait()
    ticks = [m.tick for m in read_run(path)["/mode"]]
    assert ticks == list(range(len(ticks)))
    assert written[-1] - ticks[-1] <= 15 + 2     # at most about a second lost


def test_a_file_that_is_not_a_run_log_is_named(tmp_path):
    bad = tmp_path / "x.mcap"
    bad.write_text("hello")
    with pytest.raises(DataFileError, match="not an MCAP file"):
        read_run(bad)
