"""HDF5 drive logs: round trip, interrupted writes, corrupted and foreign files; the protocol."""

from __future__ import annotations

import json
import os
import select
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from eval.learning.drive_log import DriveLogError, DriveLogMeta, DriveLogWriter, read_drive_log
from eval.learning.protocols import PAPER_COUNTS, paper_protocol
from ftl import main
from vehicle_model.camera import StereoCamera
from vehicle_model.render import RenderSettings

SETTINGS = RenderSettings(height_px=16, width_px=32)
CAMERA = StereoCamera().scaled(32, 16)
META = DriveLogMeta("lap-ccw-12-v1", 3, "B", "expert-v1", 15.0)


def write_log(path: Path, n: int, complete: bool = True) -> list[tuple]:
    rng = np.random.default_rng(0)
    rows = []
    writer = DriveLogWriter(path, CAMERA, SETTINGS, META, flush_every=4)
    for k in range(n):
        row = (rng.integers(0, 256, (6, 16, 32), dtype=np.uint8), float(k - 5), float(k), bool(k % 3),
               k / 15, (k * 0.1, 0.0, 0.01 * k), 1.0, (2.0 + k * 0.1, 0.0, 0.0), True)
        writer.append(*row)
        rows.append(row)
    writer.close(complete=complete)
    return rows


def test_round_trip_writes_and_rereads_every_field(tmp_path):
    rows = write_log(tmp_path / "drive.h5", 10)
    log = read_drive_log(tmp_path / "drive.h5")
    assert log.complete and len(log) == 10 and log.meta == META
    assert log.camera == CAMERA and log.settings == SETTINGS
    np.testing.assert_array_equal(log.frames, np.stack([r[0] for r in rows]))
    np.testing.assert_array_equal(log.steering, [r[1] for r in rows])
    np.testing.assert_array_equal(log.pedestrian_visible, [r[3] for r in rows])
    np.testing.assert_allclose(log.series["vehicle_pose"], [r[5] for r in rows])
    assert not (tmp_path / "drive.h5.partial").exists()
    with h5py.File(tmp_path / "drive.h5") as f:
        assert f["frames"].chunks == (1, 6, 16, 32) and f["frames"].compression == "lzf"


def test_an_unfinished_log_stays_partial_and_says_so(tmp_path):
    write_log(tmp_path / "drive.h5", 6, complete=False)
    assert not (tmp_path / "drive.h5").exists()
    log = read_drive_log(tmp_path / "drive.h5.partial")
    assert not log.complete and len(log) == 6


WRITER = textwrap.dedent("""
    import sys, time, numpy as np
    from eval.learning.drive_log import DriveLogMeta, DriveLogWriter
    from vehicle_model.camera import StereoCamera
    from vehicle_model.render import RenderSettings
    w = DriveLogWriter(sys.argv[1], StereoCamera().scaled(32, 16), RenderSettings(height_px=16, width_px=32),
                       DriveLogMeta("s-v1", 0, "A", "expert-v1", 15.0), flush_every=5)
    k = 0
    while True:
        w.append(np.full((6, 16, 32), k % 256, np.uint8), 0.0, 0.0, True, k / 15, (0, 0, 0), 0.0, (1, 0, 0), True)
        k += 1
        if k % 5 == 0:
            print(k, flush=True)
        time.sleep(0.002)
""")


def test_a_writer_killed_mid_drive_leaves_a_log_readable_up_to_its_last_flush(tmp_path):
    path = tmp_path / "drive.h5"
    proc = subprocess.Popen([sys.executable, "-c", WRITER, str(path)], stdout=subprocess.PIPE, text=True)
    flushed, deadline = 0, time.monotonic() + 60
    while flushed < 40:
        ready, _, _ = select.select([proc.stdout], [], [], max(deadline - time.monotonic(), 0.0))
        if not ready:
            proc.kill()
            pytest.fail("the writer printed no progress for 60 s")
        flushed = int(proc.stdout.readline())
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    log = read_drive_log(tmp_path / "drive.h5.partial")
    assert not log.complete
    assert 40 <= len(log) <= flushed + 5
    # frames are in order and intact up to the last flush
    np.testing.assert_array_equal(log.frames[:, 0, 0, 0], np.arange(len(log)) % 256)


def test_corrupted_foreign_and_missing_files_are_named(tmp_path):
    write_log(tmp_path / "good.h5", 8)
    data = (tmp_path / "good.h5").read_bytes()
    (tmp_path / "cut.h5").write_bytes(data[: len(data) // 3])
    with pytest.raises(DriveLogError, match=r"cut.h5: not a readable HDF5 drive log"):
        read_drive_log(tmp_path / "cut.h5")
    with h5py.File(tmp_path / "foreign.h5", "w") as f:
        f["x"] = np.arange(3)
    with pytest.raises(DriveLogError, match=r"foreign.h5: not a follow-the-leader drive log"):
        read_drive_log(tmp_path / "foreign.h5")
    (tmp_path / "text.h5").write_text("hello")
    with pytest.raises(DriveLogError, match=r"text.h5: not a readable HDF5 drive log"):
        read_drive_log(tmp_path / "text.h5")
    with pytest.raises(DriveLogError, match=r"nowhere.h5: no such drive log"):
        read_drive_log(tmp_path / "nowhere.h5")
    with h5py.File(tmp_path / "good.h5", "a") as f:
        del f["throttle"]
    with pytest.raises(DriveLogError, match=r"good.h5: drive log lacks the dataset 'throttle'"):
        read_drive_log(tmp_path / "good.h5")


def test_the_protocol_has_the_papers_structure_and_counts_at_scale_one():
    plans = paper_protocol(1.0)
    train_reg = [p for p in plans if p.dataset == "regression" and p.split == "train"]
    train_cls = [p for p in plans if p.dataset == "classifier" and p.split == "train"]
    assert len(train_reg) == PAPER_COUNTS["regression_train_logs"] == 18
    assert len(train_cls) == PAPER_COUNTS["classifier_train_logs"] == 16
    assert sum(p.frames for p in train_reg) == pytest.approx(PAPER_COUNTS["regression_train_frames"], rel=0.01)
    assert sum(p.frames for p in train_cls) == pytest.approx(PAPER_COUNTS["classifier_train_frames"], rel=0.01)
    laps = [p for p in train_reg if p.direction in ("cw", "ccw")]
    for ped in "AB":
        for direction in ("cw", "ccw"):
            assert sorted(p.clock for p in laps if p.pedestrian_id == ped and p.direction == direction) == [3, 6, 9, 12]
            held_out = [p for p in plans if p.split == "test" and p.dataset == "regression"
                        and p.pedestrian_id == ped and p.direction == direction]
            assert len(held_out) == 2
    assert {p.haze_per_m > 0 for p in train_cls} == {True, False}
    test_cls = [p for p in plans if p.dataset == "classifier" and p.split == "test"]
    assert len(test_cls) / (len(test_cls) + len(train_cls)) == pytest.approx(0.2)
    assert len({p.name for p in plans}) == len(plans) and len({p.seed for p in plans}) == len(plans)


def test_a_small_protocol_run_writes_the_manifest_and_resumes(tmp_path, capsys):
    args = ["record", "--protocol", "paper", "--out", str(tmp_path), "--scale", "0.006", "--workers", "1"]
    assert main(args) == 0
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    assert len(manifest["logs"]) == len(paper_protocol(0.006)) == 46
    assert manifest["totals"]["regression_train_logs"] == 18 and manifest["totals"]["classifier_train_logs"] == 16
    for entry in manifest["logs"]:
        log = read_drive_log(tmp_path / entry["file"], frames=False)
        assert log.complete and len(log) == entry["frames"] >= 8
        assert log.meta.pedestrian_id == entry["pedestrian"]
    # classifier logs hold both classes; the laps see the pedestrian most of the time
    cls = [e for e in manifest["logs"] if e["dataset"] == "classifier"]
    assert all(0 < e["visible_frames"] < e["frames"] for e in cls)
    out = capsys.readouterr().out
    assert "31,440" in out and "13,639" in out
    before = {p.name: p.stat().st_mtime_ns for p in tmp_path.glob("*.h5")}
    assert main(args) == 0
    assert "already complete, skipped" in capsys.readouterr().err
    assert {p.name: p.stat().st_mtime_ns for p in tmp_path.glob("*.h5")} == before


def test_ftl_show_writes_a_contact_sheet_and_a_gif(tmp_path):
    write_log(tmp_path / "drive.h5", 12)
    assert main(["show", str(tmp_path / "drive.h5"), "--out", str(tmp_path / "pics")]) == 0
    assert (tmp_path / "pics" / "drive.contact.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (tmp_path / "pics" / "drive.gif").read_bytes()[:6] in (b"GIF89a", b"GIF87a")


def test_ftl_show_on_a_bad_file_exits_2_with_the_file_named(tmp_path):
    (tmp_path / "bad.h5").write_text("not hdf5")
    out = subprocess.run([sys.executable, "-m", "ftl", "show", str(tmp_path / "bad.h5")],
                         capture_output=True, text=True)
    assert out.returncode == 2 and "bad.h5: not a readable HDF5 drive log" in out.stderr
    assert "Traceback" not in out.stderr


def test_other_people_round_trip_and_a_row_must_hold_each_of_them(tmp_path):
    meta = DriveLogMeta("crossing-v1", 1, "A", "expert-v2", 15.0, ("C", "A-lookalike"))
    frame = np.zeros((6, 16, 32), np.uint8)
    with DriveLogWriter(tmp_path / "drive.h5", CAMERA, SETTINGS, meta, flush_every=2) as writer:
        for k in range(3):
            writer.append(frame, 0.0, 0.0, True, k / 15, (0.0, 0.0, 0.0), 0.0, (2.0, 0.0, 0.0), True,
                          ((1.0, 3.0 - k, -1.5, True), (4.0, k, 0.5, k < 2)))
        with pytest.raises(ValueError, match="this log holds 2 other people, a row gave 1"):
            writer.append(frame, 0.0, 0.0, True, 1.0, (0.0, 0.0, 0.0), 0.0, (2.0, 0.0, 0.0), True,
                          ((1.0, 3.0, 0.0, True),))
    log = read_drive_log(tmp_path / "drive.h5")
    assert log.meta == meta and len(log) == 3
    np.testing.assert_array_equal(log.series["others_pose"][:, 0, 1], [3.0, 2.0, 1.0])
    np.testing.assert_array_equal(log.series["others_present"], [[True, True], [True, True], [True, False]])


def test_a_schema_1_log_reads_as_a_drive_with_the_leader_alone():
    # written by the code before other people existed (commit 168ca14): 5 frames
    log = read_drive_log(Path(__file__).parents[2] / "data" / "drive-log-schema1.h5")
    assert log.complete and len(log) == 5 and log.meta.other_ids == ()
    assert log.series["others_pose"].shape == (5, 0, 3) and log.series["others_present"].shape == (5, 0)
    np.testing.assert_array_equal(log.steering, np.arange(5.0))
