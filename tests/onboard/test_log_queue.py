"""The run log behind its queue: a writer that falls behind drops per-tick records (counted) but never an event,
the camera pauses below the disk floor, and what was written reads back whole."""

from __future__ import annotations

import time

from onboard.log_queue import QueuedLog
from onboard.records import CameraFrameRecord, EstopEvent, ModeRecord, SwapEvent
from onboard.runlog import RunLog, read_run


class SlowDiskLog(RunLog):
    """A real run log on a disk that takes 2 ms a write (a loaded SD card)."""

    def write(self, record):
        time.sleep(0.002)
        super().write(record)


def test_a_writer_behind_drops_per_tick_records_counted_and_never_an_event(tmp_path):
    log = QueuedLog(SlowDiskLog(tmp_path / "run.mcap"), max_records=20)
    ticks, events = 600, 0
    for k in range(ticks):  # far faster than the disk: the loop never waits
        log.write(ModeRecord(tick=k, t_s=k / 15, mode="follow", follower="x", follower_mode="y"))
        if k % 20 == 0:
            log.write(SwapEvent(tick=k, t_s=k / 15, event="requested", to="mpc-v1", reason=""))
            log.write(EstopEvent(tick=k, t_s=k / 15, event="latched", cause="operator"))
            events += 1
        log.end_tick()
    log.close()
    records = read_run(tmp_path / "run.mcap")
    assert len(records["/events/swap"]) == events and len(records["/events/estop"]) == events
    written = len(records["/mode"])
    assert log.dropped["/mode"] > 0 and written + log.dropped["/mode"] == ticks
    assert [m.tick for m in records["/mode"]] == sorted(m.tick for m in records["/mode"])


def test_below_the_disk_floor_the_camera_pauses_and_everything_else_is_logged(tmp_path):
    log = QueuedLog(RunLog(tmp_path / "run.mcap"), min_free_bytes=1 << 62)  # more than any disk has free
    assert log.images_paused
    for k in range(30):
        log.write(CameraFrameRecord(tick=k, t_s=k / 15, data=b"\xff\xd8 not really a jpeg", format="jpeg"))
        log.write(ModeRecord(tick=k, t_s=k / 15, mode="follow", follower="x", follower_mode="y"))
        log.end_tick()
    log.close()
    records = read_run(tmp_path / "run.mcap")
    assert records["/camera/left"] == [] and len(records["/mode"]) == 30
    assert log.dropped == {"paused /camera/left": 30}


def test_with_room_on_the_disk_frames_are_logged(tmp_path):
    log = QueuedLog(RunLog(tmp_path / "run.mcap"), min_free_bytes=0)
    log.write(CameraFrameRecord(tick=3, t_s=0.2, data=b"jpeg bytes", format="jpeg"))
    log.close()
    (frame,) = read_run(tmp_path / "run.mcap")["/camera/left"]
    assert (frame.tick, frame.data, frame.format) == (3, b"jpeg bytes", "jpeg") and abs(frame.t_s - 0.2) < 1e-9
