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
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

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
    """A follower's answer to tick ``k``'s observation."""

    k: int
    command: Command
    mode: str
    compute_s: float


def observation_for(sensors: frozenset[Sensor], obs: Observation) -> Observation:
    """``obs`` holding only what a follower declares (the world gives only that)."""
    return Observation(obs.t_s, obs.odometry, obs.detection if Sensor.DETECTOR in sensors else None,
                       obs.stereo_frame if Sensor.STEREO_CAMERA in sensors else None,
                       obs.truth if Sensor.PRIVILEGED_TRUTH in sensors else None)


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
        render = follower.render_settings
        sensors = frozenset(follower.sensors)
        frame_size = (render.height_px, render.width_px) if render is not None and \
            Sensor.STEREO_CAMERA in sensors else None
        conn.send(("built", FollowerInfo(follower.id, sensors, tuple(follower.modes), follower.control_rate_hz,
                                         follower.target_gap_m, frame_size, time.perf_counter() - started)))
    except BaseException as err:  # noqa: B036 - everything is reported to the loop, which refuses the follower
        conn.send(("error", -1, f"{type(err).__name__}: {err}"))
        return
    while True:
        try:
            message = conn.recv()
        except EOFError:
            return
        if message[0] == "stop":
            return
        kind, k, observations = message
        try:
            for obs in observations:
                t0 = time.perf_counter()
                command = follower.act(observation_for(sensors, obs))
                compute_s = time.perf_counter() - t0
            if not _finite(command):
                raise FollowerError(f"{follower_id} returned a non-finite command {command}")
            conn.send(("result", Result(k, command, follower.mode, compute_s)))
        except BaseException as err:  # noqa: B036
            conn.send(("error", k, f"{type(err).__name__}: {err}\n{traceback.format_exc(limit=3)}"))


class FollowerProcess:
    """The loop's handle on one follower's worker process.

    Parameters
    ----------
    follower_id, params
        What to build (a registry id and its parameter overrides).
    seed
        Seeds the follower's randomness.
    threads
        Thread budget of the worker (numba, torch, BLAS, onnxruntime).
    """

    def __init__(self, follower_id: str, params: dict[str, Any] | None = None, seed: int = 0,
                 threads: int = 1) -> None:
        self.follower_id = follower_id
        ctx = mp.get_context("spawn")
        self._conn, child = ctx.Pipe(duplex=True)
        self.process = ctx.Process(target=_serve, args=(child, follower_id, dict(params or {}), seed, threads),
                                   daemon=True, name=f"follower-{follower_id}")
        self.process.start()
        child.close()
        self.info: FollowerInfo | None = None
        self.error: str | None = None
        self.results: list[Result] = []
        self.in_flight: int | None = None

    def poll(self, timeout_s: float = 0.0) -> None:
        """Collect what the worker sent (waiting up to ``timeout_s`` for the first message)."""
        try:
            ready = self._conn.poll(timeout_s)
            while ready:
                kind, *rest = self._conn.recv()
                if kind == "built":
                    self.info = rest[0]
                elif kind == "result":
                    self.results.append(rest[0])
                    if rest[0].k == self.in_flight:
                        self.in_flight = None
                else:
                    self.error = rest[1]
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
            self._conn.send(("obs", k, list(observations)))
        except (BrokenPipeError, OSError):
            self.error = f"the worker of {self.follower_id} died"
            return False
        self.in_flight = k
        return True

    def wait_result(self, k: int, until: float) -> Result | None:
        """Tick ``k``'s result, waiting until monotonic time ``until`` at most."""
        while True:
            for result in self.results:
                if result.k == k:
                    return result
            left = until - time.monotonic()
            if left <= 0 or self.error is not None:
                return None
            self.poll(min(left, 0.05))

    def latest(self) -> Result | None:
        """The newest result, dropping older ones."""
        if not self.results:
            return None
        newest = max(self.results, key=lambda r: r.k)
        self.results = [newest]
        return newest

    def stop(self) -> None:
        """End the worker (killed if it does not stop at once: it may be hung in ``act``)."""
        try:
            self._conn.send(("stop",))
        except (BrokenPipeError, OSError):
            pass
        self.process.join(0.2)
        if self.process.is_alive():
            self.process.kill()
            self.process.join(1.0)
        self._conn.close()
