"""A follower in its own process: built, warmed up and run off the loop.

Each follower the runtime drives or shadows lives in a worker process (the
``spawn`` start method), so building it (a casadi solver, a network load),
its first inference and a slow or hung ``act`` never hold the loop's
interpreter; a hung worker is killed.  The loop hands it at most one
observation at a time and never blocks on it: :meth:`FollowerProcess.submit`
refuses while the previous observation is unanswered.
"""

from __future__ import annotations

import math
import multiprocessing as mp
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

from onboard.clock import MONOTONIC, Clock
from vehicle_model.actuators import Command
from vehicle_model.errors import FollowerError
from vehicle_model.sensors import Observation, Sensor


@dataclass(frozen=True)
class FollowerInfo:
    """What the loop needs to know of a built follower."""

    id: str
    sensors: frozenset[Sensor]
    modes: tuple[str, ...]
    control_rate_hz: float
    target_gap_m: float
    frame_size: tuple[int, int] | None
    build_s: float


@dataclass(frozen=True)
class Result:
    """A follower's answer to tick ``k``'s observation, and its track of the leader for the live view.

    ``track``: the follower's recent estimates of the leader's position in the camera mount's frame
    (``(forward, left)``, m, oldest first; empty for a follower that keeps none, :func:`leader_track`).
    """

    k: int
    command: Command
    mode: str
    compute_s: float
    track: tuple[tuple[float, float], ...] = ()


#: At most this many points of a follower's track go to the live view.
TRACK_POINTS = 32


def leader_track(follower: Any) -> tuple[tuple[float, float], ...]:
    """A tracker-based follower's recent leader estimates in the camera mount's frame (``(forward, left)``, m).

    Read from its tracker's history and dead reckoning where it has them (the classical followers' and their
    vision twins'), for drawing only: nothing here feeds back to any follower.  Empty for the others (the DNN
    followers keep no track).
    """
    tracker = getattr(follower, "tracker", None)
    path, odometry, camera = (getattr(tracker, name, None) for name in ("path", "odometry", "camera"))
    if not callable(path) or odometry is None or camera is None:
        return ()
    points = path()[-TRACK_POINTS:, 1:]
    return tuple((float(f), float(left)) for f, left in
                 zip(*camera.relative(odometry.x, odometry.y, odometry.yaw, points[:, 0], points[:, 1])))


@dataclass(frozen=True)
class Built:
    """Worker -> loop: the follower is built."""

    info: FollowerInfo


@dataclass(frozen=True)
class Failed:
    """Worker -> loop: building (``k = -1``) or answering tick ``k`` failed; ``error`` says how."""

    k: int
    error: str


@dataclass(frozen=True)
class Observe:
    """Loop -> worker: tick ``k``'s observation(s), older ones first (to prime a new follower)."""

    k: int
    observations: list[Observation]


@dataclass(frozen=True)
class Stop:
    """Loop -> worker: end the process."""


#: What a worker sends the loop, and what the loop sends a worker.
ToLoop = Built | Result | Failed
ToWorker = Observe | Stop


class FollowerWorker(Protocol):
    """The loop's handle on a follower that computes off the loop (:class:`FollowerProcess`, :class:`InProcessWorker`).

    Attributes
    ----------
    follower_id
        The follower's registry id.
    info
        What the built follower declares (None while it is being built).
    error
        Why it failed (None while it works).
    in_flight
        The tick whose observation it is computing (None when idle).
    """

    follower_id: str
    info: FollowerInfo | None
    error: str | None
    in_flight: int | None

    def poll(self, timeout_s: float = 0.0) -> None:
        """Collect what the worker has finished."""
        ...

    def submit(self, k: int, observations: Sequence[Observation]) -> bool:
        """Hand over tick ``k``'s observation(s); False while busy."""
        ...

    def wait_result(self, k: int, until: float) -> Result | None:
        """Tick ``k``'s result, waiting until ``until`` at most."""
        ...

    def latest(self) -> Result | None:
        """The newest result, dropping older ones."""
        ...

    def take_results(self) -> list[Result]:
        """Every result since the last call (the newest is kept for :meth:`latest`)."""
        ...

    def clear_results(self) -> None:
        """Forget every collected result."""
        ...

    def stop(self) -> None:
        """End the worker."""
        ...


#: How the runtime builds a worker: ``factory(follower_id, params, seed, threads, clock)``.
WorkerFactory = Callable[[str, dict[str, Any], int, int, Clock], FollowerWorker]


class ResultStore:
    """The answers a worker has delivered, and the three ways the loop takes them."""

    def __init__(self) -> None:
        self.results: list[Result] = []
        self.taken_upto = -1

    def _delivered(self, k: int) -> Result | None:
        return next((r for r in self.results if r.k == k), None)

    def latest(self) -> Result | None:
        """The newest result, dropping older ones."""
        if not self.results:
            return None
        newest = max(self.results, key=lambda r: r.k)
        self.results = [newest]
        return newest

    def take_results(self) -> list[Result]:
        """The results collected since the last call (each once), keeping only the newest for :meth:`latest`."""
        taken = [r for r in self.results if r.k > self.taken_upto]
        if taken:
            self.taken_upto = max(r.k for r in taken)
        self.results = self.results[-1:]
        return taken

    def clear_results(self) -> None:
        """Forget every collected result."""
        self.results = []


def follower_info(follower: Any, build_s: float) -> FollowerInfo:
    """What the loop needs to know of a built ``follower``."""
    render, sensors = follower.render_settings, frozenset(follower.sensors)
    frame_size = (render.height_px, render.width_px) if render is not None and \
        Sensor.STEREO_CAMERA in sensors else None
    return FollowerInfo(follower.id, sensors, tuple(follower.modes), follower.control_rate_hz,
                        follower.target_gap_m, frame_size, build_s)


def answer(follower: Any, follower_id: str, sensors: frozenset[Sensor],
           observations: Sequence[Observation]) -> tuple[Command, float]:
    """``follower``'s command on the last of ``observations`` (the others prime it) and that act's time, s.

    Raises
    ------
    FollowerError
        If the command is not finite (whatever ``act`` raises passes through).
    """
    for obs in observations:
        t0 = time.perf_counter()
        command = follower.act(observation_for(sensors, obs))
        compute_s = time.perf_counter() - t0
    if not _finite(command):
        raise FollowerError(f"{follower_id} returned a non-finite command {command}")
    return command, compute_s


def observation_for(sensors: frozenset[Sensor], obs: Observation) -> Observation:
    """``obs`` holding only what a follower declares (the world gives only that)."""
    detector = Sensor.DETECTOR in sensors
    return Observation(obs.t_s, obs.odometry, obs.detection if detector else None,
                       obs.stereo_frame if Sensor.STEREO_CAMERA in sensors else None,
                       obs.truth if Sensor.PRIVILEGED_TRUTH in sensors else None,
                       obs.detections if detector else (), obs.designated_bearing_rad)


def _finite(command: Command) -> bool:
    return math.isfinite(command.steering) and math.isfinite(command.throttle)


def _serve(conn: Any, follower_id: str, params: dict[str, Any], seed: int, threads: int) -> None:
    """The worker process: build the follower, then answer observations until told to stop."""
    from vehicle_model.threads import limit_threads

    limit_threads(threads)
    started = time.perf_counter()
    try:
        from followers.registry import make

        follower = make(follower_id, **params)
        follower.reset(seed)
        sensors = frozenset(follower.sensors)
        conn.send(Built(follower_info(follower, time.perf_counter() - started)))
    except BaseException as err:  # noqa: B036 - everything is reported to the loop, which refuses the follower
        conn.send(Failed(-1, f"{type(err).__name__}: {err}"))
        return
    while True:
        try:
            message: ToWorker = conn.recv()
        except EOFError:
            return
        if isinstance(message, Stop):
            return
        k = message.k
        try:
            command, compute_s = answer(follower, follower_id, sensors, message.observations)
            conn.send(Result(k, command, follower.mode, compute_s, leader_track(follower)))
        except BaseException as err:  # noqa: B036
            conn.send(Failed(k, f"{type(err).__name__}: {err}\n{traceback.format_exc(limit=3)}"))


class FollowerProcess(ResultStore):
    """The loop's handle on one follower's worker process.

    Parameters
    ----------
    follower_id, params
        What to build (a registry id and its parameter overrides).
    seed
        Seeds the follower's randomness.
    threads
        Thread budget of the worker (numba, torch, BLAS, onnxruntime).
    clock
        The clock :meth:`wait_result`'s deadline is on (the loop's; a real process needs a real clock).
    """

    def __init__(self, follower_id: str, params: dict[str, Any] | None = None, seed: int = 0,
                 threads: int = 1, clock: Clock = MONOTONIC) -> None:
        super().__init__()
        self.follower_id, self.clock = follower_id, clock
        ctx = mp.get_context("spawn")
        self._conn, child = ctx.Pipe(duplex=True)
        self.process = ctx.Process(target=_serve, args=(child, follower_id, dict(params or {}), seed, threads),
                                   daemon=True, name=f"follower-{follower_id}")
        self.process.start()
        child.close()
        self.info: FollowerInfo | None = None
        self.error: str | None = None
        self.in_flight: int | None = None

    def poll(self, timeout_s: float = 0.0) -> None:
        """Collect what the worker sent (waiting up to ``timeout_s`` for the first message)."""
        try:
            ready = self._conn.poll(timeout_s)
            while ready:
                message: ToLoop = self._conn.recv()
                if isinstance(message, Built):
                    self.info = message.info
                elif isinstance(message, Result):
                    self.results.append(message)
                    if message.k == self.in_flight:
                        self.in_flight = None
                else:
                    self.error = message.error
                    self.in_flight = None
                ready = self._conn.poll(0)
        except (EOFError, OSError):
            if self.error is None:
                self.error = f"the worker of {self.follower_id} died (exit code {self.process.exitcode})"

    def submit(self, k: int, observations: Sequence[Observation]) -> bool:
        """Hand over tick ``k``'s observation(s) (older ones first, to prime); False while it is still busy."""
        if self.in_flight is not None or self.info is None or self.error is not None:
            return False
        try:
            self._conn.send(Observe(k, list(observations)))
        except (BrokenPipeError, OSError):
            self.error = f"the worker of {self.follower_id} died"
            return False
        self.in_flight = k
        return True

    def wait_result(self, k: int, until: float) -> Result | None:
        """Tick ``k``'s result, waiting until time ``until`` (on the worker's clock) at most."""
        while True:
            if (result := self._delivered(k)) is not None:
                return result
            left = until - self.clock.now()
            if left <= 0 or self.error is not None:
                return None
            self.poll(min(left, 0.05))

    def stop(self) -> None:
        """End the worker (killed if it does not stop at once: it may be hung in ``act``)."""
        try:
            self._conn.send(Stop())
        except (BrokenPipeError, OSError):
            pass
        self.process.join(0.2)
        if self.process.is_alive():
            self.process.kill()
            self.process.join(1.0)
        self._conn.close()


class InProcessWorker(ResultStore):
    """A follower run in the loop's own process, its answers delivered on the loop's clock.

    The follower really runs (the registry builds it; ``act`` is called on
    each observation); what is simulated is only *when* its answer arrives:
    ``compute_s(n)`` seconds of the loop's clock after the ``n``-th
    submission (``math.inf``: never, a hung follower).  On a
    :class:`~onboard.clock.FakeClock` the runtime's swap phases, watchdog and
    deadman then run exactly, in milliseconds.  Parameters as
    :class:`FollowerProcess`, plus ``compute_s``.
    """

    def __init__(self, follower_id: str, params: dict[str, Any] | None = None, seed: int = 0,
                 threads: int = 1, clock: Clock = MONOTONIC,
                 compute_s: Callable[[int], float] = lambda n: 0.001) -> None:
        from followers.registry import make

        super().__init__()
        self.follower_id, self.clock, self.compute_s = follower_id, clock, compute_s
        self.info: FollowerInfo | None = None
        self.error: str | None = None
        self.in_flight: int | None = None
        self._pending: tuple[float, Result | None, str | None] | None = None
        self._submitted = 0
        try:
            self.follower = make(follower_id, **dict(params or {}))
            self.follower.reset(seed)
        except Exception as err:  # noqa: BLE001 - reported as the worker's error, as a process reports it
            self.error = f"{type(err).__name__}: {err}"
            return
        self.info = follower_info(self.follower, 0.0)

    def poll(self, timeout_s: float = 0.0) -> None:
        """Deliver the pending answer if its time has come."""
        if self._pending is not None and self.clock.now() >= self._pending[0]:
            _, result, error = self._pending
            self._pending, self.in_flight = None, None
            if error is not None:
                self.error = error
            elif result is not None:
                self.results.append(result)

    def submit(self, k: int, observations: Sequence[Observation]) -> bool:
        """Run the follower on tick ``k``'s observation(s) now; its answer is due ``compute_s`` later."""
        if self.in_flight is not None or self.info is None or self.error is not None:
            return False
        delay = self.compute_s(self._submitted)
        self._submitted += 1
        result, error = None, None
        try:
            command, _ = answer(self.follower, self.follower_id, self.info.sensors, observations)
            result = Result(k, command, self.follower.mode, min(delay, 1e9), leader_track(self.follower))
        except Exception as err:  # noqa: BLE001 - reported to the loop, as a process reports it
            error = f"{type(err).__name__}: {err}"
        self._pending = (self.clock.now() + delay, result, error)
        self.in_flight = k
        return True

    def wait_result(self, k: int, until: float) -> Result | None:
        """Tick ``k``'s result, the clock moved on to its arrival or to ``until``, whichever is first."""
        if self._delivered(k) is None and self._pending is not None and self.in_flight == k:
            self.clock.sleep(min(self._pending[0], until) - self.clock.now())
            self.poll()
        return self._delivered(k)

    def stop(self) -> None:
        """Nothing runs apart from the loop: forget the pending answer."""
        self._pending, self.in_flight = None, None
