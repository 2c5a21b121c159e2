"""The run log off the loop's thread: a bounded queue, a writer thread, dropped records counted, a disk floor.

The loop hands each record to :meth:`QueuedLog.write` and goes on.  Per-tick
records wait in a queue of ``max_records``; when the writer falls behind
(a slow disk, a loaded machine) the newest that do not fit are dropped and
counted by topic.  Events (a record class with ``EVENT``: swaps, watchdog
trips, e-stops, ``/meta``) never are: they wait in their own queue, which the
writer empties first.  Below ``min_free_bytes`` free on the log's disk the
camera's frames are not logged (counted as ``paused``; everything else is)
until the disk has twice the floor free again; the loop never waits.  The
counts are in :attr:`QueuedLog.dropped` and the run's summary.
"""

from __future__ import annotations

import collections
import queue
import shutil
import threading
import time
from typing import Any

from onboard.records import CameraFrameRecord, Record
from onboard.runlog import RunLog

#: End-of-tick marker on the queue (the writer flushes chunks and rotates segments when it reaches one).
_END_TICK = object()
#: Free disk below which camera frames are not logged, bytes (default).
MIN_FREE_BYTES = 512 * 1024 * 1024
DISK_CHECK_S = 1.0


class QueuedLog:
    """A :class:`~onboard.runlog.RunLog` written by its own thread (the same ``write``/``end_tick``/``close``).

    Parameters
    ----------
    log
        The run log to write.
    max_records
        Per-tick records that may wait (about 10 per tick: a second at 15 Hz and then some).
    min_free_bytes
        The disk floor below which camera frames are not logged, bytes.
    """

    def __init__(self, log: RunLog, max_records: int = 512, min_free_bytes: int = MIN_FREE_BYTES) -> None:
        self.log, self.min_free_bytes = log, min_free_bytes
        self._ticks: queue.Queue[Any] = queue.Queue(maxsize=max_records)
        self._events: collections.deque[Record] = collections.deque()
        self._wake = threading.Event()
        self._closing = False
        self.dropped: collections.Counter[str] = collections.Counter()
        self.images_paused = False
        self.error: BaseException | None = None
        self._disk_checked = 0.0
        self._check_disk()
        self._thread = threading.Thread(target=self._run, daemon=True, name="run-log")
        self._thread.start()

    @property
    def path(self) -> Any:
        """The run's first file."""
        return self.log.path

    def _check_disk(self) -> None:
        free = shutil.disk_usage(self.log.path.parent).free
        if self.images_paused:
            self.images_paused = free < 2 * self.min_free_bytes
        else:
            self.images_paused = free < self.min_free_bytes
        self._disk_checked = time.monotonic()

    def write(self, record: Record) -> None:
        """Queue one record (the loop's thread; never blocks)."""
        if record.EVENT:
            self._events.append(record)
        elif isinstance(record, CameraFrameRecord) and self.images_paused:
            self.dropped["paused " + record.TOPIC] += 1
        else:
            try:
                self._ticks.put_nowait(record)
            except queue.Full:
                self.dropped[record.TOPIC] += 1
        self._wake.set()

    def end_tick(self) -> None:
        """Mark the tick's end (the writer closes chunks and segments on time); checks the disk every second."""
        try:
            self._ticks.put_nowait(_END_TICK)
        except queue.Full:
            pass
        if time.monotonic() - self._disk_checked >= DISK_CHECK_S:
            self._check_disk()

    def _drain_once(self) -> bool:
        wrote = False
        while self._events:
            self.log.write(self._events.popleft())
            wrote = True
        try:
            item = self._ticks.get_nowait()
        except queue.Empty:
            return wrote
        if item is _END_TICK:
            self.log.end_tick()
        else:
            self.log.write(item)
        return True

    def _run(self) -> None:
        try:
            while True:
                if not self._drain_once():
                    if self._closing:
                        return
                    self._wake.wait(0.05)
                    self._wake.clear()
        except BaseException as err:  # noqa: BLE001 - kept, and raised by close() on the loop's thread
            self.error = err

    def close(self) -> None:
        """Write what waits, finish the log.

        Raises
        ------
        BaseException
            What the writer thread failed with, if it did.
        """
        self._closing = True
        self._wake.set()
        self._thread.join()
        if self.error is None:
            while self._drain_once():
                pass
        self.log.close()
        if self.error is not None:
            raise self.error
