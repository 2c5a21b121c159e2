"""The TTC brake on the car: detector v2 in its own watched worker, the brake itself in the loop.

The safety filter must not depend on a follower's internals (the DNN
followers keep no tracker), so it has its own perception: a worker process
runs detector v2 (onnxruntime, one thread) on the runtime's camera frames and
sends back every person it finds; the loop feeds the newest of those, the
car's odometry and the follower's command to :class:`followers.safety.ttc.TTCBrake`
each tick, after the follower and before the mux.  It can only cut the
throttle or brake, never steer; its brake is the ESC's brake pulse without
the e-stop flag (the board does not latch it: the follower drives again once
the danger has passed, where an e-stop would wait for the operator).  A filter that is stale (no detections for
``max_age_ticks``: a worker still loading, hung or too slow) or dead brakes:
the car does not drive without its safety filter.  A source without frames
(a replay of detections only) feeds the filter the source's own detections.
"""

from __future__ import annotations

import multiprocessing as mp
import time
import traceback
from dataclasses import dataclass
from typing import Any

import numpy as np

from followers.safety.ttc import Intervention, TTCBrake, TTCSettings, overrule
from vehicle_model.actuators import Command
from vehicle_model.sensors import Detection, Observation

#: The threshold on detector v2's person probability (the vision-v2 followers' default).
THRESHOLD = 0.5


@dataclass(frozen=True)
class Seen:
    """Worker -> loop: the people of tick ``k``'s frame (taken at ``t_s``), and the detector's time, s."""

    k: int
    t_s: float
    detections: tuple[Detection, ...]
    compute_s: float


def _serve(conn: Any, detector: str, threads: int) -> None:
    """The worker: load detector v2, then answer frames until the pipe closes."""
    from vehicle_model.threads import limit_threads

    limit_threads(threads)
    try:
        from followers.vision.people_detector import load_people_detector, people_detections

        net = load_people_detector(detector, threads)
        conn.send("ready")
    except BaseException as err:  # noqa: B036 - the loop brakes on a filter that cannot start
        conn.send(f"failed: {type(err).__name__}: {err}")
        return
    while True:
        try:
            message = conn.recv()
        except EOFError:
            return
        if message is None:
            return
        k, t_s, frame = message
        started = time.perf_counter()
        try:
            (people,) = net.detect_people(frame[None], THRESHOLD)
            conn.send(Seen(k, t_s, tuple(people_detections(people, t_s)), time.perf_counter() - started))
        except BaseException as err:  # noqa: B036
            conn.send(f"failed: {type(err).__name__}: {err}\n{traceback.format_exc(limit=2)}")
            return


class SafetyWorker:
    """The detector-v2 worker process of the car's safety filter."""

    def __init__(self, detector: str = "shipped", threads: int = 1) -> None:
        ctx = mp.get_context("spawn")
        self._conn, child = ctx.Pipe(duplex=True)
        self.process = ctx.Process(target=_serve, args=(child, detector, threads), daemon=True, name="safety-ttc")
        self.process.start()
        child.close()
        self.ready = False
        self.error: str | None = None
        self.in_flight: int | None = None
        self.latest: Seen | None = None

    def poll(self) -> None:
        """Collect what the worker sent."""
        try:
            while self._conn.poll(0):
                message = self._conn.recv()
                if message == "ready":
                    self.ready = True
                elif isinstance(message, Seen):
                    self.latest, self.in_flight = message, None
                else:
                    self.error = str(message)
        except (EOFError, OSError):
            if self.error is None:
                self.error = f"the safety filter's worker died (exit code {self.process.exitcode})"
        if self.error is None and not self.process.is_alive():
            self.error = f"the safety filter's worker died (exit code {self.process.exitcode})"

    def submit(self, k: int, t_s: float, frame: np.ndarray) -> None:
        """Hand over tick ``k``'s frame, unless the last one is still being looked at."""
        if not self.ready or self.in_flight is not None or self.error is not None:
            return
        try:
            self._conn.send((k, t_s, frame))
            self.in_flight = k
        except (BrokenPipeError, OSError):
            self.error = "the safety filter's worker died"

    def stop(self) -> None:
        """End the worker (killed if it does not end in a second)."""
        try:
            self._conn.send(None)
        except (BrokenPipeError, OSError):
            pass
        self.process.join(timeout=1.0)
        if self.process.is_alive():
            self.process.kill()
            self.process.join()


@dataclass(frozen=True)
class Decision:
    """What the filter did on one tick (``limit``: throttle cut; ``brake``: the runtime sends the brake pulse), why."""

    action: str
    reason: str
    cause: str
    ttc_s: float = float("nan")
    forward_m: float = float("nan")


class OnboardSafety:
    """The runtime's TTC brake (:class:`followers.safety.ttc.TTCBrake`) fed by its own detector-v2 worker.

    Parameters
    ----------
    max_age_ticks
        Detections older than this many ticks make the filter stale: it brakes.
    detector
        ``"shipped"`` or an export folder of detector v2.
    settings
        The brake's thresholds.
    """

    def __init__(self, max_age_ticks: int = 3, detector: str = "shipped",
                 settings: TTCSettings | None = None) -> None:
        self.max_age_ticks = max_age_ticks
        self.worker = SafetyWorker(detector)
        self.brake = TTCBrake(settings)
        self._fed: int | None = None
        self._danger: Intervention | None = None  # of the newest detections fed

    def step(self, k: int, obs: Observation | None, command: Command) -> tuple[Command, Decision | None]:
        """Tick ``k``: hand the frame on, filter the follower's ``command`` with the newest detections."""
        worker = self.worker
        worker.poll()
        if obs is not None and obs.stereo_frame is not None:
            worker.submit(k, obs.t_s, obs.stereo_frame)
        if worker.error is not None:
            return Command(command.steering, 0.0), Decision("brake", "dead", worker.error.splitlines()[0])
        seen = worker.latest
        if obs is not None and obs.stereo_frame is None:  # no camera: the source's detections
            seen = Seen(k, obs.t_s, obs.detections, 0.0)
        if seen is None or k - seen.k > self.max_age_ticks:
            cause = "loading detector v2" if not worker.ready else f"no detections for {self.max_age_ticks} ticks"
            return Command(command.steering, 0.0), Decision("brake", "stale", cause)
        if self._fed != seen.k:  # new detections: a new assessment (the same ones stand for every later command)
            speed = obs.odometry.speed_mps if obs is not None else 0.0
            yaw_rate = obs.odometry.yaw_rate_radps if obs is not None else 0.0
            self._danger, self._fed = self.brake.danger(seen.t_s, speed, seen.detections, yaw_rate), seen.k
        _, why = overrule(self._danger, command)
        if why is None:
            return command, None
        # the brake is the link's unlatched brake pulse (the runtime sends it), not the follower's e-stop flag
        return Command(command.steering, 0.0), Decision(why.action, why.reason, why.cause, why.ttc_s, why.forward_m)

    def close(self) -> None:
        """Stop the worker."""
        self.worker.stop()
